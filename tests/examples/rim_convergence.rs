//! Mesh convergence of the tension ensemble with and without the rim-resolved band.
//!
//! `cargo run --release -p tests --example rim_convergence -- run GRADING TENSION S [TARGET] [ASPECT]`
//! relaxes the composite vesicle (α = 1, φs = 0.08, t/R = 1e-4, ν = 0.4, held volume of
//! v̄₀ = 0.995 at the reference area) in the tension ensemble at τR²/B = `TENSION`
//! ([`minimize::relax_tension`], cold) on the mesh of background target `TARGET` (default 1500)
//! refined uniformly by `S` ([`mesh::CompositeSpec::uniformly_refined`]); `GRADING` is `isotropic`
//! (the default graded band) or `rim` (the rim-resolved band of
//! [`mesh::CompositeSpec::with_rim_layer`], layer min(√(tR), √(B/τ)), outline edge at most
//! `ASPECT` (default 6) times the first row's spacing), or `rim-continued` (the same mesh, its v̄
//! ensemble started from the relaxed isotropic mesh of the same target by
//! [`minimize::relax_composite_from`], without its own stiffness ramp; the iterations and CPU
//! seconds include the isotropic run). Prints one line:
//! grading, τR²/B, s, h0, facets, iterations, CPU seconds, final step, lowest eigenvalue,
//! reached v̄, E/8πB, G/8πB. Each stage and tension step goes to stderr (`VERBOSE=1`: every
//! iteration of the v̄ ensemble too).
//!
//! `cargo run --release -p tests --example rim_convergence -- summary FILE` reads such lines
//! (several per grading and tension, any order) and prints per grading and tension the levels
//! and the Richardson extrapolation ([`minimize::richardson`]) of E and G with their errors.

use minimize::{
    relax_composite, relax_composite_from, relax_tension, relax_tension_from, Progress, Protocol,
    TensionProgress, TensionProtocol, TensionStart,
};
use std::collections::BTreeMap;

const ALPHA: f64 = 1.0;
const PHI_S: f64 = 0.08;
const T_OVER_R: f64 = 1e-4;
const POISSON: f64 = 0.4;
const V0: f64 = 0.995;

fn cpu_seconds() -> f64 {
    elastic::evolver::process_cpu_seconds(std::process::id()).unwrap_or(f64::NAN)
}

/// The spec of `grading` at `tension`, refined by `s`.
fn spec(
    grading: &str,
    tension: f64,
    s: f64,
    target: usize,
    aspect: f64,
) -> Result<mesh::CompositeSpec, String> {
    let base = mesh::CompositeSpec {
        rim_max_aspect: aspect,
        ..mesh::CompositeSpec::new(ALPHA, PHI_S, target)
    };
    let base = match grading {
        "isotropic" => base,
        "layer" => base.with_boundary_layer(T_OVER_R),
        "rim" | "rim-continued" => base
            .with_rim_layer(T_OVER_R, tension)
            .map_err(|e| e.to_string())?,
        other => {
            return Err(format!(
                "grading = {other:?}: expected isotropic, layer, rim or rim-continued"
            ))
        }
    };
    base.uniformly_refined(s).map_err(|e| e.to_string())
}

