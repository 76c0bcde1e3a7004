//! Solver options and the solution record shared by every solver.

use crate::driver::Tolerance;
use crate::error::{positive, TensionError};

/// A fall of u below a running maximum confirms that maximum as a peak once it exceeds this many
/// tolerance units (atol + rtol |u|): smaller wiggles are within the solution's permitted error.
pub(crate) const PEAK_CONFIRMING_DROP: f64 = 10.0;

/// Tolerances and limits of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance on the areal strain u (and on ℓ = ln A_eq).
    pub rtol: f64,
    /// Absolute tolerance on u; `None` means `1e-3 · rtol` (u of 1e-3 is τ ≈ 0.24 mN/m).
    pub atol: Option<f64>,
    /// Maximum number of accepted steps besides the stops at output times: the driver stops on
    /// every output time, so the limit it applies is `max_steps` plus the number of output rows
    /// (any `output_points` fits).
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
    /// The interior maximum (time, u) when u turns over inside the step, re-stepped by the
    /// solver to that time (so as accurate as a step end).
    pub peak: Option<(f64, f64)>,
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
    pub(crate) tolerance: Tolerance,
}

impl TensionSolution {
    /// Final areal strain u = A' − 1.
    pub fn final_strain(&self) -> f64 {
        self.final_state[0]
    }

    /// Dense output: u(t) from the cubic Hermite interpolant of the accepted steps (fourth-order
    /// accurate in the step size where the step resolves the relaxation, k''h of order 1 or
    /// less; on a stiff step, k''h >> 1, it can overshoot by k'' times the strain's permitted
    /// error, which is why the peak and maximum use [`TensionSolution::max_strain`]'s accurate
    /// points instead). `None` outside [0, end].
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

    /// The points where u is known to the solver's tolerance, in time order: both ends of every
    /// accepted step (after a lysis event the next step starts at the vented strain) and the
    /// re-stepped interior maxima.
    fn accurate_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.records.iter().flat_map(|r| {
            [Some((r.t0, r.u0)), r.peak, Some((r.t1, r.u1))]
                .into_iter()
                .flatten()
        })
    }

    /// Largest areal strain over the accurate points (step ends and re-stepped interior maxima;
    /// never a value of the interpolant, which overshoots on stiff steps).
    pub fn max_strain(&self) -> f64 {
        self.accurate_points().fold(0.0f64, |m, p| m.max(p.1))
    }

    /// First maximum of u(t) at or after `after_s` that is not at the end: (time, strain). It is
    /// the running maximum of the accurate points, confirmed when u falls below it by more than
    /// the solution's permitted error (`PEAK_CONFIRMING_DROP` tolerance units); `None` when u
    /// rises (or stays level within that error) to the end. A maximum at a kink of the cooling
    /// program (ramp → hold) or at a lysis event counts.
    pub fn first_peak_after(&self, after_s: f64) -> Option<(f64, f64)> {
        let mut best: Option<(f64, f64)> = None;
        for (t, u) in self.accurate_points().filter(|p| p.0 >= after_s) {
            match best {
                Some((_, top)) if u <= top => {
                    let drop = PEAK_CONFIRMING_DROP
                        * (self.tolerance.atol + self.tolerance.rtol * top.abs());
                    if top - u > drop {
                        return best;
                    }
                }
                _ => best = Some((t, u)),
            }
        }
        None
    }
}
