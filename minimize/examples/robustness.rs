//! The robustness check: random points from the paper's ranges (α ∈ [1, 3.5],
//! φs ∈ [0.02, 0.08], v̄ ∈ [0.98, 0.995], t/R = 10⁻⁴), each relaxed by
//! [`minimize::relax_composite`]. Every point must converge or fail with a typed
//! error, and no NaN may reach a reported number; the run exits with status 1
//! otherwise.
//!
//! `cargo run --release -p minimize --example robustness -- [points] [target_facets] [seed]`

use minimize::{relax_composite, Protocol, SplitMix64};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let count: usize = args.get(1).map_or(Ok(20), |s| s.parse())?;
    let target: usize = args.get(2).map_or(Ok(2500), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(6), |s| s.parse())?;
    let mut rng = SplitMix64::new(seed);
    let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * 0.5 * (rng.symmetric() + 1.0);
    println!("| α | φs | v̄ | facets | outcome | E/8πB | step | lowest (full space) | seconds |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let (mut converged, mut typed, mut nan) = (0, 0, 0);
    for _ in 0..count {
        let alpha = uniform(1.0, 3.5);
        let phi = uniform(0.02, 0.08);
        let v = uniform(0.98, 0.995);
        let protocol = Protocol::new(mesh::CompositeSpec::new(alpha, phi, target), 1e-4, 0.4, v);
        match relax_composite(&protocol, &mut |_| {}) {
            Ok(r) => {
                let rep = &r.report;
                let numbers = [
                    rep.energy_over_8pi_b,
                    rep.bending_fluid_over_8pi_b,
                    rep.bending_solid_over_8pi_b,
                    rep.strain_over_8pi_b,
                    rep.reduced_volume,
                    rep.solid_area_fraction,
                    rep.solid_gaussian_curvature,
                    r.outcome.state.step,
                ];
                if numbers.iter().any(|x| !x.is_finite()) {
                    nan += 1;
                }
                converged += 1;
                println!(
                    "| {alpha:.3} | {phi:.4} | {v:.4} | {} | converged{} | {:.6} | {:.1e} | {:.2e} | {:.1} |",
                    r.mesh.surface.n_facets(),
                    if r.exact_fallback.is_some() { " (exact fallback)" } else { "" },
                    rep.energy_over_8pi_b,
                    r.outcome.state.step,
                    r.full_space_lowest_eigenvalue.unwrap_or(f64::NAN),
                    r.seconds
                );
            }
            Err(e) => {
                typed += 1;
                println!("| {alpha:.3} | {phi:.4} | {v:.4} | – | error: {e} | | | | |");
            }
        }
    }
    println!("\n{converged} converged, {typed} typed errors, {nan} with a non-finite number");
    if nan > 0 {
        std::process::exit(1);
    }
    Ok(())
}
