//! Mesh convergence of one composite point: the same
//! (α, φs, v̄, t/R) at three resolutions, the observed order p and the Richardson
//! extrapolation E∞ with its error estimate ([`minimize::richardson`]).
//!
//! `cargo run --release -p minimize --example mesh_convergence -- alpha phi_s v t_over_r target1 target2 target3`
//! refines the background only (the outline band keeps its default edge, which sets a
//! floor: the levels then differ by only 1.2-1.4× in facets).
//!
//! `cargo run --release -p minimize --example mesh_convergence -- alpha phi_s v t_over_r --uniform target [s2 s3]`
//! refines uniformly (default s = 1, √2, 2): level k scales the whole size field by 1/s_k
//! ([`mesh::CompositeSpec::uniformly_refined`]: background target × s_k², outline edge h0/s_k
//! with h0 the default outline edge of `target`, the outline spacing's geometric bounds and
//! the grading γ by 1/s_k), so that h = h0/s is a true mesh size and facets grow by about s_k².
//! Each level starts from the relaxed state of the level before
//! ([`minimize::relax_composite_from`]: mesh continuation, the same branch of minima on every
//! level); `--fresh` relaxes every level from its own two-cap start instead.

use minimize::{relax_composite, relax_composite_from, Protocol, Relaxation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let uniform = args.iter().any(|a| a == "--uniform");
    let fresh = args.iter().any(|a| a == "--fresh");
    let a: Vec<f64> = args
        .iter()
        .filter(|a| *a != "--uniform" && *a != "--fresh")
        .map(|s| s.parse())
        .collect::<Result<_, _>>()?;
    let usage = "usage: alpha phi_s v t_over_r target1 target2 target3 \
                 | alpha phi_s v t_over_r --uniform target [s2 s3] [--fresh]";
    if a.len() < 5 || (!uniform && a.len() != 7) || (uniform && a.len() != 5 && a.len() != 7) {
        return Err(usage.into());
    }
    let (alpha, phi, v, t) = (a[0], a[1], a[2], a[3]);
    // Each level's spec, and its mesh size in units of the first level's (uniform) or
    // √(4π/N) (background only).
    let base = mesh::CompositeSpec::new(alpha, phi, a[4] as usize);
    let specs: Vec<(mesh::CompositeSpec, Option<f64>)> = if uniform {
        let h0 = base.resolved_outline_edge()?;
        let s = if a.len() == 7 {
            [1.0, a[5], a[6]]
        } else {
            [1.0, 2f64.sqrt(), 2.0]
        };
        s.iter()
            .map(|&s| Ok((base.uniformly_refined(s)?, Some(h0 / s))))
            .collect::<Result<_, mesh::MeshError>>()?
    } else {
        a[4..]
            .iter()
            .map(|&n| (mesh::CompositeSpec::new(alpha, phi, n as usize), None))
            .collect()
    };
    let (mut h, mut e) = (Vec::new(), Vec::new());
    // The last relaxed level, the start of the next one (uniform ladders, unless --fresh).
    let mut previous: Option<Relaxation> = None;
    for (spec, size) in specs {
        let p = Protocol::new(spec, t, 0.4, v);
        // A failed level is reported (its error's message, not the state it keeps) and left out.
        let result = match previous.as_ref().filter(|_| uniform && !fresh) {
            Some(coarse) => relax_composite_from(&p, coarse, &mut |_| {}),
            None => relax_composite(&p, &mut |_| {}),
        };
        let r = match result {
            Ok(r) => r,
            Err(err) => {
                println!("level at h {size:?} failed: {err}");
                continue;
            }
        };
        if let Some(why) = &r.continuation_fallback {
            println!("  (continuation failed, relaxed from the two-cap start: {why})");
        }
        let n = r.mesh.surface.n_facets() as f64;
        h.push(size.unwrap_or((4.0 * std::f64::consts::PI / n).sqrt()));
        e.push(r.report.energy_over_8pi_b);
        println!(
            "facets {n} h {:.4} E/8πB {:.8} step {:.1e} full-space lowest {:?} polish {} {:.1}s",
            h[h.len() - 1],
            e[e.len() - 1],
            r.outcome.state.step,
            r.full_space_lowest_eigenvalue,
            r.polish.as_ref().map_or("-".to_string(), |p| format!(
                "{} its from {:.8}",
                p.iterations, p.mirrored_energy_over_8pi_b
            )),
            r.seconds
        );
        previous = Some(r);
    }
    if e.len() < 2 {
        return Err("fewer than two levels converged: no extrapolation".into());
    }
    let r = minimize::richardson(&h, &e)?;
    match r.observed_order {
        Some(p) => println!(
            "observed order {p:.2}; E∞/8πB = {:.8}; error of the finest level {:.2e}",
            r.extrapolated, r.error_estimate
        ),
        None => {
            let differences: Vec<String> = e
                .windows(2)
                .map(|w| format!("{:.2e}", w[0] - w[1]))
                .collect();
            println!(
                "no observed order (differences {}: two levels, opposite signs, or an order outside \
                 [0.25, 6]); with order 2, E∞/8πB = {:.8}, error estimate {:.2e} (at least the last difference)",
                differences.join(", "),
                r.extrapolated,
                r.error_estimate
            )
        }
    }
    Ok(())
}
