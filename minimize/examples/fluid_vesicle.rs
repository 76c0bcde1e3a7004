//! Relaxes a fluid vesicle (no solid) on a geodesic sphere of about `facets` facets (as the
//! fluid scene builds it: frequency round(√(facets/20)), 20·f² facets) to a reduced volume,
//! printing one line per iteration (the first ones are the continuation that approaches
//! the volume target from the stretched start), the final report and the peak memory.
//!
//! `cargo run --release -p minimize --example fluid_vesicle -- [facets] [reduced_volume] [normal|full]`

use minimize::{Minimizer, Settings, StepMode, VesicleProblem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let args: Vec<String> = std::env::args().collect();
    let facets: usize = args.get(1).map_or(Ok(1280), |s| s.parse())?;
    let reduced_volume: f64 = args.get(2).map_or(Ok(0.9), |s| s.parse())?;
    let frequency = ((facets as f64 / 20.0).sqrt().round() as u32).max(2);
    let mut surface = mesh::geodesic_sphere(frequency)?;
    // Below the sphere's own reduced volume, break the spherical symmetry so that ∇A
    // and ∇V are independent; at v̄ >= 1 keep the sphere and its own targets.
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
    println!(
        "setup: Hessian pattern and symbolic factorisation ({:.1} s)",
        t0.elapsed().as_secs_f64()
    );
    let mut solver = Minimizer::new(&vesicle.problem, Settings::default())?;
    println!("setup done ({:.1} s)", t0.elapsed().as_secs_f64());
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
    if let Ok(status) = std::fs::read_to_string("/proc/self/status") {
        if let Some(line) = status.lines().find(|l| l.starts_with("VmHWM")) {
            println!("peak memory {}", line.trim_start_matches("VmHWM:").trim());
        }
    }
    Ok(())
}
