//! Relaxes a fluid vesicle (no solid) on an icosphere to a reduced volume, printing
//! one line per iteration.
//!
//! `cargo run --release -p minimize --example fluid_vesicle -- [subdivisions] [reduced_volume] [normal|full]`

use minimize::{Minimizer, Settings, StepMode, VesicleProblem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let subdivisions: u32 = args.get(1).map_or(Ok(3), |s| s.parse())?;
    let reduced_volume: f64 = args.get(2).map_or(Ok(0.9), |s| s.parse())?;
    let mut surface = mesh::icosphere(subdivisions)?;
    // Below the sphere's own reduced volume, break the spherical symmetry so that ∇A
    // and ∇V are independent; at v̄ >= 1 keep the icosphere and its own targets.
    let own = surface.reduced_volume();
    let reduced_volume = if reduced_volume >= 1.0 {
        own
    } else {
        reduced_volume
    };
    if reduced_volume < own {
        for p in surface.positions_mut() {
            p.z *= 1.25;
            p.x *= 0.95;
        }
    }
    let params = elastic::Parameters::default();
    let reference = surface.positions().to_vec();
    let mode = if args.get(3).is_some_and(|m| m == "full") {
        StepMode::FullCoordinates
    } else {
        StepMode::NormalFluid
    };
    let vesicle =
        VesicleProblem::with_step_mode(&surface, &reference, &params, reduced_volume, mode)?;
    let x0 = vesicle.initial_coordinates();
    println!(
        "facets {} start {:?}",
        surface.n_facets(),
        vesicle.report(&x0)?
    );
    let mut solver = Minimizer::new(&vesicle.problem, Settings::default())?;
    let out = solver
        .minimize_with(&vesicle.problem, &x0, &mut |r| {
        println!(
            "{:4} E/8π {:.12} step {:.3e} |pg| {:.3e} c {:.1e} shift {:.2e} cg {:3} {:?} α {:.3} t {:.2}s",
            r.iteration,
            r.energy / (8.0 * std::f64::consts::PI),
            r.newton_step,
            r.gradient,
            r.constraint_residual,
            r.shift,
            r.cg_iterations,
            r.kind,
            r.alpha,
            r.seconds
        )
        })
        .map_err(|e| e.to_string())?;
    let out_x = &out.state.x;
    println!("{:?}", vesicle.report(out_x)?);
    println!(
        "iterations {} lowest eigenvalue {:?} seconds {:.2} factor nnz {} counts {:?}",
        out.iterations, out.lowest_eigenvalue, out.seconds, out.factor_nnz, out.counts
    );
    Ok(())
}