fn run(args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: run isotropic|rim|rim-continued TENSION S [TARGET] [ASPECT]";
    let grading = args.first().ok_or(usage)?.as_str();
    let continued = grading == "rim-continued";
    let tension: f64 = args.get(1).ok_or(usage)?.parse()?;
    let s: f64 = args.get(2).ok_or(usage)?.parse()?;
    let target: usize = args.get(3).map_or(Ok(1500), |t| t.parse())?;
    let aspect: f64 = args.get(4).map_or(Ok(6.0), |t| t.parse())?;
    let spec = spec(grading, tension, s, target, aspect)?;
    let h0 = spec.resolved_outline_edge()?;
    let protocol = TensionProtocol::new(Protocol::new(spec, T_OVER_R, POISSON, V0), tension);
    let cpu = cpu_seconds();
    let verbose = std::env::var("VERBOSE").is_ok();
    let mut observer = |p: TensionProgress| match p {
        TensionProgress::Volume(Progress::Stage(s)) => eprintln!(
            "  stage {:?}: converged {}, {} iterations, {:.1} s, E/8piB {:.6}",
            s.stage, s.converged, s.iterations, s.seconds, s.energy_over_8pi_b
        ),
        TensionProgress::Step(s) => eprintln!(
            "  tension step {:.4e}: converged {}, {} iterations, {:.1} s",
            s.reduced_tension, s.converged, s.iterations, s.seconds
        ),
        TensionProgress::Volume(Progress::Iteration(stage, rec)) if verbose => {
            eprintln!("    {stage:?} {rec:?}")
        }
        _ => {}
    };
    let r = if continued {
        // The v̄ ensemble on the isotropic mesh of the same target (its stiffness ramp), carried
        // over to this mesh at full stiffness, then the continuation in tension.
        let coarse_spec = mesh::CompositeSpec::new(ALPHA, PHI_S, target);
        let coarse = relax_composite(
            &Protocol::new(coarse_spec, T_OVER_R, POISSON, V0),
            &mut |p| observer(TensionProgress::Volume(p)),
        )?;
        let fine = relax_composite_from(&protocol.volume, &coarse, &mut |p| {
            observer(TensionProgress::Volume(p))
        })?;
        if let Some(why) = &fine.continuation_fallback {
            eprintln!("  continuation fell back to the cold protocol: {why}");
        }
        let mut r = relax_tension_from(&protocol, TensionStart::Volume(&fine), &mut observer)?;
        r.iterations += coarse.iterations + fine.iterations;
        r
    } else {
        relax_tension(&protocol, &mut observer)?
    };
    let rep = &r.report;
    println!(
        "{grading} {tension:e} {s} {h0:.6e} {} {} {:.1} {:.3e} {} {:.9} {:.9} {:.9}",
        r.mesh.surface.n_facets(),
        r.iterations,
        cpu_seconds() - cpu,
        r.outcome.state.step,
        r.full_space_lowest_eigenvalue
            .map_or("none".to_string(), |l| format!("{l:.3e}")),
        rep.vesicle.reduced_volume,
        rep.vesicle.energy_over_8pi_b,
        rep.grand_energy_over_8pi_b,
    );
    Ok(())
}

/// One level read back: s, h0, facets, iterations, CPU seconds, E/8πB, G/8πB.
type Level = (f64, f64, usize, usize, f64, f64, f64);

fn summary(file: &str) -> Result<(), Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(file)?;
    let mut points: BTreeMap<(String, String), Vec<Level>> = BTreeMap::new();
    for line in text.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() != 12 {
            continue;
        }
        let level = (
            w[2].parse()?,
            w[3].parse()?,
            w[4].parse()?,
            w[5].parse()?,
            w[6].parse()?,
            w[10].parse()?,
            w[11].parse()?,
        );
        points
            .entry((w[0].to_string(), w[1].to_string()))
            .or_default()
            .push(level);
    }
    println!("grading tension levels(s:facets:iterations:cpu_s:E:G) E_inf E_err E_order G_inf G_err G_order");
    for ((grading, tension), mut levels) in points {
        levels.sort_by(|a, b| a.0.total_cmp(&b.0));
        let h: Vec<f64> = levels.iter().map(|l| l.1).collect();
        let e: Vec<f64> = levels.iter().map(|l| l.5).collect();
        let g: Vec<f64> = levels.iter().map(|l| l.6).collect();
        let list: Vec<String> = levels
            .iter()
            .map(|l| format!("{}:{}:{}:{:.0}:{:.6}:{:.6}", l.0, l.2, l.3, l.4, l.5, l.6))
            .collect();
        let fmt = |r: Result<minimize::Richardson, minimize::MinimizeError>| match r {
            Ok(r) => format!(
                "{:.6} {:.3e} {}",
                r.extrapolated,
                r.error_estimate,
                r.observed_order
                    .map_or("none".to_string(), |p| format!("{p:.2}"))
            ),
            Err(_) => "- - -".to_string(),
        };
        let re = fmt(minimize::richardson(&h, &e));
        let rg = fmt(minimize::richardson(&h, &g));
        println!("{grading} {tension} {} {re} {rg}", list.join(","));
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("run") => run(&args[1..]),
        Some("summary") if args.len() == 2 => summary(&args[1]),
        _ => Err("usage: run isotropic|rim TENSION S [TARGET] [ASPECT] | summary FILE".into()),
    }
}
