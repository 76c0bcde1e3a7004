//! The axisymmetric reference (`tests::axisymmetric`): its discretisation, derivatives,
//! constrained Newton and limits against exact results.

use std::f64::consts::PI;
use tests::axisymmetric::model::{ensemble_targets, Meridian};
use tests::axisymmetric::{ladder_from, solve, solve_on, AxisymmetricError, Point, Start};

/// Flat coordinates of the nodes of `grid` on the unit circle at the arc lengths it prescribes
/// (solid reference radii, then the fluid fractions of the rest of the half circle).
fn on_unit_sphere(m: &Meridian) -> Vec<f64> {
    let g = &m.grid;
    let rho0 = g.reference_radii[g.solid_segments()];
    let mut arcs = g.reference_radii.clone();
    let mut s = rho0;
    for w in &g.fluid_fractions {
        s += w * (PI - rho0);
        arcs.push(s);
    }
    let n = arcs.len() - 1;
    arcs[n] = PI;
    arcs.iter()
        .flat_map(|&s| [if s == PI { 0.0 } else { s.sin() }, s.cos() - 1.0])
        .collect()
}

fn meridian(point: &Point, segments: usize, level: u32) -> Meridian {
    Meridian::new(
        point.grid(segments, level).unwrap(),
        point.young_modulus(),
        point.poisson_ratio,
        ensemble_targets(point.solid_area_fraction, point.reduced_volume),
    )
}

#[test]
fn a_sphere_has_unit_bending_energy_to_second_order() {
    // The graded grid of a composite point, every node on the unit sphere.
    let point = Point::new(1e-2, 0.08, 0.99);
    let err: Vec<f64> = (0..3)
        .map(|level| {
            let m = meridian(&point, 100, level);
            let (bend, _) = m.energy_parts(&on_unit_sphere(&m));
            bend / (8.0 * PI) - 1.0
        })
        .collect();
    for w in err.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((order - 2.0).abs() < 0.1, "errors {err:?}");
    }
    assert!(err[2].abs() < 1e-4, "errors {err:?}");
}

#[test]
fn the_newton_system_is_the_exact_derivative_of_the_lagrangian() {
    let point = Point::new(1e-2, 0.08, 0.99);
    let m = meridian(&point, 24, 0);
    // a non-trivial state: the sphere with a wobble
    let mut x = on_unit_sphere(&m);
    for (i, v) in x.iter_mut().enumerate().skip(2) {
        *v += 0.01 * ((i as f64) * 0.7).sin();
    }
    let n = x.len() / 2 - 1;
    x[2 * n] = 0.0;
    let k = m.n_constraints();
    let lambda: Vec<f64> = (0..k).map(|j| 0.3 + 0.1 * j as f64).collect();
    let lagrangian = |x: &[f64]| {
        let (b, s) = m.energy_parts(x);
        let kkt = m.assemble(x, &vec![0.0; k]);
        // constraint values from the assembled residual rows
        let c = &kkt.residual[m.n_free()..];
        b + s + c.iter().zip(&lambda).map(|(c, l)| c * l).sum::<f64>()
    };
    let kkt = m.assemble(&x, &lambda);
    let nf = m.n_free();
    let h = 1e-6;
    let mut dense = vec![vec![0.0; nf + k]; nf + k];
    for &(r, c, v) in &kkt.entries {
        dense[r][c] += v;
    }
    let mut worst: f64 = 0.0;
    for i in 0..nf {
        let mut e = vec![0.0; nf];
        e[i] = 1.0;
        let (mut xp, mut xm) = (x.clone(), x.clone());
        m.add_step(&mut xp, &e, h);
        m.add_step(&mut xm, &e, -h);
        let fd = (lagrangian(&xp) - lagrangian(&xm)) / (2.0 * h);
        let scale = kkt.residual[i].abs().max(1.0);
        worst = worst.max((fd - kkt.residual[i]).abs() / scale);
        // the Hessian column against the difference of residuals
        let (rp, rm) = (
            m.assemble(&xp, &lambda).residual,
            m.assemble(&xm, &lambda).residual,
        );
        for j in 0..nf + k {
            let fd = (rp[j] - rm[j]) / (2.0 * h);
            let scale = dense[j][i].abs().max(1.0);
            worst = worst.max((fd - dense[j][i]).abs() / scale);
        }
    }
    assert!(worst < 1e-5, "largest relative mismatch {worst:e}");
}

