//! Observed convergence orders with (nearly) fixed steps: a loose tolerance accepts every step
//! and the output stops set the step size, so halving the output spacing halves the step.
//! 70 wt% / 30 µm; reference: convolution at rtol 1e-13 (dense output at the output times).

use std::sync::Arc;
use tension::*;

fn order(method: Method, n_coarse: usize) -> f64 {
    let m = Membrane::from_wt_percent(70.0).unwrap();
    let p = TensionProblem::new(
        Arc::new(m),
        30.0,
        CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap(),
        PhysicalProperties::default(),
        ModelOptions::default(),
    )
    .unwrap();
    let r = solve_convolution(
        &p,
        &SolverOptions {
            output_points: 1441,
            ..SolverOptions::with_rtol(1e-13)
        },
    )
    .unwrap();
    let err = |n: usize| {
        let s = method
            .solve(
                &p,
                &SolverOptions {
                    output_points: n,
                    atol: Some(1.0),
                    ..SolverOptions::with_rtol(0.5)
                },
            )
            .unwrap();
        assert_eq!(s.rejected_steps, 0);
        s.history
            .iter()
            .map(|row| (row.tension_mn_per_m / 237.0 - r.strain_at(row.time_s).unwrap()).abs())
            .fold(0.0, f64::max)
    };
    (err(n_coarse) / err(2 * n_coarse - 1)).log2()
}

/// RODAS4 is fourth order (Hairer-Wanner RODAS); measured ≈ 4.2.
#[test]
fn rodas4_converges_fourth_order() {
    let q = order(Method::Rodas4, 361);
    assert!(q > 3.8 && q < 5.0, "{q}");
}

/// Dormand-Prince 5(4) propagates the fifth-order solution; measured ≈ 5.1.
#[test]
fn dopri5_converges_fifth_order() {
    let q = order(Method::Dopri5, 361);
    assert!(q > 4.7 && q < 6.0, "{q}");
}

/// The convolution rule interpolates e(t) with degree 6 on 7 Chebyshev-Lobatto nodes: order 7;
/// measured ≈ 6.7-7.0.
#[test]
fn convolution_converges_seventh_order() {
    let q = order(Method::Convolution, 49);
    assert!(q > 6.0 && q < 8.5, "{q}");
}
