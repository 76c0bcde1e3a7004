//! Peer comparison: the crate's solvers of eq 5 against diffsol 0.19 (BDF,
//! TR-BDF2, ESDIRK34 and the explicit Tsitouras 4(5)) on the same problem.
//!
//! Cases: 70 wt% DPPC, 0.3 °C/min from 40 to 22 °C, D = 30 µm (the sharpest liquidus entry) and
//! D = 1 µm (k'' ≈ 1.2 s⁻¹, stiff over the 3600 s ramp). Error: max over the output rows of
//! |τ − τ_ref| / max |τ_ref| and the relative error of τ at the end, against the convolution
//! solver at rtol 1e-13. The output rows are the 19 equally spaced times (every 1 K) plus the
//! liquidus entry; our solvers stop on them, diffsol interpolates its dense output there.
//!
//! diffsol integrates u alone (one state; ℓ does not enter du/dt with constant k''), with the
//! right-hand side of eq 5 written here from public pieces of the crate:
//!
//! du/dt = −k'' u − (1 + u) κ'(T) dT/dt,  κ' = κ_F (1 − φs) + κ_S φs − ΔA dφs/dT,
//!
//! and its Jacobian-vector product (−k'' − κ' dT/dt) v. Two ways across the liquidus kink:
//! "restart" builds a fresh diffsol problem on each smooth segment of
//! [`TensionProblem::segment_times_s`] (φs ≡ 0 on a segment above the liquidus, as in our
//! driver), "through" integrates 0 → end in one go and lets the error control find the kink.
//!
//! Before the criterion groups, `main` prints the accuracy / work table (steps, RHS and Jacobian
//! evaluations, time of one solve: the best of five batches). Run:
//! `cargo bench -p tension --bench peers -- --warm-up-time 1 --measurement-time 3`.

use criterion::Criterion;
use diffsol::{
    DiffsolError, NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverStopReason, Vector,
};
use std::cell::Cell;
use std::hint::black_box;
use std::time::Instant;
use tension::{
    solve_convolution, CoolingProgram, Membrane, Method, ModelOptions, PhysicalProperties,
    SolverOptions, TensionProblem,
};

type M = NalgebraMat<f64>;
type Ls = NalgebraLU<f64>;

/// History rows of every solve (every 1 K of the ramp, plus the liquidus entry).
const OUTPUT_POINTS: usize = 19;
/// Tolerances of the comparison.
const TOLERANCES: [f64; 2] = [1e-6, 1e-9];

/// A diffsol method.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Peer {
    Bdf,
    TrBdf2,
    Esdirk34,
    Tsit45,
}

impl Peer {
    const ALL: [Peer; 4] = [Peer::Bdf, Peer::TrBdf2, Peer::Esdirk34, Peer::Tsit45];
    fn name(self) -> &'static str {
        match self {
            Peer::Bdf => "diffsol bdf",
            Peer::TrBdf2 => "diffsol tr_bdf2",
            Peer::Esdirk34 => "diffsol esdirk34",
            Peer::Tsit45 => "diffsol tsit45",
        }
    }
}

/// Result of one solve: τ at the output times, and the work it took.
#[derive(Debug, Clone, Default)]
struct Run {
    tension_mn_per_m: Vec<f64>,
    steps: usize,
    rhs_evaluations: usize,
    jacobian_evaluations: usize,
}

fn problem(diameter_um: f64) -> TensionProblem {
    TensionProblem::for_membrane(
        Membrane::from_wt_percent(70.0).expect("70 wt% is a paper composition"),
        diameter_um,
        CoolingProgram::linear_ramp(40.0, 22.0, 0.3).expect("valid ramp"),
        PhysicalProperties::default(),
        ModelOptions::default(),
    )
    .expect("valid problem")
}

fn our_options(rtol: f64) -> SolverOptions {
    SolverOptions {
        output_points: OUTPUT_POINTS,
        ..SolverOptions::with_rtol(rtol)
    }
}

fn ours(p: &TensionProblem, method: Method, rtol: f64) -> Result<Run, String> {
    let sol = method
        .solve(p, &our_options(rtol))
        .map_err(|e| e.to_string())?;
    Ok(Run {
        tension_mn_per_m: sol.history.iter().map(|r| r.tension_mn_per_m).collect(),
        steps: sol.steps,
        rhs_evaluations: sol.rhs_evaluations,
        jacobian_evaluations: 0,
    })
}

