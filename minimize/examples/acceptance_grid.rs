//! The acceptance grid: α ∈ {1.0, 1.4, 2.1, 3.5} × φs ∈ {0.02, 0.08} ×
//! v̄ ∈ {0.985, 0.995} at t/R = 10⁻⁴ and about 10⁴ facets, one point after another,
//! one Markdown table row per point (and the peak resident memory of each point).
//!
//! `cargo run --release -p minimize --example acceptance_grid -- [target_facets] [t_over_r] [points]`
//!
//! `points` is an optional comma-separated subset of `alpha:phi_s:v` triples.

use minimize::{relax_composite, Protocol};

/// Resets the peak resident set size (Linux: writing 5 to `/proc/self/clear_refs`
/// sets `VmHWM` to the current RSS), so that the next [`peak_mib`] is one point's.
fn reset_peak() {
    // Best effort: on other systems the column is the process's peak so far.
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Peak resident set size of this process in MiB (Linux `VmHWM`), if known.
fn peak_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// User + system CPU seconds of this process, all threads (`None` where `/proc` is not there).
fn cpu_seconds() -> Option<f64> {
    elastic::evolver::process_cpu_seconds(std::process::id())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let target: usize = args.get(1).map_or(Ok(2500), |s| s.parse())?;
    let t_over_r: f64 = args.get(2).map_or(Ok(1e-4), |s| s.parse())?;
    let mut points = Vec::new();
    if let Some(list) = args.get(3) {
        for p in list.split(',') {
            let v: Vec<f64> = p.split(':').map(str::parse).collect::<Result<_, _>>()?;
            if v.len() != 3 {
                return Err(format!("point `{p}`: expected alpha:phi_s:v").into());
            }
            points.push((v[0], v[1], v[2]));
        }
    } else {
        for alpha in [1.0, 1.4, 2.1, 3.5] {
            for phi in [0.02, 0.08] {
                for v in [0.985, 0.995] {
                    points.push((alpha, phi, v));
                }
            }
        }
    }
    println!("| α | φs | v̄ | facets | E/8πB | step | constraints | lowest eigenvalue (mirrored / full space) | full-space polish | solid K | iterations | seconds | CPU s | peak MiB |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (alpha, phi, v) in points {
        reset_peak();
        let protocol = Protocol::new(
            mesh::CompositeSpec::new(alpha, phi, target),
            t_over_r,
            0.4,
            v,
        );
        let cpu0 = cpu_seconds();
        match relax_composite(&protocol, &mut |_| {}) {
            Ok(r) => {
                // After a polish the outcome is the full-space run's; the mirror-reduced
                // state's eigenvalues are in the polish record.
                let mirrored = match &r.polish {
                    Some(p) => p.mirrored_lowest_eigenvalues.0,
                    None => r.outcome.lowest_eigenvalue,
                }
                .unwrap_or(f64::NAN);
                let polish = match &r.polish {
                    None => "–".to_string(),
                    Some(p) => match (&p.rejected, p.polished_energy_over_8pi_b) {
                        (None, Some(_)) => format!(
                            "{} its, {:.1} s, from {:.6} (λ {:.1e})",
                            p.iterations,
                            p.seconds,
                            p.mirrored_energy_over_8pi_b,
                            p.mirrored_lowest_eigenvalues.1
                        ),
                        (reason, _) => format!("not kept: {}", reason.as_deref().unwrap_or("?")),
                    },
                };
                println!(
                    "| {alpha} | {phi} | {v} | {} | {:.6} | {:.1e} | {:.1e} | {:.2e} / {:.2e} | {polish} | {:.4} | {}{} | {:.1} | {:.1} | {:.0} |",
                    r.mesh.surface.n_facets(),
                    r.report.energy_over_8pi_b,
                    r.outcome.state.step,
                    r.outcome.state.constraint_residual,
                    mirrored,
                    r.full_space_lowest_eigenvalue.unwrap_or(f64::NAN),
                    r.report.solid_gaussian_curvature,
                    r.iterations,
                    // the first attempt (convexified volume stage) failed: its seconds are in the row
                    if r.exact_fallback.is_some() { " (exact fallback)" } else { "" },
                    r.seconds,
                    cpu0.zip(cpu_seconds()).map_or(f64::NAN, |(a, b)| b - a),
                    peak_mib().unwrap_or(f64::NAN)
                )
            }
            Err(e) => println!("| {alpha} | {phi} | {v} | – | failed: {e} | | | | | | | | | |"),
        }
    }
    Ok(())
}
