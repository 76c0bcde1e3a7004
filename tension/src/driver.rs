//! The adaptive driver shared by every solver: segments between breakpoints, exact stops at the
//! output times, step-size control, lysis event location and the solution record.

use crate::error::TensionError;
use crate::problem::{RhsEval, TensionProblem};
use crate::solution::{HistoryRow, LysisEvent, SolverOptions, StepRecord, TensionSolution};

/// Counts right-hand-side (membrane model) evaluations.
///
/// It also knows which side of the liquidus the current segment lies on: in a segment above the
/// liquidus φs ≡ 0, so stages that land exactly on the liquidus at the segment's end (c = 1)
/// use the fluid value, not the two-phase value the phase model returns at T_liq.
pub(crate) struct Evaluator<'a> {
    pub problem: &'a TensionProblem,
    pub count: usize,
    pub fluid_segment: bool,
    pub segment_mid_s: f64,
}

impl Evaluator<'_> {
    pub fn rhs(&mut self, t: f64, y: [f64; 2]) -> Result<RhsEval, TensionError> {
        self.count += 1;
        self.problem
            .rhs(t, y, self.fluid_segment, self.segment_mid_s)
    }
    pub fn ln_e(&mut self, t: f64) -> Result<f64, TensionError> {
        self.count += 1;
        self.problem.ln_equilibrium_area_at(t)
    }
}

/// Result of one step attempt.
pub(crate) struct Attempt {
    pub y: [f64; 2],
    /// Error estimate in units of the tolerance (accept if <= 1).
    pub error: f64,
    /// f at the step end if the method has it for free (FSAL).
    pub f_end: Option<RhsEval>,
}

/// One single-step method.
pub(crate) trait Stepper {
    /// Method name for reports.
    fn name(&self) -> &'static str;
    /// Order of the error estimator (the controller uses exponent 1/(order+1)).
    fn estimator_order(&self) -> f64;
    /// Attempt a step of length h from (t, y); `f0` is f(t, y) on this segment's side.
    fn attempt(
        &mut self,
        ev: &mut Evaluator,
        t: f64,
        y: [f64; 2],
        f0: &RhsEval,
        h: f64,
        tol: &Tolerance,
    ) -> Result<Attempt, TensionError>;
}

/// Mixed absolute/relative tolerance.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

impl Tolerance {
    /// max_i |err_i| / (atol + rtol max(|y0_i|, |y1_i|)).
    pub fn norm(&self, err: [f64; 2], y0: [f64; 2], y1: [f64; 2]) -> f64 {
        let mut m = 0.0f64;
        for i in 0..2 {
            let sc = self.atol + self.rtol * y0[i].abs().max(y1[i].abs());
            m = m.max(err[i].abs() / sc);
        }
        m
    }
}

