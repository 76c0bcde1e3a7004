//! The adaptive driver shared by every solver: segments between breakpoints, exact stops at the
//! output times, step-size control, lysis event location and the solution record.

use crate::error::TensionError;
use crate::problem::{RhsEval, TensionProblem};
use crate::solution::{
    HistoryRow, LysisEvent, SolverOptions, StepRecord, TensionSolution, PEAK_CONFIRMING_DROP,
};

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

/// k''h above which a step is stiff: its Hermite cubic says nothing about the interior.
const STIFF_STEP: f64 = 10.0;

/// Golden-section search for the maximum of `f` on [a, b] (to 1e-6 in the argument): (x, f(x)).
fn golden_maximum(
    mut a: f64,
    mut b: f64,
    mut f: impl FnMut(f64) -> Result<f64, TensionError>,
) -> Result<(f64, f64), TensionError> {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while b - a > 1e-6 {
        if fc >= fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = f(d)?;
        }
    }
    Ok(if fc >= fd { (c, fc) } else { (d, fd) })
}

/// Mixed absolute/relative tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// Where a step attempt ends: its length and whether it lands exactly on the next stop (an output
/// time or the segment end).
struct Trial {
    h: f64,
    stop: f64,
    hits_stop: bool,
}

/// The state of one solve between accepted steps, and what it has recorded so far.
struct Run<'a> {
    ev: Evaluator<'a>,
    tol: Tolerance,
    /// Order of the stepper's error estimator (the controller's exponent is 1/(order + 1)).
    order: f64,
    end: f64,
    outputs: Vec<f64>,
    next_out: usize,
    max_steps: usize,
    lysis: Option<(f64, f64)>,
    t: f64,
    y: [f64; 2],
    h: f64,
    steps: usize,
    rejected: usize,
    history: Vec<HistoryRow>,
    records: Vec<StepRecord>,
    lysis_events: Vec<LysisEvent>,
}

impl<'a> Run<'a> {
    /// The state at t = 0: u = ℓ = 0, the first history row, the initial step size.
    fn start(
        problem: &'a TensionProblem,
        opts: &SolverOptions,
        order: f64,
    ) -> Result<Self, TensionError> {
        let mut ev = Evaluator {
            problem,
            count: 0,
            fluid_segment: false,
            segment_mid_s: 0.0,
        };
        let end = problem.end_time_s();
        let outputs = output_times(problem, opts.output_points);
        let mut history = Vec::with_capacity(outputs.len());
        history.push(history_row(problem, &mut ev, 0.0, 0.0)?);
        // initial step: a fraction of the relaxation time, of the segment, tolerance-scaled
        let k = problem.k_double_prime_per_s();
        let h = (0.1 / k).min(60.0).min(end) * opts.rtol.powf(1.0 / (order + 1.0)).max(1e-4);
        Ok(Self {
            ev,
            tol: Tolerance {
                rtol: opts.rtol,
                atol: opts.absolute_tolerance(),
            },
            order,
            end,
            outputs,
            next_out: 1,
            max_steps: opts.max_steps,
            lysis: problem.lysis_strains(),
            t: 0.0,
            y: [0.0, 0.0],
            h,
            steps: 0,
            rejected: 0,
            history,
            records: Vec::new(),
            lysis_events: Vec::new(),
        })
    }

