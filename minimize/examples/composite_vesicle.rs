//! Relaxes a composite vesicle (flat solid domain of eq M1 in a fluid membrane) at a
//! reduced volume with stiffness continuation Y = 10⁴ → Y_final by factors of √10.
//!
//! `cargo run --release -p minimize --example composite_vesicle -- [alpha] [phi_s] [v] [facets] [t_over_r]`

use minimize::{Minimizer, Settings, StepMode, VesicleProblem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| args.get(i).map_or(Ok(d), |s| s.parse::<f64>());
    let alpha = get(1, 1.4)?;
    let phi_s = get(2, 0.04)?;
    let reduced_volume = get(3, 0.99)?;
    let facets = get(4, 2500.0)? as usize;
    let t_over_r = get(5, 1e-4)?;
    let spec = mesh::CompositeSpec::new(alpha, phi_s, facets);
    let composite = mesh::composite_vesicle(&spec)?;
    let surface = &composite.surface;
    let params = elastic::Parameters {
        young_modulus: 1e4,
        ..elastic::Parameters::default()
    };
    let start_volume = surface.reduced_volume();
    let mut v = VesicleProblem::with_step_mode(
        surface,
        &composite.reference_positions,
        &params,
        start_volume,
        StepMode::NormalFluid,
    )?;
    let y_final = elastic::young_from_thickness(1.0, 1.0, t_over_r)?;
    let mut x = v.initial_coordinates();
    println!("facets {} start {:?}", surface.n_facets(), v.report(&x)?);
    let mut solver = Minimizer::new(&v.problem, Settings::default())?;
    // Volume ramp at the smallest stiffness: v̄ from the start's value to the target
    // in steps of at most 0.01 (the restoration cannot bridge large jumps).
    let mut vbar = v.report(&x)?.reduced_volume;
    while (vbar - reduced_volume).abs() > 1e-12 {
        vbar = if reduced_volume > vbar {
            (vbar + 0.01).min(reduced_volume)
        } else {
            (vbar - 0.01).max(reduced_volume)
        };
        v.set_reduced_volume(vbar)?;
        let out = solver
            .minimize(&v.problem, &x)
            .map_err(|e| format!("v = {vbar}: {e}"))?;
        x = out.state.x.clone();
        println!(
            "v {:.4}: E/8πB {:.8} iterations {} {:.2}s",
            vbar,
            out.state.energy / (8.0 * std::f64::consts::PI),
            out.iterations,
            out.seconds
        );
    }
    let mut y: f64 = 1e4;
    loop {
        v.set_young_modulus(y)?;
        let out = solver
            .minimize(&v.problem, &x)
            .map_err(|e| format!("Y = {y:e}: {e}"))?;
        x = out.state.x.clone();
        let r = v.report(&x)?;
        println!(
            "Y {:.3e}: E/8πB {:.8} strain {:.3e} solid K {:.3e} iterations {} step {:.2e} lowest {:?} {:.2}s",
            y,
            r.energy_over_8pi_b,
            r.strain_over_8pi_b,
            r.solid_gaussian_curvature,
            out.iterations,
            out.state.step,
            out.lowest_eigenvalue,
            out.seconds
        );
        if y >= y_final {
            break;
        }
        y = (y * 10f64.sqrt()).min(y_final);
    }
    Ok(())
}