/// Output times: equally spaced plus segment breakpoints, increasing, deduplicated.
fn output_times(problem: &TensionProblem, n: usize) -> Vec<f64> {
    let end = problem.end_time_s();
    let tol = 1e-9 * end.max(1.0);
    let segs = problem.segment_times_s();
    let mut out: Vec<f64> = segs.to_vec();
    // equally spaced times, unless they (nearly) coincide with a breakpoint, which is kept exact
    for i in 0..n.max(2) {
        let t = end * i as f64 / (n.max(2) - 1) as f64;
        let j = segs.partition_point(|s| *s < t);
        let near = |k: usize| segs.get(k).is_some_and(|s| (s - t).abs() <= tol);
        if !(near(j) || (j > 0 && near(j - 1))) {
            out.push(t);
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

fn history_row(
    problem: &TensionProblem,
    ev: &mut Evaluator,
    t: f64,
    u: f64,
) -> Result<HistoryRow, TensionError> {
    let temp = problem.cooling().temperature_c(t);
    ev.count += 1;
    let phi = problem.membrane().solid_area_fraction(temp)?;
    Ok(HistoryRow {
        time_s: t,
        temperature_c: temp,
        solid_area_fraction: phi,
        tension_mn_per_m: problem.properties().area_modulus_mn_per_m * u,
    })
}

fn check_finite(y: [f64; 2], t: f64) -> Result<(), TensionError> {
    if y[0].is_finite() && y[1].is_finite() {
        Ok(())
    } else {
        Err(TensionError::NonFinite {
            quantity: "areal strain",
            time_s: t,
        })
    }
}

/// Solve `problem` with `stepper`.
pub(crate) fn drive(
    problem: &TensionProblem,
    opts: &SolverOptions,
    stepper: &mut dyn Stepper,
) -> Result<TensionSolution, TensionError> {
    opts.validate()?;
    let tol = Tolerance {
        rtol: opts.rtol,
        atol: opts.absolute_tolerance(),
    };
    let mut ev = Evaluator {
        problem,
        count: 0,
        fluid_segment: false,
        segment_mid_s: 0.0,
    };
    let end = problem.end_time_s();
    let outputs = output_times(problem, opts.output_points);
    let segs = problem.segment_times_s().to_vec();
    let lysis = problem.lysis_strains();
    let q = stepper.estimator_order();

    let mut t = 0.0;
    let mut y = [0.0, 0.0];
    let mut history = Vec::with_capacity(outputs.len());
    history.push(history_row(problem, &mut ev, 0.0, 0.0)?);
    let mut next_out = 1usize;
    let mut records: Vec<StepRecord> = Vec::new();
    let mut lysis_events = Vec::new();
    let (mut steps, mut rejected) = (0usize, 0usize);
    // initial step: a fraction of the relaxation time, of the segment, tolerance-scaled
    let k = problem.k_double_prime_per_s();
    let mut h = (0.1 / k).min(60.0).min(end) * opts.rtol.powf(1.0 / (q + 1.0)).max(1e-4);

    for w in segs.windows(2) {
        let (seg_start, seg_end) = (w[0], w[1]);
        if seg_end <= t {
            continue;
        }
        // the segment lies entirely on one side of the liquidus (its crossings are breakpoints)
        let mid_c = problem.cooling().temperature_c(0.5 * (seg_start + seg_end));
        ev.fluid_segment = mid_c > problem.membrane().liquidus_temperature_c();
        ev.segment_mid_s = 0.5 * (seg_start + seg_end);
        let mut f0 = ev.rhs(t, y)?;
        while t < seg_end {
            let stop = seg_end.min(outputs.get(next_out).copied().unwrap_or(end));
            let mut h_try = h.min(seg_end - seg_start);
            let mut hits_stop = false;
            if t + h_try >= stop || stop - (t + h_try) < 1e-3 * h_try {
                h_try = stop - t;
                hits_stop = true;
            }
            if h_try <= 1e-14 * t.abs().max(1.0) {
                return Err(TensionError::StepSizeUnderflow {
                    time_s: t,
                    step_s: h_try,
                });
            }
            if steps + rejected >= 4 * opts.max_steps {
                return Err(TensionError::StepLimit {
                    max_steps: opts.max_steps,
                    time_s: t,
                    end_s: end,
                });
            }
            let att = stepper.attempt(&mut ev, t, y, &f0, h_try, &tol)?;
            let err = if att.error.is_finite() {
                att.error
            } else {
                f64::INFINITY
            };
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-1.0 / (q + 1.0))).clamp(0.2, 5.0)
            };
            if err > 1.0 {
                rejected += 1;
                h = h_try * fac.min(0.9);
                continue;
            }
            check_finite(att.y, t + h_try)?;
            let t1 = if hits_stop { stop } else { t + h_try };
            let mut y1 = att.y;
            // f at the step end, from this segment's side of a breakpoint
            let f1 = match att.f_end {
                Some(f) => f,
                None => ev.rhs(t1, y1)?,
            };
            let mut rec = StepRecord {
                t0: t,
                t1,
                u0: y[0],
                u1: y1[0],
                f0: f0.f[0],
                f1: f1.f[0],
            };
            let mut f_next = f1;
            let mut t_next = t1;
            let mut vented = false;
            if let Some((u_lys, u_res)) = lysis {
                if y[0] < u_lys && y1[0] >= u_lys {
                    // locate the crossing on the Hermite interpolant, then re-step exactly
                    let (mut lo, mut hi) = (0.0f64, 1.0f64);
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        if rec.hermite(mid) < u_lys {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    let mut th = hi;
                    let mut ys = y1;
                    for _ in 0..4 {
                        let hs = th * (t1 - t);
                        let a = stepper.attempt(&mut ev, t, y, &f0, hs, &tol)?;
                        ys = a.y;
                        // secant correction using the local slope
                        let slope = rec.f0.max(rec.f1).max(1e-300) * (t1 - t);
                        let dth = (u_lys - ys[0]) / slope;
                        if dth.abs() < 1e-12 {
                            break;
                        }
                        th = (th + dth).clamp(1e-12, 1.0);
                    }
                    t_next = t + th * (t1 - t);
                    check_finite(ys, t_next)?;
                    let fs = ev.rhs(t_next, ys)?;
                    rec.t1 = t_next;
                    rec.u1 = ys[0];
                    rec.f1 = fs.f[0];
                    lysis_events.push(LysisEvent {
                        time_s: t_next,
                        temperature_c: problem.cooling().temperature_c(t_next),
                    });
                    y1 = [u_res, ys[1]];
                    vented = true;
                }
            }
            records.push(rec);
            steps += 1;
            if steps > opts.max_steps {
                return Err(TensionError::StepLimit {
                    max_steps: opts.max_steps,
                    time_s: t_next,
                    end_s: end,
                });
            }
            t = t_next;
            y = y1;
            if vented {
                f_next = ev.rhs(t, y)?;
            }
            f0 = f_next;
            h = if hits_stop && !vented {
                h.max(h_try * fac)
            } else {
                h_try * fac
            };
            if !vented && hits_stop {
                while next_out < outputs.len() && outputs[next_out] <= t + 1e-12 * end.max(1.0) {
                    history.push(history_row(problem, &mut ev, t, y[0])?);
                    next_out += 1;
                }
            }
        }
        t = seg_end;
    }
    Ok(TensionSolution {
        method: stepper.name(),
        history,
        steps,
        rejected_steps: rejected,
        rhs_evaluations: ev.count,
        lysis_events,
        records,
        final_state: y,
    })
}
