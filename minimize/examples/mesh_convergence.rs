//! Mesh convergence of one composite point (issue 6, "Mesh convergence"): the same
//! (α, φs, v̄, t/R) at three resolutions, the observed order p and the Richardson
//! extrapolation E∞ with its error estimate.
//!
//! With h = √(4π/N) the mean edge length of N facets and E(h) = E∞ + C hᵖ, three
//! levels give p from (E₁ − E₂)/(E₂ − E₃) = (h₁ᵖ − h₂ᵖ)/(h₂ᵖ − h₃ᵖ) (bisection on
//! p ∈ [0.25, 6]); then E∞ = E₃ − (E₂ − E₃) h₃ᵖ/(h₂ᵖ − h₃ᵖ), and |E₃ − E∞| is the
//! discretisation error of the finest level.
//!
//! `cargo run --release -p minimize --example mesh_convergence -- alpha phi_s v t_over_r target1 target2 target3`

use minimize::{relax_composite, Protocol};

/// Order p from three levels (None when the differences do not decrease monotonically).
fn observed_order(h: [f64; 3], e: [f64; 3]) -> Option<f64> {
    let q = (e[0] - e[1]) / (e[1] - e[2]);
    if !(q.is_finite() && q > 0.0) {
        return None;
    }
    let f = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - q;
    let (mut lo, mut hi) = (0.25, 6.0);
    if f(lo) * f(hi) > 0.0 {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse())
        .collect::<Result<_, _>>()?;
    if a.len() != 7 {
        return Err("usage: alpha phi_s v t_over_r target1 target2 target3".into());
    }
    let (alpha, phi, v, t) = (a[0], a[1], a[2], a[3]);
    let mut h = [0.0; 3];
    let mut e = [0.0; 3];
    for (k, &target) in a[4..].iter().enumerate() {
        let p = Protocol::new(
            mesh::CompositeSpec::new(alpha, phi, target as usize),
            t,
            0.4,
            v,
        );
        let r = relax_composite(&p, &mut |_| {})?;
        let n = r.mesh.surface.n_facets() as f64;
        h[k] = (4.0 * std::f64::consts::PI / n).sqrt();
        e[k] = r.report.energy_over_8pi_b;
        println!(
            "facets {n} h {:.4} E/8πB {:.8} step {:.1e} full-space lowest {:?} {:.1}s",
            h[k], e[k], r.outcome.state.step, r.full_space_lowest_eigenvalue, r.seconds
        );
    }
    match observed_order(h, e) {
        Some(p) => {
            let e_inf = e[2] - (e[1] - e[2]) * h[2].powf(p) / (h[1].powf(p) - h[2].powf(p));
            println!(
                "observed order {p:.2}; E∞/8πB = {e_inf:.8}; error of the finest level {:.2e}",
                (e[2] - e_inf).abs()
            );
        }
        None => {
            let q = (e[0] - e[1]) / (e[1] - e[2]);
            let why = if q.is_finite() && q > 0.0 {
                "monotone, but the observed order is outside [0.25, 6] (pre-asymptotic levels)"
            } else {
                "the differences change sign (no monotone convergence)"
            };
            println!(
                "{why}: differences {:.2e}, {:.2e}; error estimate |E₂ − E₃| = {:.2e}; with order 2, \
                 E∞/8πB = {:.8}",
                e[0] - e[1],
                e[1] - e[2],
                (e[1] - e[2]).abs(),
                e[2] - (e[1] - e[2]) * h[2].powi(2) / (h[1].powi(2) - h[2].powi(2))
            )
        }
    }
    Ok(())
}
