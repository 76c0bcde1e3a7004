//! The circular solid domain (α = 1) against its axisymmetric reference.
//!
//! `cargo run --release -p tests --example axisymmetric -- 1d t_over_r phi_s v [base levels]`
//! solves the one-dimensional (meridian) problem of [`tests::axisymmetric`] on `levels` grids of
//! `base`, 2·`base`, … segments (default 200 and 3) and prints each level, the observed order and the Richardson value.
//!
//! `cargo run --release -p tests --example axisymmetric -- 3d t_over_r phi_s v target [s2 s3]`
//! relaxes the 3D composite vesicle ([`minimize::relax_composite`], then
//! [`minimize::relax_composite_from`] on the uniformly refined levels s = 1, √2, 2) and prints per
//! level the energy and how far the state is from axisymmetric: the spread of the rim's height
//! out of its best-fit plane and of its radius about its centroid, both over the mean rim radius.

use minimize::{relax_composite, relax_composite_from, Protocol, Relaxation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: 1d t_over_r phi_s v [base levels] | 3d t_over_r phi_s v target [s2 s3]";
    let mode = args.first().ok_or(usage)?.clone();
    let a: Vec<f64> = args[1..]
        .iter()
        .map(|s| s.parse())
        .collect::<Result<_, _>>()?;
    if a.len() < 3 {
        return Err(usage.into());
    }
    match mode.as_str() {
        "1d" => one_dimensional(&a),
        "3d" if a.len() == 4 || a.len() == 6 => three_dimensional(&a),
        _ => Err(usage.into()),
    }
}

fn one_dimensional(a: &[f64]) -> Result<(), Box<dyn std::error::Error>> {
    let (t, phi, v) = (a[0], a[1], a[2]);
    let base = a.get(3).map_or(200, |&n| n as usize);
    let levels = a.get(4).map_or(3, |&n| n as u32);
    let point = tests::axisymmetric::Point::new(t, phi, v);
    let ladder = tests::axisymmetric::ladder(&point, base, levels)?;
    for l in &ladder.levels {
        println!(
            "segments {} h {:.3e} E/8πB {:.12} strain {:.3e} step {:.1e} newton {} tension {:.6} pressure {:.6} sag {:.3e} start {:?} {:.2}s",
            l.nodes,
            l.mesh_size,
            l.solution.energy_over_8pi_b,
            l.solution.strain_over_8pi_b,
            l.solution.step,
            l.solution.iterations,
            l.solution.fluid_tension,
            l.solution.pressure,
            l.solution.solid_sag(),
            l.solution.start,
            l.seconds
        );
    }
    println!(
        "observed order {:?}; E∞/8πB = {:.12}; error of the finest level {:.2e}",
        ladder.observed_order, ladder.extrapolated, ladder.error_estimate
    );
    Ok(())
}

fn three_dimensional(a: &[f64]) -> Result<(), Box<dyn std::error::Error>> {
    let (t, phi, v) = (a[0], a[1], a[2]);
    let base = mesh::CompositeSpec::new(1.0, phi, a[3] as usize);
    let h0 = base.resolved_outline_edge()?;
    let s = if a.len() == 6 {
        [1.0, a[4], a[5]]
    } else {
        [1.0, 2f64.sqrt(), 2.0]
    };
    let (mut h, mut e) = (Vec::new(), Vec::new());
    let mut previous: Option<Relaxation> = None;
    for s in s {
        let p = Protocol::new(base.uniformly_refined(s)?, t, 0.4, v);
        let result = match previous.as_ref() {
            Some(coarse) => relax_composite_from(&p, coarse, &mut |_| {}),
            None => relax_composite(&p, &mut |_| {}),
        };
        let r = match result {
            Ok(r) => r,
            Err(err) => {
                println!("level s {s:.3} failed: {err}");
                continue;
            }
        };
        let (out_of_plane, radial) = rim_spread(&r);
        h.push(h0 / s);
        e.push(r.report.energy_over_8pi_b);
        println!(
            "facets {} h {:.4} E/8πB {:.8} step {:.1e} full-space lowest {:?} polish {} rim out-of-plane {:.3e} radial {:.3e} {:.1}s",
            r.mesh.surface.n_facets(),
            h0 / s,
            r.report.energy_over_8pi_b,
            r.outcome.state.step,
            r.full_space_lowest_eigenvalue,
            r.polish.is_some(),
            out_of_plane,
            radial,
            r.seconds
        );
        previous = Some(r);
    }
    if e.len() < 2 {
        return Err("fewer than two levels converged: no extrapolation".into());
    }
    let r = minimize::richardson(&h, &e)?;
    println!(
        "observed order {:?}; E∞/8πB = {:.8}; error of the finest level {:.2e}",
        r.observed_order, r.extrapolated, r.error_estimate
    );
    Ok(())
}

/// The rim's departure from a circle ([`tests::axisymmetric::compare::rim_departure`]).
fn rim_spread(r: &Relaxation) -> (f64, f64) {
    use tests::axisymmetric::compare::{relaxed_rim, rim_departure};
    let d = rim_departure(&relaxed_rim(r));
    (d.out_of_plane, d.radial)
}