    fn problem(&self) -> &'a TensionProblem {
        self.ev.problem
    }

    /// Integrate over one smooth segment [seg_start, seg_end] (it lies entirely on one side of
    /// the liquidus: its crossings are breakpoints).
    fn segment(
        &mut self,
        stepper: &mut dyn Stepper,
        seg_start: f64,
        seg_end: f64,
    ) -> Result<(), TensionError> {
        let problem = self.problem();
        let mid_c = problem.cooling().temperature_c(0.5 * (seg_start + seg_end));
        self.ev.fluid_segment = mid_c > problem.membrane().liquidus_temperature_c();
        self.ev.segment_mid_s = 0.5 * (seg_start + seg_end);
        let mut f0 = self.ev.rhs(self.t, self.y)?;
        while self.t < seg_end {
            f0 = self.step(stepper, f0, seg_end - seg_start, seg_end)?;
        }
        self.t = seg_end;
        Ok(())
    }

    /// The next attempt: the current step size, shortened to land exactly on the next stop when
    /// it would reach it or fall just short of it.
    fn trial(&self, seg_len: f64, seg_end: f64) -> Result<Trial, TensionError> {
        let t = self.t;
        let stop = seg_end.min(self.outputs.get(self.next_out).copied().unwrap_or(self.end));
        let mut h = self.h.min(seg_len);
        let mut hits_stop = false;
        if t + h >= stop || stop - (t + h) < 1e-3 * h {
            h = stop - t;
            hits_stop = true;
        }
        if h <= 1e-14 * t.abs().max(1.0) {
            return Err(TensionError::StepSizeUnderflow {
                time_s: t,
                step_s: h,
            });
        }
        if self.steps + self.rejected >= 4 * self.step_limit() {
            return Err(self.step_limit_error(t));
        }
        Ok(Trial { h, stop, hits_stop })
    }

    /// Accepted steps allowed: `max_steps` plus one per output time, since the driver stops on
    /// every output time (so any number of output rows fits).
    fn step_limit(&self) -> usize {
        self.max_steps.saturating_add(self.outputs.len())
    }

    fn step_limit_error(&self, time_s: f64) -> TensionError {
        TensionError::StepLimit {
            max_steps: self.step_limit(),
            time_s,
            end_s: self.end,
        }
    }

    /// One attempt from (t, y); accepted or rejected by the error estimate. Returns f at the
    /// (possibly new) current point.
    fn step(
        &mut self,
        stepper: &mut dyn Stepper,
        f0: RhsEval,
        seg_len: f64,
        seg_end: f64,
    ) -> Result<RhsEval, TensionError> {
        let trial = self.trial(seg_len, seg_end)?;
        let att = stepper.attempt(&mut self.ev, self.t, self.y, &f0, trial.h, &self.tol)?;
        let err = if att.error.is_finite() {
            att.error
        } else {
            f64::INFINITY
        };
        let fac = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-1.0 / (self.order + 1.0))).clamp(0.2, 5.0)
        };
        if err > 1.0 {
            self.rejected += 1;
            self.h = trial.h * fac.min(0.9);
            return Ok(f0);
        }
        self.accept(stepper, &f0, &trial, att, fac)
    }

    /// Record an accepted step (venting if it crosses the lysis strain), advance, adapt the step
    /// size and write the history rows it reaches.
    fn accept(
        &mut self,
        stepper: &mut dyn Stepper,
        f0: &RhsEval,
        trial: &Trial,
        att: Attempt,
        fac: f64,
    ) -> Result<RhsEval, TensionError> {
        let t = self.t;
        check_finite(att.y, t + trial.h)?;
        let t1 = if trial.hits_stop {
            trial.stop
        } else {
            t + trial.h
        };
        // f at the step end, from this segment's side of a breakpoint
        let f1 = match att.f_end {
            Some(f) => f,
            None => self.ev.rhs(t1, att.y)?,
        };
        let mut rec = StepRecord {
            t0: t,
            t1,
            u0: self.y[0],
            u1: att.y[0],
            f0: f0.f[0],
            f1: f1.f[0],
            peak: None,
        };
        let (mut y1, mut f_next, mut t_next, mut vented) = (att.y, f1, t1, false);
        if let Some((u_lys, u_res)) = self.lysis {
            if self.y[0] < u_lys && att.y[0] >= u_lys {
                let ys = self.locate_lysis(stepper, f0, &mut rec, att.y, u_lys)?;
                t_next = rec.t1;
                y1 = [u_res, ys[1]];
                vented = true;
            }
        }
        rec.peak = self.interior_peak(stepper, f0, &rec)?;
        self.records.push(rec);
        self.steps += 1;
        if self.steps > self.step_limit() {
            return Err(self.step_limit_error(t_next));
        }
        self.t = t_next;
        self.y = y1;
        if vented {
            f_next = self.ev.rhs(self.t, self.y)?;
        }
        self.h = if trial.hits_stop && !vented {
            self.h.max(trial.h * fac)
        } else {
            trial.h * fac
        };
        if !vented && trial.hits_stop {
            self.write_outputs()?;
        }
        Ok(f_next)
    }

    /// The lysis crossing inside the step `rec`: located on the Hermite interpolant, then
    /// re-stepped exactly (secant on the step fraction). Shortens `rec` to end there, records the
    /// event and returns the state just before venting.
    fn locate_lysis(
        &mut self,
        stepper: &mut dyn Stepper,
        f0: &RhsEval,
        rec: &mut StepRecord,
        y_end: [f64; 2],
        u_lys: f64,
    ) -> Result<[f64; 2], TensionError> {
        let (t, y, t1) = (self.t, self.y, rec.t1);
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
        let mut ys = y_end;
        for _ in 0..4 {
            let hs = th * (t1 - t);
            ys = stepper.attempt(&mut self.ev, t, y, f0, hs, &self.tol)?.y;
            // secant correction using the local slope
            let slope = rec.f0.max(rec.f1).max(1e-300) * (t1 - t);
            let dth = (u_lys - ys[0]) / slope;
            if dth.abs() < 1e-12 {
                break;
            }
            th = (th + dth).clamp(1e-12, 1.0);
        }
        let t_event = t + th * (t1 - t);
        check_finite(ys, t_event)?;
        let fs = self.ev.rhs(t_event, ys)?;
        rec.t1 = t_event;
        rec.u1 = ys[0];
        rec.f1 = fs.f[0];
        self.lysis_events.push(LysisEvent {
            time_s: t_event,
            temperature_c: self.problem().cooling().temperature_c(t_event),
        });
        Ok(ys)
    }

    /// The interior maximum of u in the step `rec`, taken from the solution itself: every
    /// candidate value is a re-step by the stepper from the step's start (so it carries the
    /// step's own error control), never a value of the Hermite cubic. Where k''h >> 1 the cubic's
    /// end slopes (k'' times the strain's permitted error) make it overshoot the solution by
    /// orders of magnitude, and it does not see the fast rise after a kink either.
    ///
    /// - A resolved step (k''h <= `STIFF_STEP`) whose slope turns (f0 > 0 >= f1): the cubic says
    ///   where (θ), one re-step says how high.
    /// - A stiff step that starts rising (f0/k'' > `PEAK_CONFIRMING_DROP` rtol |u0|, as after the
    ///   liquidus entry): golden-section search of the re-stepped u over ln θ, from well below the
    ///   relaxation time 1/k'' to the step's end.
    fn interior_peak(
        &mut self,
        stepper: &mut dyn Stepper,
        f0: &RhsEval,
        rec: &StepRecord,
    ) -> Result<Option<(f64, f64)>, TensionError> {
        let h = rec.t1 - rec.t0;
        let k_h = -f0.j_uu * h;
        let mut u_at = |run: &mut Self, theta: f64| -> Result<f64, TensionError> {
            let y = stepper
                .attempt(&mut run.ev, rec.t0, run.y, f0, theta * h, &run.tol)?
                .y;
            check_finite(y, rec.t0 + theta * h)?;
            Ok(y[0])
        };
        let (theta, u) = if k_h <= STIFF_STEP {
            let Some(theta) = rec.interior_maximum().filter(|th| *th > 0.0 && *th < 1.0) else {
                return Ok(None);
            };
            (theta, u_at(self, theta)?)
        } else {
            // the relaxation target u0 + f0/k'' lies measurably above u0 (relative to u0 only:
            // a strain far below atol, as at a vanishing cooling rate, still has a peak)
            if rec.f0 * h <= k_h * PEAK_CONFIRMING_DROP * self.tol.rtol * rec.u0.abs() {
                return Ok(None);
            }
            let lo = (0.01 / k_h).ln();
            golden_maximum(lo, 0.0, |s| u_at(self, s.exp())).map(|(s, u)| (s.exp(), u))?
        };
        Ok((u > rec.u0.max(rec.u1)).then_some((rec.t0 + theta * h, u)))
    }

    /// History rows at every output time the current time has reached.
    fn write_outputs(&mut self) -> Result<(), TensionError> {
        let slack = 1e-12 * self.end.max(1.0);
        while self.next_out < self.outputs.len() && self.outputs[self.next_out] <= self.t + slack {
            let row = history_row(self.problem(), &mut self.ev, self.t, self.y[0])?;
            self.history.push(row);
            self.next_out += 1;
        }
        Ok(())
    }

    fn finish(self, method: &'static str) -> TensionSolution {
        TensionSolution {
            method,
            history: self.history,
            steps: self.steps,
            rejected_steps: self.rejected,
            rhs_evaluations: self.ev.count,
            lysis_events: self.lysis_events,
            records: self.records,
            final_state: self.y,
            tolerance: self.tol,
        }
    }
}