/// Step `solver` to its stop time, writing u at every output time it passes into `u_out`.
fn run_segment<'a, Eqn, S>(
    solver: &mut S,
    stop_s: f64,
    outputs: &[f64],
    next: &mut usize,
    u_out: &mut Vec<f64>,
) -> Result<f64, DiffsolError>
where
    Eqn: OdeEquations<T = f64> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    solver.set_stop_time(stop_s)?;
    loop {
        let reason = solver.step()?;
        let t = solver.state().t;
        while *next < outputs.len() && outputs[*next] <= t {
            let y = solver.interpolate(outputs[*next])?;
            u_out.push(y.get_index(0));
            *next += 1;
        }
        if matches!(reason, OdeSolverStopReason::TstopReached) {
            return Ok(solver.state().y.get_index(0));
        }
    }
}

/// Solve eq 5 with diffsol; `restart`: one diffsol problem per smooth segment.
fn diffsol_solve(
    p: &TensionProblem,
    peer: Peer,
    rtol: f64,
    outputs: &[f64],
    restart: bool,
) -> Result<Run, DiffsolError> {
    let k = p.k_double_prime_per_s();
    let kappa_f = p.properties().thermal_expansivity_fluid_per_c;
    let ka = p.properties().area_modulus_mn_per_m;
    let t_liq = p.membrane().liquidus_temperature_c();
    let end = p.end_time_s();
    let segments: Vec<f64> = if restart {
        p.segment_times_s().to_vec()
    } else {
        vec![0.0, end]
    };
    let rhs_count = Cell::new(0usize);
    let jac_count = Cell::new(0usize);
    let mut steps = 0;
    let mut u = 0.0;
    let mut u_out = vec![0.0];
    let mut next = 1;
    for w in segments.windows(2) {
        let (a, b) = (w[0], w[1]);
        let mid = 0.5 * (a + b);
        // restart: the segment's side of the liquidus decides φs ≡ 0, also at its end point
        let fluid = restart && p.cooling().temperature_c(mid) > t_liq;
        // g(t) = κ'(T(t)) dT/dt on this segment
        let g = move |t: f64| -> f64 {
            let (temp, rate, _) = p.cooling().evaluate_on_piece_of(t, mid);
            let kappa = if fluid {
                kappa_f
            } else {
                p.equilibrium_area()
                    .effective_expansivity_per_c(temp)
                    .unwrap_or(f64::NAN)
            };
            kappa * rate
        };
        let (rc, jc) = (&rhs_count, &jac_count);
        let mut ode = OdeBuilder::<M>::new()
            .t0(a)
            .rtol(rtol)
            .atol([1e-3 * rtol])
            .rhs_implicit(
                move |x, _p, t, y| {
                    rc.set(rc.get() + 1);
                    y[0] = -k * x[0] - (1.0 + x[0]) * g(t);
                },
                move |_x, _p, t, v, y| {
                    jc.set(jc.get() + 1);
                    y[0] = (-k - g(t)) * v[0];
                },
            )
            .init(move |_p, _t, y| y[0] = u, 1)
            .build()?;
        // the crate's own step limit (diffsol's default is 5000 per problem)
        ode.ode_options.max_number_timesteps = 100_000;
        u = match peer {
            Peer::Bdf => {
                let mut s = ode.bdf::<Ls>()?;
                let u1 = run_segment(&mut s, b, outputs, &mut next, &mut u_out)?;
                steps += s.get_statistics().number_of_steps;
                u1
            }
            Peer::TrBdf2 => {
                let mut s = ode.tr_bdf2::<Ls>()?;
                let u1 = run_segment(&mut s, b, outputs, &mut next, &mut u_out)?;
                steps += s.get_statistics().number_of_steps;
                u1
            }
            Peer::Esdirk34 => {
                let mut s = ode.esdirk34::<Ls>()?;
                let u1 = run_segment(&mut s, b, outputs, &mut next, &mut u_out)?;
                steps += s.get_statistics().number_of_steps;
                u1
            }
            Peer::Tsit45 => {
                let mut s = ode.tsit45()?;
                let u1 = run_segment(&mut s, b, outputs, &mut next, &mut u_out)?;
                steps += s.get_statistics().number_of_steps;
                u1
            }
        };
    }
    assert_eq!(u_out.len(), outputs.len(), "every output time reached");
    Ok(Run {
        tension_mn_per_m: u_out.iter().map(|u| ka * u).collect(),
        steps,
        rhs_evaluations: rhs_count.get(),
        jacobian_evaluations: jac_count.get(),
    })
}

