//! Solver options and the solution record shared by every solver.

use crate::error::{positive, TensionError};

/// Tolerances and limits of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance on the areal strain u (and on ℓ = ln A_eq).
    pub rtol: f64,
    /// Absolute tolerance on u; `None` means `1e-3 · rtol` (u of 1e-3 is τ ≈ 0.24 mN/m).
    pub atol: Option<f64>,
    /// Maximum number of accepted steps.
    pub max_steps: usize,
    /// Number of history rows, equally spaced in time from 0 to the end (segment breakpoints such
    /// as the liquidus entry are added as rows too). The solvers stop exactly on these times.
    pub output_points: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: None,
            max_steps: 100_000,
            output_points: 181,
        }
    }
}

impl SolverOptions {
    /// Options with the given relative tolerance and defaults otherwise.
    pub fn with_rtol(rtol: f64) -> Self {
        Self {
            rtol,
            ..Self::default()
        }
    }

    /// The effective absolute tolerance.
    pub fn absolute_tolerance(&self) -> f64 {
        self.atol.unwrap_or(1e-3 * self.rtol)
    }

    pub(crate) fn validate(&self) -> Result<(), TensionError> {
        positive("rtol", self.rtol)?;
        if self.rtol >= 1.0 || self.rtol < 1e-15 {
            return Err(TensionError::InvalidParameter {
                field: "rtol",
                value: self.rtol,
                valid: "in [1e-15, 1)",
            });
        }
        positive("atol", self.absolute_tolerance())?;
        if self.max_steps == 0 {
            return Err(TensionError::InvalidParameter {
                field: "max_steps",
                value: 0.0,
                valid: ">= 1",
            });
        }
        Ok(())
    }
}

/// One row of the output history.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct HistoryRow {
    /// Time since the start of cooling (s).
    pub time_s: f64,
    /// T(t) (°C).
    pub temperature_c: f64,
    /// φs(T).
    pub solid_area_fraction: f64,
    /// τ = K_a u (mN/m), eq 2A.
    pub tension_mn_per_m: f64,
}

/// A lysis event (vesicle vents when τ reaches the lysis tension).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LysisEvent {
    /// Time of the event (s).
    pub time_s: f64,
    /// Temperature at the event (°C).
    pub temperature_c: f64,
}

/// One accepted step: strain and its time derivative at both ends (derivatives from the
/// step's own side of any breakpoint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepRecord {
    pub t0: f64,
    pub t1: f64,
    pub u0: f64,
    pub u1: f64,
    pub f0: f64,
    pub f1: f64,
}

impl StepRecord {
    /// Cubic Hermite interpolant of u at θ ∈ [0, 1] and its θ-derivative.
    pub fn hermite(&self, theta: f64) -> f64 {
        let h = self.t1 - self.t0;
        let (t2, t3) = (theta * theta, theta * theta * theta);
        (2.0 * t3 - 3.0 * t2 + 1.0) * self.u0
            + (t3 - 2.0 * t2 + theta) * h * self.f0
            + (-2.0 * t3 + 3.0 * t2) * self.u1
            + (t3 - t2) * h * self.f1
    }

    /// Coefficients (a, b, c) of du/dθ = a θ² + b θ + c of the Hermite cubic.
    fn hermite_derivative(&self) -> (f64, f64, f64) {
        let h = self.t1 - self.t0;
        let (u0, u1, m0, m1) = (self.u0, self.u1, h * self.f0, h * self.f1);
        (
            6.0 * u0 + 3.0 * m0 - 6.0 * u1 + 3.0 * m1,
            -6.0 * u0 - 4.0 * m0 + 6.0 * u1 - 2.0 * m1,
            m0,
        )
    }

    /// θ ∈ (0, 1] of the first maximum of the Hermite cubic when f0 > 0 >= f1.
    pub fn interior_maximum(&self) -> Option<f64> {
        if !(self.f0 > 0.0 && self.f1 <= 0.0) {
            return None;
        }
        let (a, b, c) = self.hermite_derivative();
        let mut roots = Vec::with_capacity(2);
        if a.abs() < 1e-300 {
            if b != 0.0 {
                roots.push(-c / b);
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                roots.push(q / a);
                if q != 0.0 {
                    roots.push(c / q);
                }
            }
        }
        roots
            .into_iter()
            .filter(|r| (0.0..=1.0).contains(r))
            .min_by(f64::total_cmp)
            .or(Some(1.0))
    }
}

/// The result of one solve.
#[derive(Debug, Clone, PartialEq)]
pub struct TensionSolution {
    /// Name of the method.
    pub method: &'static str,
    /// Output rows (equally spaced in time plus breakpoints).
    pub history: Vec<HistoryRow>,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts.
    pub rejected_steps: usize,
    /// Evaluations of the right-hand side (each one evaluation of the membrane model).
    pub rhs_evaluations: usize,
    /// Lysis events, in time order.
    pub lysis_events: Vec<LysisEvent>,
    pub(crate) records: Vec<StepRecord>,
    /// u and ℓ at the end time.
    pub final_state: [f64; 2],
}

impl TensionSolution {
    /// Final areal strain u = A' − 1.
    pub fn final_strain(&self) -> f64 {
        self.final_state[0]
    }

    /// Dense output: u(t) from the cubic Hermite interpolant of the accepted steps (fourth-order
    /// accurate in the step size). `None` outside [0, end].
    pub fn strain_at(&self, time_s: f64) -> Option<f64> {
        let first = self.records.first()?;
        let last = self.records.last()?;
        if time_s < first.t0 || time_s > last.t1 {
            return None;
        }
        // the last step that starts at or before t (after a lysis event, the post-vent step)
        let i = self
            .records
            .partition_point(|r| r.t0 <= time_s)
            .saturating_sub(1);
        let r = &self.records[i];
        let h = r.t1 - r.t0;
        let th = if h > 0.0 {
            ((time_s - r.t0) / h).clamp(0.0, 1.0)
        } else {
            1.0
        };
        Some(r.hermite(th))
    }

    /// Largest areal strain at a step point or at a refined interior maximum.
    pub fn max_strain(&self) -> f64 {
        let mut m = 0.0f64;
        for r in &self.records {
            m = m.max(r.u0).max(r.u1);
            if let Some(th) = r.interior_maximum() {
                m = m.max(r.hermite(th));
            }
        }
        m
    }

    /// First maximum of u(t) at or after `after_s` that is not at the end: (time, strain).
    /// A maximum at a kink of the cooling program (ramp → hold) counts.
    pub fn first_peak_after(&self, after_s: f64) -> Option<(f64, f64)> {
        let end = self.records.last()?.t1;
        for (i, r) in self.records.iter().enumerate() {
            if r.t1 < after_s {
                continue;
            }
            if let Some(th) = r.interior_maximum() {
                let t = r.t0 + th * (r.t1 - r.t0);
                if t >= after_s && t < end * (1.0 - 1e-12) {
                    // a maximum exactly at the step end counts only if the next step falls
                    if th < 1.0 {
                        return Some((t, r.hermite(th)));
                    }
                    if let Some(next) = self.records.get(i + 1) {
                        if next.f0 <= 0.0 {
                            return Some((r.t1, r.u1));
                        }
                    }
                }
            } else if r.f1 > 0.0 && r.t1 >= after_s {
                if let Some(next) = self.records.get(i + 1) {
                    if next.f0 <= 0.0 && next.t0 == r.t1 {
                        return Some((r.t1, r.u1));
                    }
                }
            }
        }
        None
    }
}
