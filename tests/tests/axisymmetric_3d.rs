//! The 3D minimiser against the axisymmetric reference where the 3D state is axisymmetric.

use minimize::{relax_composite, relax_composite_from, richardson, Protocol};
use tests::axisymmetric::compare::{relaxed_rim, rim_departure};
use tests::axisymmetric::{ladder_from, Point, Start};

#[test]
fn the_3d_circle_matches_the_axisymmetric_reference_within_its_error() {
    // t/R = 1e-2, φs = 0.08, v̄ = 0.995: the 3D state keeps its rim in a plane (the spread
    // out of it falls with the mesh size), so its Richardson value must match the 1D one.
    let (t, phi, v) = (1e-2, 0.08, 0.995);
    let reference = ladder_from(&Point::new(t, phi, v), 150, 3, Some(Start::Oblate)).unwrap();
    assert!(
        reference.error_estimate < 1e-4,
        "{:e}",
        reference.error_estimate
    );

    let base = mesh::CompositeSpec::new(1.0, phi, 400);
    let h0 = base.resolved_outline_edge().unwrap();
    let (mut h, mut e, mut departure) = (Vec::new(), Vec::new(), Vec::new());
    let mut previous = None;
    for s in [1.0, 2f64.sqrt(), 2.0] {
        let p = Protocol::new(base.uniformly_refined(s).unwrap(), t, 0.4, v);
        let r = match &previous {
            None => relax_composite(&p, &mut |_| {}),
            Some(coarse) => relax_composite_from(&p, coarse, &mut |_| {}),
        }
        .unwrap();
        assert!(r.outcome.state.step < 1e-9);
        h.push(h0 / s);
        e.push(r.report.energy_over_8pi_b);
        departure.push(rim_departure(&relaxed_rim(&r)).out_of_plane);
        previous = Some(r);
    }
    // axisymmetric: the rim's height spread is a discretisation effect, falling with h
    assert!(departure[2] < 1e-3, "rim out of plane {departure:?}");
    assert!(
        departure[2] < 0.5 * departure[0],
        "rim out of plane {departure:?}"
    );
    let r3 = richardson(&h, &e).unwrap();
    let gap = (r3.extrapolated - reference.extrapolated).abs();
    assert!(
        gap <= r3.error_estimate + reference.error_estimate,
        "3D {} ± {:e} against 1D {} ± {:e}",
        r3.extrapolated,
        r3.error_estimate,
        reference.extrapolated,
        reference.error_estimate
    );
    // and every 3D level lies above the reference (the 3D error is positive here)
    assert!(e.iter().all(|&e| e > reference.extrapolated), "{e:?}");
}
