//! Unit tests of the points, scripts, output parsing and tables (no Surface Evolver needed).

use std::f64::consts::PI;
use std::path::PathBuf;

use super::cli::{neighbour, Run};
use super::cross::{cross_status, verdict};
use super::tables::median_range;
use super::*;

/// The paper's ramp (SI section 4 step 5): 10⁴ to 10⁸ by √10 is nine stages, ending exactly at Y.
#[test]
fn young_ramp_of_the_paper_has_nine_stages() {
    let p = EvolverProtocol::default();
    let s = p.young_stages(1e8);
    assert_eq!(s.len(), 9);
    assert_eq!(s[0], 1e4);
    assert_eq!(*s.last().unwrap(), 1e8);
    assert!(s
        .windows(2)
        .all(|w| (w[1] / w[0] - 10f64.sqrt()).abs() < 1e-9));
    // A target below 10⁴ is a single stage at the target.
    assert_eq!(p.young_stages(5e3), vec![5e3]);
}

const TARGETS: [f64; 3] = [1.0, 11.0, 4.0];

#[test]
fn evolver_output_with_small_step_is_converged() {
    let text = "NEWTON 1e8 3 2.6e1 1e-10 1.0\nFINAL 2.6e1 5e-10 1.0 3 3 0\n\
CONSTRAINTS 1.0 11.0000000011 4.0\nCLOCK 2.5\nWARNING 1825: Hessian not positive definite.\n";
    let r = parse_output(text, TARGETS, 1e-9);
    assert_eq!(r.status, EvolverStatus::Converged);
    assert!((r.energy_over_8pi_b.unwrap() - 26.0 / (8.0 * PI)).abs() < 1e-15);
    assert_eq!((r.newton_total, r.newton_final, r.warnings), (3, 3, 1));
    assert!((r.constraint_residual.unwrap() - 1e-10).abs() < 1e-12);
    assert_eq!(r.cpu_seconds, Some(2.5));
}

#[test]
fn evolver_output_over_budget_or_blown_up_is_not_a_number() {
    let budget = parse_output("FINAL 2.6e1 1e-5 0.5 120 120 0\n", TARGETS, 1e-9);
    assert_eq!(budget.status, EvolverStatus::Budget);
    let nan = parse_output("FINAL nan 1e-5 0.5 7 7 1\n", TARGETS, 1e-9);
    assert!(matches!(nan.status, EvolverStatus::BlewUp(_)), "{nan:?}");
    assert_eq!(nan.energy_over_8pi_b, None);
    // Killed mid-run: Newton lines but no final line.
    let cut = parse_output("NEWTON 1e8 1 3e1 1e-2 0.1\n", TARGETS, 1e-9);
    assert!(matches!(cut.status, EvolverStatus::BlewUp(_)), "{cut:?}");
    assert_eq!(cut.energy_over_8pi_b, None);
    // An undefined step (scale 0) never counts as converged.
    let zero = parse_output("FINAL 2.6e1 1e300 0 5 5 0\n", TARGETS, 1e-9);
    assert_eq!(zero.status, EvolverStatus::Budget);
    assert_eq!(zero.step, None);
}

#[test]
fn bad_point_set_names_the_valid_ones() {
    let e = Options::parse(&["--points".into(), "all".into()]).unwrap_err();
    assert!(e.to_string().contains("`all`") && e.to_string().contains("quick"));
    let o = Options::parse(&[
        "--points".into(),
        "paper".into(),
        "--out".into(),
        "x".into(),
    ])
    .unwrap();
    assert_eq!((o.points, o.out), (PointSet::Paper, PathBuf::from("x")));
}