/// The case: problem, output times and reference τ (convolution solver at rtol 1e-13).
struct Case {
    name: &'static str,
    problem: TensionProblem,
    outputs: Vec<f64>,
    reference: Vec<f64>,
}

fn cases() -> Vec<Case> {
    [("70 wt%, D = 30 µm", 30.0), ("70 wt%, D = 1 µm", 1.0)]
        .into_iter()
        .map(|(name, d)| {
            let problem = problem(d);
            let sol = solve_convolution(&problem, &our_options(1e-13)).expect("reference");
            Case {
                name,
                outputs: sol.history.iter().map(|r| r.time_s).collect(),
                reference: sol.history.iter().map(|r| r.tension_mn_per_m).collect(),
                problem,
            }
        })
        .collect()
}

/// (max over rows of |τ − τ_ref| / max |τ_ref|, |τ_end − τ_ref,end| / |τ_ref,end|).
fn errors(run: &Run, reference: &[f64]) -> (f64, f64) {
    assert_eq!(run.tension_mn_per_m.len(), reference.len());
    let scale = reference.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let max = run
        .tension_mn_per_m
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale;
    let (a, b) = (
        run.tension_mn_per_m[reference.len() - 1],
        reference[reference.len() - 1],
    );
    (max, (a - b).abs() / b.abs())
}

/// Seconds for one call of `f`: the best of `batches` batches of at least `batch_s` each.
fn seconds_per_call(batches: usize, batch_s: f64, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..batches {
        let start = Instant::now();
        let mut n = 0u32;
        while start.elapsed().as_secs_f64() < batch_s || n == 0 {
            f();
            n += 1;
        }
        best = best.min(start.elapsed().as_secs_f64() / f64::from(n));
    }
    best
}

/// One solver of the comparison.
#[derive(Debug, Clone, Copy)]
enum Solver {
    Ours(Method),
    Diffsol { peer: Peer, restart: bool },
}

impl Solver {
    fn all() -> Vec<Solver> {
        let mut v: Vec<Solver> = Method::ALL.iter().map(|&m| Solver::Ours(m)).collect();
        for restart in [true, false] {
            v.extend(
                Peer::ALL
                    .iter()
                    .map(|&peer| Solver::Diffsol { peer, restart }),
            );
        }
        v
    }
    fn label(self) -> String {
        match self {
            Solver::Ours(m) => format!("tension {}", m.name()),
            Solver::Diffsol { peer, restart } => {
                format!(
                    "{} ({})",
                    peer.name(),
                    if restart { "restart" } else { "through" }
                )
            }
        }
    }
    fn run(self, case: &Case, rtol: f64) -> Result<Run, String> {
        match self {
            Solver::Ours(m) => ours(&case.problem, m, rtol),
            Solver::Diffsol { peer, restart } => {
                diffsol_solve(&case.problem, peer, rtol, &case.outputs, restart)
                    .map_err(|e| e.to_string())
            }
        }
    }
}

fn print_table(cases: &[Case]) {
    println!("\n## Peer comparison: eq 5, 70 wt% DPPC, 0.3 °C/min, 40 → 22 °C\n");
    println!(
        "| case | solver | rtol | max error | end error | steps | RHS evals | Jacobian evals | time (ms) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for case in cases {
        for &rtol in &TOLERANCES {
            for solver in Solver::all() {
                let run = match solver.run(case, rtol) {
                    Ok(run) => run,
                    Err(e) => {
                        println!(
                            "| {} | {} | {rtol:.0e} | failed: {e} |||||",
                            case.name,
                            solver.label()
                        );
                        continue;
                    }
                };
                let (max, end) = errors(&run, &case.reference);
                let secs = seconds_per_call(5, 0.05, || {
                    black_box(solver.run(case, rtol).ok());
                });
                println!(
                    "| {} | {} | {:.0e} | {:.2e} | {:.2e} | {} | {} | {} | {:.3} |",
                    case.name,
                    solver.label(),
                    rtol,
                    max,
                    end,
                    run.steps,
                    run.rhs_evaluations,
                    run.jacobian_evaluations,
                    secs * 1e3
                );
            }
        }
    }
    println!();
}

