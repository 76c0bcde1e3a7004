//! Per-iteration diagnosis of a small composite vesicle.
//!
//! `cargo run --release -p minimize --example diagnose_composite -- [alpha] [phi_s] [facets] [dv] [young]`

use minimize::{Minimizer, Settings, StepMode, VesicleProblem};

#[path = "shared/quality.rs"]
mod shared_quality;
use shared_quality::quality;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| args.get(i).map_or(Ok(d), |s| s.parse::<f64>());
    let alpha = get(1, 1.0)?;
    let phi_s = get(2, 0.08)?;
    let facets = get(3, 600.0)? as usize;
    let dv = get(4, 0.02)?;
    let young = get(5, 1e2)?;
    let spec = mesh::CompositeSpec::new(alpha, phi_s, facets);
    let composite = mesh::composite_vesicle(&spec)?;
    let surface = &composite.surface;
    let params = elastic::Parameters {
        young_modulus: young,
        ..elastic::Parameters::default()
    };
    let v0 = surface.reduced_volume();
    let mut v = VesicleProblem::with_step_mode(
        surface,
        &composite.reference_positions,
        &params,
        v0,
        StepMode::NormalFluid,
    )?;
    let x = v.initial_coordinates();
    println!(
        "facets {} vertices {} v0 {v0:.4} start {:?}",
        surface.n_facets(),
        surface.n_vertices(),
        v.report(&x)?
    );
    let mut solver = Minimizer::new(&v.problem, Settings::default())?;
    v.set_reduced_volume((v0 + dv).min(1.0))?;
    let mut obs = |r: &minimize::IterationRecord| {
        println!(
            "{:4} E {:.10} N {:.2e} s {:.2e} a {:.2e} g {:.2e} c {:.1e} sh {:.2e} f {} cg {} neg {} {:?}",
            r.iteration,
            r.energy / (8.0 * std::f64::consts::PI),
            r.newton_step,
            r.step,
            r.alpha,
            r.gradient,
            r.constraint_residual,
            r.shift,
            r.factorizations,
            r.cg_iterations,
            r.negative_curvature,
            r.kind
        )
    };
    match solver.minimize_with(&v.problem, &x, &mut obs) {
        Ok(out) => println!(
            "converged {} its {:.2}s lowest {:?} {:?}",
            out.iterations,
            out.seconds,
            out.lowest_eigenvalue,
            v.report(&out.state.x)?
        ),
        Err(e) => {
            println!("failed: {e}");
            if let Some(st) = e.last_state() {
                quality(surface, &st.x);
                gradients(&v.problem, surface, &st.x, &st.multipliers);
            }
        }
    }
    Ok(())
}

/// Largest per-vertex gradient of every term and constraint, and of the Lagrangian.
fn gradients(p: &minimize::Problem, surface: &mesh::Surface, x: &[f64], nu: &[f64]) {
    let n = x.len();
    let mut total = vec![0.0; n];
    let mut g = vec![0.0; n];
    let report = |name: &str, g: &[f64]| {
        let (i, m) = g.iter().enumerate().fold((0, 0.0f64), |(bi, bm), (i, v)| {
            if v.abs() > bm {
                (i, v.abs())
            } else {
                (bi, bm)
            }
        });
        println!(
            "{name}: max |g| {m:.3e} at vertex {} {:?}",
            i / 3,
            surface.vertex_classes()[i / 3]
        );
    };
    for t in p.terms() {
        t.gradient(x, &mut g).expect("gradient");
        g.iter_mut().for_each(|v| *v *= t.weight);
        report(&t.name, &g);
        total.iter_mut().zip(&g).for_each(|(a, b)| *a += b);
    }
    for (c, nu) in p.constraints().iter().zip(nu) {
        c.gradient(x, &mut g).expect("gradient");
        println!("  nu {} = {nu:.3e}", c.name);
        total.iter_mut().zip(&g).for_each(|(a, b)| *a += nu * b);
    }
    report("lagrangian", &total);
}
