//! Invariances: energies invariant under translations and rotations to
//! 1e-12 relative; bending energy invariant under uniform scaling.

mod common;

use common::*;
use elastic::{Functional, Model, Parameters, StarKind};
use nalgebra::{Rotation3, Unit, Vector3};
use proptest::prelude::*;

fn transform(x: &[f64], f: impl Fn(Vector3<f64>) -> Vector3<f64>) -> Vec<f64> {
    x.chunks(3)
        .flat_map(|q| f(Vector3::new(q[0], q[1], q[2])).data.0[0])
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn energies_invariant_under_rigid_motions(seed in any::<u64>(), ax in -1.0f64..1.0, ay in -1.0f64..1.0, angle in -3.0f64..3.0, t in -5.0f64..5.0) {
        let (s, reference) = capped_sphere(2, 0.6);
        for kind in [StarKind::StarPerp, StarKind::Cotangent] {
            let p = Parameters { line_tension: 1.0, bending: kind, ..Parameters::default() };
            let m = Model::new(&s, &reference, &p).unwrap();
            let x = perturbed(&flat(&s), 0.02, seed);
            let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(ax, ay, 0.7)), angle);
            let shift = Vector3::new(t, -0.5 * t, 2.0 * t);
            let y = transform(&x, |q| rot * q + shift);
            let mut functionals: Vec<&dyn Functional> = m.energy.terms().iter().map(|t| t.as_ref()).collect();
            functionals.extend(m.constraints());
            for f in functionals {
                let (a, b) = (f.value(&x).unwrap(), f.value(&y).unwrap());
                prop_assert!((a - b).abs() <= 1e-12 * a.abs(), "{}: {a} vs {b}", f.name());
            }
        }
    }

    #[test]
    fn bending_invariant_under_uniform_scaling(seed in any::<u64>(), scale in 0.01f64..100.0) {
        let (s, reference) = capped_sphere(2, 0.6);
        for kind in [StarKind::StarPerp, StarKind::Cotangent] {
            let p = Parameters { bending: kind, ..Parameters::default() };
            let m = Model::new(&s, &reference, &p).unwrap();
            let x = perturbed(&flat(&s), 0.02, seed);
            let y: Vec<f64> = x.iter().map(|v| v * scale).collect();
            let (a, b) = (m.bending.value(&x).unwrap(), m.bending.value(&y).unwrap());
            prop_assert!((a - b).abs() <= 1e-12 * a, "{kind:?}: {a} vs {b}");
        }
    }
}
