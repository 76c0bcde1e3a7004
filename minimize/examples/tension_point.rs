//! Relaxes a composite vesicle in the tension ensemble ([`minimize::relax_tension`]) at a list of
//! reduced tensions τR²/B: the first cold (the v̄ ensemble at v̄₀, then the continuation in
//! tension), each next one warm-started from the previous ([`minimize::relax_tension_from`]).
//!
//! `cargo run --release -p minimize --example tension_point -- [alpha] [phi_s] [facets] [t_over_r] [v0] [tensions]`
//!
//! `tensions` is a comma-separated list (default `1e3`); `v0` the reduced volume at the reference
//! area, which fixes the held volume (default 0.995). `COLD=1` runs every tension cold;
//! `VERBOSE=1` prints every iteration. Prints one line per tension: facets, iterations, wall
//! seconds, CPU seconds of the process (from /proc/self/stat, NaN elsewhere), the tension the
//! continuation started from, the reached v̄, E/8πB, G/8πB, Δp R³/B, the full-space lowest
//! eigenvalue and any fallback.

use minimize::{
    relax_tension, relax_tension_from, Protocol, TensionProgress, TensionProtocol, TensionStart,
};

/// CPU seconds (user + system) of this process so far; NaN where `/proc` is not there.
fn cpu_seconds() -> f64 {
    elastic::evolver::process_cpu_seconds(std::process::id()).unwrap_or(f64::NAN)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| args.get(i).map_or(Ok(d), |s| s.parse::<f64>());
    let alpha = get(1, 1.0)?;
    let phi_s = get(2, 0.08)?;
    let facets = get(3, 600.0)? as usize;
    let t_over_r = get(4, 1e-3)?;
    let v0 = get(5, 0.995)?;
    let tensions: Vec<f64> = match args.get(6) {
        Some(list) => list
            .split(',')
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()?,
        None => vec![1e3],
    };
    let cold = std::env::var("COLD").is_ok();
    let verbose = std::env::var("VERBOSE").is_ok();
    let spec = mesh::CompositeSpec::new(alpha, phi_s, facets);
    let volume = Protocol::new(spec, t_over_r, 0.4, v0);
    let mut observer = |p: TensionProgress| match p {
        TensionProgress::Volume(minimize::Progress::Stage(s)) => eprintln!(
            "  v-ensemble stage {:?}: converged {}, {} iterations, {:.1} s",
            s.stage, s.converged, s.iterations, s.seconds
        ),
        TensionProgress::Step(s) => eprintln!(
            "  tension step {:.6e}: converged {}, {} iterations, {:.2} s",
            s.reduced_tension, s.converged, s.iterations, s.seconds
        ),
        TensionProgress::Iteration(t, r) if verbose => {
            eprintln!("    tau {t:.4e}: {r:?}")
        }
        _ => {}
    };
    println!("alpha {alpha} phi_s {phi_s} target facets {facets} t/R {t_over_r} v0 {v0}");
    println!(
        "tension facets iterations seconds cpu_seconds start_tension v E/8piB G/8piB pressure lowest fallback"
    );
    let mut previous = None;
    for &tension in &tensions {
        let protocol = TensionProtocol::new(volume.clone(), tension);
        let cpu = cpu_seconds();
        let result = match (&previous, cold) {
            (Some(p), false) => {
                relax_tension_from(&protocol, TensionStart::Tension(p), &mut observer)
            }
            _ => relax_tension(&protocol, &mut observer),
        };
        match result {
            Ok(r) => {
                let rep = &r.report;
                println!(
                    "{tension:e} {} {} {:.2} {:.2} {:.4e} {:.9} {:.9} {:.6} {:.6e} {:?} {:?}",
                    r.mesh.surface.n_facets(),
                    r.iterations,
                    r.seconds,
                    cpu_seconds() - cpu,
                    r.start_reduced_tension,
                    rep.vesicle.reduced_volume,
                    rep.vesicle.energy_over_8pi_b,
                    rep.grand_energy_over_8pi_b,
                    rep.reduced_pressure,
                    r.full_space_lowest_eigenvalue,
                    r.warm_start_fallback,
                );
                previous = Some(r);
            }
            Err(e) => println!("{tension:e} failed: {e}"),
        }
    }
    Ok(())
}
