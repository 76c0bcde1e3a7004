//! Runs the whole composite-vesicle protocol ([`minimize::relax_composite`]) and
//! prints every stage.
//!
//! `cargo run --release -p minimize --example relax_composite -- [alpha] [phi_s] [v] [facets] [t_over_r] [stiffen_to_t_over_r]`
//!
//! A `v` of 0 means "the generated mesh's own v̄ + 0.02" (the flat-top test's case);
//! `VERBOSE=1` prints every iteration; `REFINE=s` relaxes the uniformly refined mesh
//! (`mesh::CompositeSpec::uniformly_refined(s)`, one level of `mesh_convergence --uniform`);
//! `FROM=s0` starts it from the relaxed level s0 (`minimize::relax_composite_from`).

use minimize::{relax_composite, Progress, Protocol};

#[path = "shared/quality.rs"]
mod shared_quality;
use shared_quality::quality;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| args.get(i).map_or(Ok(d), |s| s.parse::<f64>());
    let alpha = get(1, 1.0)?;
    let phi_s = get(2, 0.08)?;
    let facets = get(4, 600.0)? as usize;
    let mut reduced_volume = get(3, 0.0)?;
    if reduced_volume == 0.0 {
        let spec = mesh::CompositeSpec::new(alpha, phi_s, facets);
        reduced_volume = mesh::composite_vesicle(&spec)?.surface.reduced_volume() + 0.02;
    }
    let t_over_r = get(5, 1e-3)?;
    let verbose = std::env::var("VERBOSE").is_ok();
    let mut spec = mesh::CompositeSpec::new(alpha, phi_s, facets);
    // BOUNDARY_LAYER=1: outline edge √(tR)/3 (the mesh issue's graded band).
    if std::env::var("BOUNDARY_LAYER").is_ok() {
        spec = spec.with_boundary_layer(get(5, 1e-3)?);
    }
    // OUTLINE_EDGE=h0: the outline edge length (compare-minimizer's timing row uses 0.08 at 1000 facets).
    if let Some(h) = std::env::var("OUTLINE_EDGE")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        spec.outline_edge = Some(h);
    }
    // REFINE=s: the whole size field scaled by 1/s (`CompositeSpec::uniformly_refined`, one level
    // of the `mesh_convergence` example's `--uniform` ladder).
    let base = spec.clone();
    if let Some(s) = std::env::var("REFINE").ok().and_then(|s| s.parse().ok()) {
        spec = spec.uniformly_refined(s)?;
    }
    let mut protocol = Protocol::new(spec, t_over_r, 0.4, reduced_volume);
    // Knobs: AVERAGING (fraction, default 0.5), FLAT_TOP=1 (start from the SI mesh as
    // generated), Y0 (Young modulus of the volume ramp), YOUNG_FACTOR (below).
    if let Some(a) = std::env::var("AVERAGING").ok().and_then(|s| s.parse().ok()) {
        protocol.averaging = a;
    }
    if std::env::var("FLAT_TOP").is_ok() {
        protocol = protocol.with_start(minimize::Start::FlatTop);
    }
    if let Some(y) = std::env::var("Y0").ok().and_then(|s| s.parse().ok()) {
        protocol.initial_young_modulus = y;
    }
    // STEP_MODE=full|solid-gauge: the whole protocol in the full space (whole-vesicle or
    // solid gauge) instead of the mirror-symmetric subspace.
    match std::env::var("STEP_MODE").as_deref() {
        Ok("full") => protocol.step_mode = minimize::StepMode::NormalFluid,
        Ok("solid-gauge") => protocol.step_mode = minimize::StepMode::NormalFluidSolidGauge,
        _ => {}
    }
    // VOLUME_HESSIAN=exact: the exact Hessian in the volume stages (default: convexified until
    // a factorisation needs no shift).
    if std::env::var("VOLUME_HESSIAN").as_deref() == Ok("exact") {
        protocol.volume_hessian = minimize::HessianChoice::Exact;
    }
    // MAX_STEP: largest step (infinity norm) of the intermediate stages.
    if let Some(m) = std::env::var("MAX_STEP").ok().and_then(|s| s.parse().ok()) {
        protocol.stage_settings.max_step = m;
    }
    // MAX_ITERATIONS: iteration budget of the final run and the full-space polish.
    if let Some(n) = std::env::var("MAX_ITERATIONS")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        protocol.settings.max_iterations = n;
    }
    // YOUNG_FACTOR: largest stiffness growth per stage (default √10).
    if let Some(f) = std::env::var("YOUNG_FACTOR")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        protocol.young_factor = f;
    }
    let mut print = |p: Progress| {
        match p {
        Progress::Stage(s) => println!(
            "{:?}: converged {} iterations {} {:.2}s E/8πB {:.8}",
            s.stage, s.converged, s.iterations, s.seconds, s.energy_over_8pi_b
        ),
        Progress::Iteration(stage, r) if verbose => println!(
            "  {stage:?} {:4} E {:.10} N {:.2e} a {:.2e} g {:.2e} sh {:.2e} cg {} neg {} {:?} t {:.3}s",
            r.iteration,
            r.energy / (8.0 * std::f64::consts::PI),
            r.newton_step,
            r.alpha,
            r.gradient,
            r.shift,
            r.cg_iterations,
            r.negative_curvature,
            r.kind,
            r.seconds
        ),
        Progress::Iteration(..) => {}
        Progress::Setup(what) => println!("setup: {what}"),
    }
    };
    // FROM=s0: relax level s0 of the same ladder first (1: the unrefined mesh) and start this
    // mesh from its state (`minimize::relax_composite_from`, mesh continuation); FINE_Y0 is then
    // the fine run's initial Young modulus.
    let from = std::env::var("FROM")
        .ok()
        .and_then(|s| s.parse::<f64>().ok());
    let relaxed = match from {
        Some(s0) => {
            let mut coarse = protocol.clone();
            coarse.spec = if s0 == 1.0 {
                base.clone()
            } else {
                base.uniformly_refined(s0)?
            };
            let mut fine = protocol.clone();
            if let Some(y) = std::env::var("FINE_Y0").ok().and_then(|s| s.parse().ok()) {
                fine.initial_young_modulus = y;
            }
            relax_composite(&coarse, &mut print).and_then(|c| {
                println!(
                    "coarse: facets {} E/8πB {:.8} iterations {} {:.2}s",
                    c.mesh.surface.n_facets(),
                    c.report.energy_over_8pi_b,
                    c.iterations,
                    c.seconds
                );
                minimize::relax_composite_from(&fine, &c, &mut print)
            })
        }
        None => relax_composite(&protocol, &mut print),
    };
    let r = relaxed.and_then(|mut r| {
        let t = get(6, 0.0).unwrap_or(0.0);
        if t > 0.0 {
            let e = r.report.energy_over_8pi_b;
            let (its, s) = (r.iterations, r.seconds);
            println!("at t/R = {t_over_r:e}: E/8πB {e:.10} iterations {its} {s:.2}s step {:.2e} lowest {:?} solid K {:.4e}",
                r.outcome.state.step, r.outcome.lowest_eigenvalue, r.report.solid_gaussian_curvature);
            r.stiffen(&protocol, t, &mut print)?;
        }
        Ok(r)
    });
    let r = match r {
        Ok(r) => r,
        Err(e) => {
            println!("failed: {e}");
            if let Some(st) = e.last_state() {
                let spec = &protocol.spec;
                let m = mesh::composite_vesicle(spec)?;
                quality(&m.surface, &st.x);
            }
            return Ok(());
        }
    };
    println!(
        "facets {} total iterations {} {:.2}s final step {:.2e} gradient {:.2e} constraints {:.1e} lowest {:?} (full space {:?})\n{:?}",
        r.mesh.surface.n_facets(),
        r.iterations,
        r.seconds,
        r.outcome.state.step,
        r.outcome.state.gradient,
        r.outcome.state.constraint_residual,
        r.outcome.lowest_eigenvalue,
        r.full_space_lowest_eigenvalue,
        r.report
    );
    if let Some(why) = &r.exact_fallback {
        println!("ran again with the exact volume-stage Hessian after: {why}");
    }
    if let Some(why) = &r.continuation_fallback {
        println!("relaxed from the two-cap start after the continuation failed: {why}");
    }
    if let Some(p) = &r.polish {
        println!(
            "full-space polish of the mirror-symmetric state (E/8πB {:.8}, lowest eigenvalues {:?}): {} iterations, {:.2}s, {}",
            p.mirrored_energy_over_8pi_b,
            p.mirrored_lowest_eigenvalues,
            p.iterations,
            p.seconds,
            match (&p.rejected, p.polished_energy_over_8pi_b) {
                (Some(why), _) => format!("not kept: {why}"),
                (None, Some(e)) => format!("kept at E/8πB {e:.8}{}", if p.half_turn { " (half-turn subspace)" } else { "" }),
                (None, None) => "no result".to_string(),
            }
        );
    }
    if verbose {
        quality(&r.mesh.surface, &r.outcome.state.x);
    }
    Ok(())
}