/// Work to reach a given max error, over the tolerance ladder 1e-3 ... 1e-12 (the loosest rtol
/// that reaches it): compares the solvers at equal accuracy instead of equal tolerance.
fn print_matched_accuracy(cases: &[Case]) {
    const TARGETS: [f64; 3] = [1e-6, 1e-9, 1e-11];
    let ladder: Vec<f64> = (3..=12).map(|e| 10f64.powi(-e)).collect();
    println!(
        "## Work to reach a max error (loosest rtol of the ladder 1e-3 ... 1e-12 that does)\n"
    );
    println!("| case | solver | max error <= 1e-6 | max error <= 1e-9 | max error <= 1e-11 |");
    println!("|---|---|---|---|---|");
    for case in cases {
        for solver in Solver::all() {
            let mut failures = Vec::new();
            let runs: Vec<(f64, f64, f64, usize)> = ladder
                .iter()
                .filter_map(|&rtol| match solver.run(case, rtol) {
                    Ok(run) => {
                        let (max, _) = errors(&run, &case.reference);
                        let secs = seconds_per_call(3, 0.02, || {
                            black_box(solver.run(case, rtol).ok());
                        });
                        Some((rtol, max, secs, run.rhs_evaluations))
                    }
                    Err(e) => {
                        failures.push(format!("rtol {rtol:.0e}: {e}"));
                        None
                    }
                })
                .collect();
            let cells: Vec<String> = TARGETS
                .iter()
                .map(|&target| {
                    // the loosest tolerance that reaches the target (work grows as rtol falls)
                    runs.iter()
                        .find(|r| r.1 <= target)
                        .map_or("not reached".to_string(), |r| {
                            format!("{:.3} ms ({} RHS, rtol {:.0e})", r.2 * 1e3, r.3, r.0)
                        })
                })
                .collect();
            println!(
                "| {} | {} | {} |",
                case.name,
                solver.label(),
                cells.join(" | ")
            );
            for f in failures {
                println!("|  | (failed at {f}) ||||");
            }
        }
    }
    println!();
}

fn bench_peers(c: &mut Criterion, cases: &[Case]) {
    for case in cases {
        for &rtol in &TOLERANCES {
            let mut g = c.benchmark_group(format!("peers {} rtol {rtol:.0e}", case.name));
            let solvers = Method::ALL
                .iter()
                .map(|&m| Solver::Ours(m))
                .chain(Peer::ALL.iter().map(|&peer| Solver::Diffsol {
                    peer,
                    restart: true,
                }));
            for solver in solvers {
                g.bench_function(solver.label(), |b| {
                    b.iter(|| black_box(solver.run(case, black_box(rtol)).expect("solve")))
                });
            }
            g.finish();
        }
    }
}

fn main() {
    let cases = cases();
    // `cargo bench` passes --bench; `cargo test --benches` does not: then only check that every
    // solver runs once (a smoke test, no timings)
    let args: Vec<String> = std::env::args().collect();
    let benching = args.iter().any(|a| a == "--bench");
    if !benching {
        for case in &cases {
            for solver in Solver::all() {
                let run = solver.run(case, 1e-6).expect("solve");
                let (max, _) = errors(&run, &case.reference);
                assert!(
                    max.is_finite() && max < 1e-2,
                    "{} {}: {max}",
                    case.name,
                    solver.label()
                );
            }
        }
        return;
    }
    if !args.iter().any(|a| a == "--list") {
        print_table(&cases);
        print_matched_accuracy(&cases);
    }
    let mut c = Criterion::default().configure_from_args();
    bench_peers(&mut c, &cases);
    c.final_summary();
}