/// `--cross-start` is off by default, on with the flag, and `converged` is the four points where
/// Evolver met the 10⁻⁹ step (t/R = 10⁻⁴, target 2500).
#[test]
fn cross_start_option_and_converged_points() {
    let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert!(!Options::parse(&[]).unwrap().cross_start);
    let o = Options::parse(&args(&["--points", "converged", "--cross-start"])).unwrap();
    assert_eq!((o.points, o.cross_start), (PointSet::Converged, true));
    let e = Options::parse(&args(&["--cross"])).unwrap_err().to_string();
    assert!(
        e.contains("`--cross`") && e.contains("--cross-start"),
        "{e}"
    );
    let e = Options::parse(&args(&["--points", "x"]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("converged"), "{e}");
    let pts = points(PointSet::Converged);
    let key: Vec<(f64, f64, f64)> = pts
        .iter()
        .map(|p| (p.alpha, p.phi_s, p.reduced_volume))
        .collect();
    assert_eq!(
        key,
        [
            (1.4, 0.02, 0.985),
            (2.1, 0.02, 0.985),
            (2.1, 0.08, 0.985),
            (2.1, 0.02, 0.995)
        ]
    );
    assert!(pts.iter().all(|p| p.thickness_over_radius == 1e-4
        && p.target_facets == 2500
        && !p.timing_row
        && p.outline_edge.is_none()));
    // Every one of them is a point of the paper set.
    assert!(pts.iter().all(|p| points(PointSet::Paper).contains(p)));
}

/// The cross-start script runs only the final stage at the target Y: no ramp, no `V`, no `g`,
/// the energy printed before the first move.
#[test]
fn cross_start_script_is_the_final_stage_only() {
    let p = EvolverProtocol::default();
    let s = cross_start_script(&p, 1e8);
    let body: Vec<&str> = s
        .lines()
        .skip_while(|l| !l.starts_with("lastic.modulus :="))
        .collect();
    assert!(body[0].contains("1.00000000000000000e8"), "{}", body[0]);
    assert!(body[1].starts_with("printf \"START "), "{}", body[1]);
    let text = body.join("\n");
    assert!(
        text.contains("while nk < 120 && full_step >= 1e-9"),
        "{text}"
    );
    assert!(text.contains("m 0\ng 1\n"), "{text}");
    assert!(
        !text.contains("fluid_average;") && !text.contains("g 20"),
        "{text}"
    );
    assert_eq!(s.matches("lastic.modulus :=").count(), 1);
    assert!(s.trim_end().ends_with("quit"));
    // The comparison script keeps its ramp: nine stages to 10⁸, each with V and g.
    let full = evolver_script(&p, 1e8);
    assert_eq!(full.matches("fluid_average; g 20;").count(), 9);
    assert!(!full.contains("START"));
}

#[test]
fn start_line_is_parsed() {
    let text = "START 2.6e1 1.0 11.0 4.000000004\nNEWTON 1e8 1 2.5e1 1e-10 1.0\n\
FINAL 2.5e1 5e-10 1.0 1 1 0\n";
    let r = parse_output(text, TARGETS, 1e-9);
    assert!((r.start_energy_over_8pi_b.unwrap() - 26.0 / (8.0 * PI)).abs() < 1e-15);
    assert!((r.start_constraint_residual.unwrap() - 1e-9).abs() < 1e-15);
    assert_eq!(r.status, EvolverStatus::Converged);
    let r = parse_output(
        "MOVES 3 9.4e-8\nFINAL 2.5e1 1e300 -1e-14 4 4 0\n",
        TARGETS,
        1e-9,
    );
    assert_eq!((r.moves, r.step), (Some((3, Some(9.4e-8))), None));
    assert_eq!(cross_status(&r), "no descent at iteration 4");
    // The comparison script prints no START line.
    let r = parse_output("FINAL 2.5e1 5e-10 1.0 1 1 0\n", TARGETS, 1e-9);
    assert_eq!(r.start_energy_over_8pi_b, None);
}

/// A cross-start row whose two runs failed (or were not run) has no NaN, the header's number of
/// cells, and "same" is `no`.
#[test]
fn cross_table_of_failed_runs_has_no_nan() {
    let ours = OursRun {
        error: None,
        energy_over_8pi_b: Some(1.03),
        step: Some(1e-12),
        constraint_residual: Some(1e-13),
        lowest_eigenvalue: Some(1e-3),
        solid_gaussian_curvature: Some(0.1),
        strain_over_8pi_b: Some(1e-4),
        iterations: 300,
        seconds: 30.0,
        cpu_seconds: None,
        positions: None,
        carried: None,
    };
    let mut from_ours = EvolverRun::failed(EvolverStatus::Timeout(300.0));
    from_ours.start_energy_over_8pi_b = Some(1.03 * (1.0 + 1e-13));
    let rows = [
        CrossRow {
            row: Row {
                point: points(PointSet::Converged)[0],
                facets: 8016,
                vertices: 4010,
                ours: ours.clone(),
                evolver: EvolverRun::failed(EvolverStatus::BlewUp("x".into())),
                warm: None,
            },
            evolver_from_ours: Some(from_ours),
            ours_from_evolver: Some(OursFromEvolver {
                error: Some("no convergence in 200 iterations".into()),
                start_energy_over_8pi_b: Some(1.05),
                energy_over_8pi_b: Some(1.031),
                step: Some(1e-4),
                lowest_eigenvalue: None,
                strain_over_8pi_b: None,
                iterations: 200,
                seconds: 60.0,
            }),
        },
        CrossRow {
            row: Row {
                point: points(PointSet::Converged)[1],
                facets: 10524,
                vertices: 5264,
                ours: OursRun {
                    error: Some("failed".into()),
                    energy_over_8pi_b: None,
                    ..ours
                },
                evolver: EvolverRun::failed(EvolverStatus::Timeout(300.0)),
                warm: None,
            },
            evolver_from_ours: None,
            ours_from_evolver: None,
        },
    ];
    assert!((rows[0].evolver_start_diff().unwrap() - 1e-13).abs() < 1e-14);
    assert!(!rows[0].evolver_stays() && !rows[0].ours_reaches());
    assert_eq!(
        (rows[0].evolver_verdict(), rows[0].ours_verdict()),
        ("no", "no")
    );
    assert_eq!(verdict(Some(-2e-4), false, false), "lower");
    assert_eq!(verdict(Some(-7e-10), false, true), "stays, no descent");
    assert_eq!(verdict(Some(-7e-10), false, false), "no");
    assert_eq!(verdict(Some(3e-6), false, true), "higher");
    assert_eq!(verdict(Some(1e-9), true, false), "yes");
    assert!((rows[0].ours_final_diff().unwrap() - 0.001 / 1.03).abs() < 1e-12);
    let csv = cross_to_csv(&rows);
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
    let count = |l: &str| {
        let mut quoted = false;
        1 + l
            .chars()
            .filter(|c| {
                if *c == '"' {
                    quoted = !quoted;
                }
                *c == ',' && !quoted
            })
            .count()
    };
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    for l in &lines[1..] {
        assert_eq!(count(l), count(lines[0]), "{l}");
    }
    let md = cross_to_markdown(&rows, &EvolverProtocol::default(), PointSet::Converged);
    assert!(!md.to_lowercase().contains("nan"), "{md}");
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
    assert_eq!(table.len(), 4);
    let cols = table[0].matches('|').count();
    assert!(table.iter().all(|l| l.matches('|').count() == cols), "{md}");
    assert!(md.contains("failed at 1.0310000000") && md.contains("not run: ours did not converge"));
}

#[test]
fn csv_has_no_nan_for_a_failed_run() {
    let rows = [Row {
        point: timing_point(),
        facets: 2568,
        vertices: 1286,
        ours: OursRun {
            error: Some("no convergence in 40 iterations: step 1e-3, \"x\"".into()),
            energy_over_8pi_b: None,
            step: Some(1e-3),
            constraint_residual: None,
            lowest_eigenvalue: None,
            solid_gaussian_curvature: None,
            strain_over_8pi_b: None,
            iterations: 40,
            seconds: 1.0,
            cpu_seconds: Some(0.9),
            positions: None,
            carried: None,
        },
        evolver: EvolverRun::failed(EvolverStatus::Timeout(300.0)),
        warm: None,
    }];
    let csv = to_csv(&rows);
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
    let md = to_markdown(&rows, &EvolverProtocol::default(), PointSet::Quick);
    assert!(
        md.contains("timeout after 300 s of CPU time") && md.contains("failed: no convergence")
    );
    assert!(!md.to_lowercase().contains("nan"), "{md}");
}

/// The end of the log of `compare-minimizer --points smoke` (Surface Evolver 2.70a, the first
/// three of 794 vertices kept): the last `hessian_seek` moved nothing with a negative scale, so the
/// script's full step is `(NaN)`: the run is out of budget with no step, never converged.
const CAPTURED_SMOKE_TAIL: &str = "NEWTON 1e+06 59 2.71448336229333620e+01 5.12756725967733473e-10 -1.17192982456140363e-01
  1. area:  12.5663706143592 energy:  27.1448336229334  scale: 0.100000
NEWTON 1e+06 60 2.71448336229333584e+01 4.89834395267507716e-10 1.00000000000000019e-01
  1. area:  12.5663706143592 energy:  27.1448336229334  scale: 5.29807e-08
NEWTON 1e+06 61 2.71448336229333584e+01 2.22044604925031308e-16 5.29806821052631742e-08
  1. area:  12.5663706143592 energy:  27.1448336229334  scale: -6.71089e-09
NEWTON 1e+06 62 2.71448336229333549e+01 2.42861286636752993e-17 -6.71088640000000234e-09
Enter command: printf \"STAGE %g %.17e %d\\n\", lastic.modulus, total_energy, nk
STAGE 1e+06 2.71448336229333549e+01 30
Enter command: printf \"FINAL %.17e %.17e %.17e %d %d %d\\n\", total_energy, full_step, last_hessian_scale, newton_total, nk, blown
FINAL 2.71448336229333549e+01 (NaN) -6.71088640000000234e-09 62 30 0
Enter command: printf \"CONSTRAINTS %.17e %.17e %.17e\\n\", sarea.value, farea.value, body[1].volume
CONSTRAINTS 1.00530964914873477e+00 1.15610609652104692e+01 4.12595835171461101e+00
Enter command: printf \"CLOCK %.6f\\n\", clock
CLOCK 6.389954
Enter command: foreach vertex vv do printf \"VERTEX %d %.17e %.17e %.17e\\n\", vv.id, vv.x, vv.y, vv.z
VERTEX 1 1.26235359709330851e-07 -3.43264287935871620e-07 2.44871673055961740e-02
VERTEX 2 1.37366665054596854e-01 -1.55739937241708025e-06 2.41913915938284443e-02
VERTEX 3 2.43792415584994787e-01 -2.14371792836207101e-08 2.33927457857988005e-02
";

#[test]
fn captured_smoke_log_is_a_budget_run_without_a_step() {
    let num = |s: &str| s.parse::<f64>().unwrap();
    // Targets A_solid, A_fluid and V of the smoke point, as its datafile writes them.
    let targets = [
        "1.00530964914873477e0",
        "1.15610609652104692e1",
        "4.12595835171461101e0",
    ]
    .map(num);
    let r = parse_output(CAPTURED_SMOKE_TAIL, targets, 1e-9);
    assert_eq!(r.status, EvolverStatus::Budget);
    assert_eq!(r.step, None);
    assert_eq!(r.scale, Some(num("-6.71088640000000234e-09")));
    assert_eq!((r.newton_total, r.newton_final, r.warnings), (62, 30, 0));
    let e = num("2.71448336229333549e+01");
    assert_eq!(r.energy_over_8pi_b, Some(e / (8.0 * PI)));
    assert_eq!(r.cpu_seconds, Some(6.389954));
    assert_eq!(r.constraint_residual, Some(0.0));
    let x = r.positions.unwrap();
    assert_eq!(x.len(), 9);
    assert_eq!(x[3], num("1.37366665054596854e-01"));
}

/// A carried state of `p`'s mesh spec (placeholder coordinates: only its identity matters here).
fn carried_of(p: &Point) -> minimize::CarriedState {
    minimize::CarriedState {
        spec: p.spec(),
        state: vec![p.reduced_volume],
        mirrored_state: None,
        polished_half_turn: false,
        young_modulus: 1e8,
    }
}

/// In the paper set every v̄ = 0.995 point starts warm from the v̄ = 0.985 point of its α and φs,
/// and no other point has a neighbour (the timing row's mesh differs from the grid's).
#[test]
fn paper_points_pair_each_upper_volume_with_its_lower_neighbour() {
    let pts = points(PointSet::Paper);
    let mut done = Vec::new();
    let mut paired = 0;
    for p in &pts {
        match neighbour(&done, p) {
            Some((q, c)) => {
                assert_eq!(p.reduced_volume, 0.995, "{p:?}");
                assert_eq!(
                    (q.alpha, q.phi_s, q.reduced_volume),
                    (p.alpha, p.phi_s, 0.985)
                );
                assert_eq!(q.spec(), p.spec());
                assert_eq!(c.state, vec![0.985]);
                paired += 1;
            }
            None => assert!(p.reduced_volume == 0.985, "{p:?}"),
        }
        done.push((*p, carried_of(p)));
    }
    assert_eq!(paired, 8);
    // The nearest lower v̄ is chosen; a higher v̄, another mesh or another t/R is no neighbour.
    let base = points(PointSet::Smoke)[0];
    let at = |v: f64| Point {
        reduced_volume: v,
        ..base
    };
    let done: Vec<_> = [0.98, 0.99, 0.999]
        .iter()
        .map(|&v| (at(v), carried_of(&at(v))))
        .collect();
    assert_eq!(neighbour(&done, &at(0.995)).unwrap().0.reduced_volume, 0.99);
    assert!(neighbour(&done, &at(0.97)).is_none());
    let other_mesh = Point {
        target_facets: 301,
        ..at(0.995)
    };
    let other_t = Point {
        thickness_over_radius: 1e-4,
        ..at(0.995)
    };
    assert!(neighbour(&done, &other_mesh).is_none() && neighbour(&done, &other_t).is_none());
}

#[test]
fn median_and_range_of_odd_even_and_empty_lists() {
    assert_eq!(median_range(vec![3.0, 1.0, 2.0]), Some((2.0, 1.0, 3.0)));
    assert_eq!(
        median_range(vec![4.0, 1.0, 2.0, 10.0]),
        Some((3.0, 1.0, 10.0))
    );
    assert_eq!(median_range(Vec::new()), None);
}

/// A row with a warm run and one without: the warm columns are filled or `–`, every line of the
/// tables has the header's number of cells, and the ratios are Evolver's CPU time over ours.
#[test]
fn warm_columns_are_filled_where_a_neighbour_ran() {
    let ours = OursRun {
        error: None,
        energy_over_8pi_b: Some(1.02),
        step: Some(1e-12),
        constraint_residual: Some(1e-13),
        lowest_eigenvalue: Some(1e-3),
        solid_gaussian_curvature: Some(0.1),
        strain_over_8pi_b: Some(1e-4),
        iterations: 300,
        seconds: 5.0,
        cpu_seconds: Some(4.0),
        positions: None,
        carried: None,
    };
    let mut evolver = EvolverRun::failed(EvolverStatus::Budget);
    evolver.energy_over_8pi_b = Some(1.05);
    evolver.cpu_seconds = Some(80.0);
    let cold = Row {
        point: points(PointSet::Paper)[1],
        facets: 7728,
        vertices: 3866,
        ours: ours.clone(),
        evolver: evolver.clone(),
        warm: None,
    };
    let warm = Row {
        point: points(PointSet::Paper)[9],
        warm: Some(WarmRun {
            from_reduced_volume: 0.985,
            run: OursRun {
                energy_over_8pi_b: Some(1.02 * (1.0 + 1e-10)),
                iterations: 40,
                cpu_seconds: Some(1.0),
                ..ours
            },
            fallback: None,
        }),
        ..cold.clone()
    };
    assert_eq!(
        (cold.cpu_ratio(), cold.warm_cpu_ratio()),
        (Some(20.0), None)
    );
    assert_eq!(warm.warm_cpu_ratio(), Some(80.0));
    assert!((warm.warm_rel_diff().unwrap() - 1e-10).abs() < 1e-15);
    let rows = [cold, warm];
    let md = to_markdown(&rows, &EvolverProtocol::default(), PointSet::Paper);
    // The comparison table: its header, its separator and one line per row.
    let table: Vec<&str> = md
        .lines()
        .skip_while(|l| !l.starts_with("| α | φs | v̄ | t/R | facets"))
        .take_while(|l| l.starts_with('|'))
        .filter(|l| !l.starts_with("|---"))
        .collect();
    assert_eq!(table.len(), 3, "{md}");
    let cols = table[0].matches('|').count();
    assert!(table.iter().all(|l| l.matches('|').count() == cols), "{md}");
    assert!(
        table[1].ends_with(" – | – | – | – | – | – |"),
        "{}",
        table[1]
    );
    assert!(
        table[2].ends_with(" 0.985 | 40 | 1.0 | 1.02000000 | +1.00e-10 | 80.0 |"),
        "{}",
        table[2]
    );
    assert!(
        md.contains("same two-cap start: median 20.0, range 20.0–20.0 over 2 rows"),
        "{md}"
    );
    assert!(
        md.contains("lower v̄ (same α, φs, t/R, mesh): median 80.0, range 80.0–80.0 over 1 rows"),
        "{md}"
    );
    let csv = to_csv(&rows);
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for l in &lines[1..] {
        assert_eq!(split_csv(l).len(), header.len(), "{l}");
    }
    let cells = split_csv(lines[2]);
    assert_eq!(cells[col("warm_iterations")], "40");
    assert_eq!(cells[col("warm_cpu_time_ratio")], "80");
    assert_eq!(cells[col("cpu_time_ratio")], "20");
    assert_eq!(split_csv(lines[1])[col("warm_status")], "no neighbour");
}

/// Splits a CSV line at the commas outside double quotes (quotes removed).
fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            c => cells.last_mut().unwrap().push(c),
        }
    }
    cells
}

