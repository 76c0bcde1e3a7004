//! Exact gradients and Hessians (issue 5, acceptance 1): gradients equal central finite
//! differences and Hessian-vector products equal finite differences of the gradient, for every
//! term and for the sum, on randomly perturbed meshes.

mod common;

use common::*;
use elastic::{BendingEnergy, Functional, Model, Parameters, StarKind};
use proptest::prelude::*;

fn model(y: f64, sigma: f64, kind: StarKind) -> (Model, Vec<f64>) {
    let (s, reference) = capped_sphere(1, 0.5);
    let p = Parameters {
        young_modulus: y,
        line_tension: sigma,
        bending: kind,
        ..Parameters::default()
    };
    let m = Model::new(&s, &reference, &p).unwrap();
    let x = flat(&s);
    (m, x)
}

fn check_all(m: &Model, x: &[f64], seed: u64) {
    let v = direction(x.len(), seed);
    let mut functionals: Vec<&dyn Functional> =
        vec![&m.energy, &m.solid_area, &m.fluid_area, &m.volume];
    for t in m.energy.terms() {
        functionals.push(t.as_ref());
    }
    for f in functionals {
        // step per term: the energies are smooth rational functions of O(1) coordinates
        let g = gradient_error(f, x, 1e-6);
        assert!(
            g < 1e-6,
            "{}: gradient vs central FD relative error {g:e}",
            f.name()
        );
        let h = hessian_vector_error(f, x, &v, 1e-6);
        assert!(
            h < 1e-6,
            "{}: Hessian-vector vs FD of gradient relative error {h:e}",
            f.name()
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn gradients_and_hessians_match_finite_differences(seed in any::<u64>(), amp in 0.0f64..0.08, cot in any::<bool>()) {
        let kind = if cot { StarKind::Cotangent } else { StarKind::StarPerp };
        let (m, x) = model(1e3, 0.7, kind);
        let x = perturbed(&x, amp, seed);
        check_all(&m, &x, seed);
    }
}

#[test]
fn stiff_solid_y_1e8_gradient_and_hessian_exact() {
    // Y = 1e8 (t/R = 1e-4, SI "Elastic energy"): the strain term dominates by 8 orders
    let (m, x) = model(1e8, 1.0, StarKind::StarPerp);
    let x = perturbed(&x, 0.03, 7);
    check_all(&m, &x, 7);
}

#[test]
fn bending_alone_on_sphere_gradients() {
    let s = mesh::icosphere(2).unwrap();
    let x = perturbed(&flat(&s), 0.02, 3);
    for kind in [StarKind::StarPerp, StarKind::Cotangent] {
        let b = BendingEnergy::new(kind, 1.0, s.n_vertices(), s.triangles()).unwrap();
        assert!(gradient_error(&b, &x, 1e-6) < 1e-6);
        assert!(hessian_vector_error(&b, &x, &direction(x.len(), 5), 1e-6) < 1e-6);
    }
}