/// Solve `problem` with `stepper`: segment by segment between the breakpoints of the
/// right-hand side, stopping exactly on every output time.
pub(crate) fn drive(
    problem: &TensionProblem,
    opts: &SolverOptions,
    stepper: &mut dyn Stepper,
) -> Result<TensionSolution, TensionError> {
    opts.validate()?;
    let mut run = Run::start(problem, opts, stepper.estimator_order())?;
    for w in problem.segment_times_s().windows(2) {
        if w[1] > run.t {
            run.segment(stepper, w[0], w[1])?;
        }
    }
    Ok(run.finish(stepper.name()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The search finds an interior maximum to its 1e-6 bracket, and a maximum at either end.
    #[test]
    fn golden_maximum_finds_interior_and_end_maxima() {
        let (x, fx) = golden_maximum(-3.0, 2.0, |x| Ok(-(x - 0.7f64).powi(2) + 5.0)).unwrap();
        assert!(
            (x - 0.7).abs() < 1e-6 && (fx - 5.0).abs() < 1e-12,
            "{x} {fx}"
        );
        let (x, _) = golden_maximum(-3.0, 2.0, Ok).unwrap();
        assert!((x - 2.0).abs() < 1e-6, "{x}");
        let (x, _) = golden_maximum(-3.0, 2.0, |x| Ok(-x)).unwrap();
        assert!((x + 3.0).abs() < 1e-6, "{x}");
    }
}