/// Warm and cold runs of one point end at minima of the same energy on the same mesh within this
/// relative difference. Both converge to a 10⁻⁹ Newton step, but the two paths (the volume stage
/// at the neighbour's stiffness, against the stiffness ramp from the two-cap start) can end in
/// distinct nearby minima, of the size of the discretisation error: measured 3.6·10⁻⁴ apart on the
/// smoke mesh at v̄ = 0.99 (warm lower) and 1.7·10⁻⁴ on a paper-set mesh (α = 2.1, φs = 0.02,
/// v̄ = 0.985, two cold paths). A warm run that lost the shape or stopped early is off by more
/// (at v̄ = 0.995 the smoke pair's warm run ends 4.5·10⁻³ above the cold one, see
/// docs/measurements/evolver-comparison.md).
const WARM_SAME_MINIMUM: f64 = 1e-3;

/// The smoke point and the same point at v̄ = 0.99 with Surface Evolver (skipped without it): the
/// second is also relaxed warm from the first's converged state, converges, and ends within
/// [`WARM_SAME_MINIMUM`] of its cold run; the first, without a neighbour, has no warm run.
#[test]
fn warm_start_reaches_the_cold_minimum_with_evolver() {
    let Some(exe) = elastic::evolver::evolver_executable() else {
        eprintln!(
            "skipped: Surface Evolver (`evolver-nox-d` on PATH or $EVOLVER) is not installed"
        );
        return;
    };
    let smoke = points(PointSet::Smoke)[0];
    let pts = [
        smoke,
        Point {
            reduced_volume: 0.99,
            ..smoke
        },
    ];
    let protocol = EvolverProtocol {
        final_newton: 30,
        timeout: std::time::Duration::from_secs(60),
        ..EvolverProtocol::default()
    };
    let run = Run {
        exe: &exe,
        protocol: &protocol,
        set: PointSet::Smoke,
        cross_start: false,
    };
    let dir = std::env::temp_dir().join(format!("xtask-warm-start-{}", std::process::id()));
    let md = run.points(&dir, &pts).unwrap();
    let csv = std::fs::read_to_string(dir.join("minimizer_vs_evolver.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3, "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let first = split_csv(lines[1]);
    let second = split_csv(lines[2]);
    assert_eq!(first[col("warm_status")], "no neighbour", "{csv}");
    assert_eq!(second[col("warm_status")], "converged", "{csv}");
    assert_eq!(second[col("warm_fallback")], "", "{csv}");
    assert_eq!(second[col("warm_from_reduced_volume")], "0.985");
    assert_eq!(second[col("reduced_volume")], "0.99");
    let num = |cells: &[String], name: &str| -> f64 {
        cells[col(name)]
            .parse()
            .unwrap_or_else(|_| panic!("`{name}` = `{}` in {csv}", cells[col(name)]))
    };
    let cold = num(&second, "ours_energy_over_8pi_b");
    let warm = num(&second, "warm_energy_over_8pi_b");
    assert!(
        ((warm - cold) / cold).abs() <= WARM_SAME_MINIMUM,
        "warm {warm}, cold {cold}"
    );
    assert_eq!(num(&second, "warm_rel_diff_vs_cold"), (warm - cold) / cold);
    assert!(num(&second, "warm_step") < 1e-9 && num(&second, "warm_iterations") >= 1.0);
    let ratio = num(&second, "warm_cpu_time_ratio");
    let expected = num(&second, "evolver_cpu_seconds") / num(&second, "warm_cpu_seconds");
    assert!(
        (ratio - expected).abs() <= 1e-12 * expected,
        "{ratio} {expected}"
    );
    assert!(md.contains(" – | – | – | – | – | – |"), "{md}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `pairs` is the paper grid without the timing row, every v̄ = 0.995 point right after the
/// v̄ = 0.985 point it starts warm from.
#[test]
fn pairs_are_the_paper_grid_with_each_pair_consecutive() {
    let pairs = points(PointSet::Pairs);
    let paper = points(PointSet::Paper);
    assert_eq!(pairs.len(), paper.len() - 1);
    assert!(pairs.iter().all(|p| paper.contains(p) && !p.timing_row));
    assert_eq!(PointSet::parse("pairs").unwrap(), PointSet::Pairs);
    let mut done = Vec::new();
    for (i, p) in pairs.iter().enumerate() {
        let warm = neighbour(&done, p).map(|(q, _)| *q);
        if i % 2 == 1 {
            assert_eq!(warm, Some(pairs[i - 1]), "{p:?}");
        } else {
            assert_eq!((p.reduced_volume, warm), (0.985, None), "{p:?}");
        }
        done.push((*p, carried_of(p)));
    }
}