#[test]
fn a_nearly_spherical_fluid_vesicle_costs_two_per_unit_deflation() {
    // Quasi-spherical limit: the l = 2 mode costs ΔE = 6B ΔA, and ΔA = (8π/3)(1 − v̄), so
    // e = 1 + 2(1 − v̄) + O((1 − v̄)^{3/2}); the prolate (the lower, from its start) is found.
    let mut excess = Vec::new();
    for v in [0.99, 0.999] {
        let point = Point::new(1e-2, 0.0, v);
        let l = ladder_from(&point, 100, 3, Some(Start::Prolate)).unwrap();
        assert!(l.error_estimate < 1e-5, "error {:e}", l.error_estimate);
        let fine = &l.levels[2].solution;
        assert!(fine.step < 1e-12, "step {:e}", fine.step);
        assert!((fine.reduced_volume() - v).abs() < 1e-10);
        excess.push((l.extrapolated - 1.0) / (1.0 - v) - 2.0);
    }
    // the correction shrinks like √(1 − v̄): by √10 from 0.99 to 0.999
    assert!(excess[1].abs() < 0.03, "{excess:?}");
    assert!(
        (excess[0] / excess[1] - 10f64.sqrt()).abs() < 0.5,
        "{excess:?}"
    );
    // and the prolate lies below the oblate
    let oblate = solve_on(
        &Point::new(1e-2, 0.0, 0.99),
        Point::new(1e-2, 0.0, 0.99).grid(100, 0).unwrap(),
        Start::Oblate,
    )
    .unwrap();
    let prolate = solve(&Point::new(1e-2, 0.0, 0.99), 100).unwrap();
    assert_eq!(prolate.start, Start::Prolate);
    assert!(prolate.energy_over_8pi_b < oblate.energy_over_8pi_b);
}

#[test]
fn the_volume_multiplier_is_the_derivative_of_the_energy() {
    // The discrete first law: de/dv̄ = (dE/dV)(4π/3)/(8π) = −p/6, exact on one grid (the
    // envelope theorem); the central differences at δ and 2δ, combined to O(δ⁴), match it.
    let (v, d) = (0.995, 1e-4);
    let point = |v| Point::new(1e-2, 0.08, v);
    let grid = point(v).grid(100, 0).unwrap();
    let at = |v| solve_on(&point(v), grid.clone(), Start::Oblate).unwrap();
    let e = |v| at(v).energy_over_8pi_b;
    let slope = |d: f64| (e(v + d) - e(v - d)) / (2.0 * d);
    let richardson = (4.0 * slope(d) - slope(2.0 * d)) / 3.0;
    let expected = -at(v).pressure / 6.0;
    assert!(
        (richardson / expected - 1.0).abs() < 1e-5,
        "de/dv̄ {richardson} against −p/6 {expected}"
    );
}

#[test]
fn the_composite_energy_converges_at_second_order_to_a_millionth() {
    // t/R = 1e-2, φs = 0.08, v̄ = 0.995 (axisymmetric in 3D too): 200, 400, 800, 1600 segments,
    // each level from the one before.
    let l = ladder_from(&Point::new(1e-2, 0.08, 0.995), 200, 4, Some(Start::Oblate)).unwrap();
    let order = l.observed_order.expect("monotone ladder");
    assert!((order - 2.0).abs() < 0.05, "order {order}");
    for level in &l.levels {
        assert!(
            level.solution.step < 1e-12,
            "step {:e}",
            level.solution.step
        );
        assert!((level.solution.reduced_volume() - 0.995).abs() < 1e-10);
    }
    // the four levels' differences fall by 4 at every halving
    let e: Vec<f64> = l
        .levels
        .iter()
        .map(|l| l.solution.energy_over_8pi_b)
        .collect();
    for w in e.windows(3) {
        let ratio = (w[1] - w[0]) / (w[2] - w[1]);
        assert!((ratio - 4.0).abs() < 0.2, "ratio {ratio} of {e:?}");
    }
    assert!(l.error_estimate < 1e-6, "error {:e}", l.error_estimate);
    let fine = l.levels[3].solution.energy_over_8pi_b;
    assert!((fine - l.extrapolated).abs() <= l.error_estimate * (1.0 + 1e-9));
}

#[test]
fn a_stiffer_disk_sags_less() {
    // The rigid limit: an axisymmetric isometry of a flat disk is flat, so the solid's
    // sag (pole above the rim plane) falls as Y grows; measured about Y^(-1/4) (not 1/Y: the
    // rim's bending layer of width √(tR) carries most of it), so by more than 2 a factor 100.
    let sag = |t: f64| {
        let p = Point::new(t, 0.08, 0.99);
        solve_on(&p, p.grid(80, 0).unwrap(), Start::Oblate)
            .unwrap()
            .solid_sag()
            .abs()
    };
    let s: Vec<f64> = [1e-2, 1e-3, 1e-4].iter().map(|&t| sag(t)).collect();
    assert!(s[1] < 0.5 * s[0] && s[2] < 0.5 * s[1], "sags {s:?}");
}

#[test]
fn bad_input_is_a_typed_error_naming_the_field() {
    for (p, field) in [
        (Point::new(0.0, 0.08, 0.99), "thickness_over_radius"),
        (Point::new(1e-2, 0.7, 0.99), "solid_area_fraction"),
        (Point::new(1e-2, 0.08, 1.0), "reduced_volume"),
        (Point::new(1e-2, 0.08, f64::NAN), "reduced_volume"),
    ] {
        match solve(&p, 100) {
            Err(AxisymmetricError::InvalidInput { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let e = tests::axisymmetric::grid::Grid::new(
        0.5,
        1,
        10,
        tests::axisymmetric::grid::Grading {
            layer_width: 0.1,
            rim_ratio: 0.1,
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("segments"), "{e}");
}
