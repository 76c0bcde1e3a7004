//! Runs the whole composite-vesicle protocol ([`minimize::relax_composite`]) and
//! prints every stage.
//!
//! `cargo run --release -p minimize --example relax_composite -- [alpha] [phi_s] [v] [facets] [t_over_r] [stiffen_to_t_over_r]`
//!
//! A `v` of 0 means "the mesh's own v̄ + 0.02" (the test's case); `VERBOSE=1` prints every iteration.

use minimize::{relax_composite, Progress, Protocol};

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
    let protocol = Protocol::new(
        mesh::CompositeSpec::new(alpha, phi_s, facets),
        t_over_r,
        0.4,
        reduced_volume,
    );
    let mut print = |p: Progress| match p {
        Progress::Stage(s) => println!(
            "{:?}: converged {} iterations {} {:.2}s E/8πB {:.8}",
            s.stage, s.converged, s.iterations, s.seconds, s.energy_over_8pi_b
        ),
        Progress::Iteration(stage, r) if verbose => println!(
            "  {stage:?} {:4} E {:.10} N {:.2e} a {:.2e} g {:.2e} sh {:.2e} {:?}",
            r.iteration,
            r.energy / (8.0 * std::f64::consts::PI),
            r.newton_step,
            r.alpha,
            r.gradient,
            r.shift,
            r.kind
        ),
        Progress::Iteration(..) => {}
    };
    let r = relax_composite(&protocol, &mut print).and_then(|mut r| {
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
        "facets {} total iterations {} {:.2}s final step {:.2e} gradient {:.2e} constraints {:.1e} lowest {:?}\n{:?}",
        r.mesh.surface.n_facets(),
        r.iterations,
        r.seconds,
        r.outcome.state.step,
        r.outcome.state.gradient,
        r.outcome.state.constraint_residual,
        r.outcome.lowest_eigenvalue,
        r.report
    );
    if verbose {
        quality(&r.mesh.surface, &r.outcome.state.x);
    }
    Ok(())
}

/// Prints the worst facets (smallest angle) with their vertex classes.
fn quality(surface: &mesh::Surface, x: &[f64]) {
    let p = |v: u32| {
        nalgebra::Vector3::new(
            x[3 * v as usize],
            x[3 * v as usize + 1],
            x[3 * v as usize + 2],
        )
    };
    let q = |v: u32| surface.positions()[v as usize];
    let mut worst: Vec<(f64, f64, usize)> = surface
        .triangles()
        .iter()
        .enumerate()
        .map(|(f, t)| {
            let ang = |pts: [nalgebra::Vector3<f64>; 3]| {
                (0..3)
                    .map(|i| {
                        let a = pts[(i + 1) % 3] - pts[i];
                        let b = pts[(i + 2) % 3] - pts[i];
                        a.angle(&b).to_degrees()
                    })
                    .fold(180.0, f64::min)
            };
            (
                ang([p(t[0]), p(t[1]), p(t[2])]),
                ang([q(t[0]), q(t[1]), q(t[2])]),
                f,
            )
        })
        .collect();
    worst.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    for (a, a0, f) in worst.iter().take(8) {
        let t = surface.triangles()[*f];
        let cls: Vec<_> = t
            .iter()
            .map(|v| surface.vertex_classes()[*v as usize])
            .collect();
        println!(
            "facet {f}: min angle {a:.2} (initial {a0:.2}) {cls:?} {:?}",
            p(t[0])
        );
    }
}
