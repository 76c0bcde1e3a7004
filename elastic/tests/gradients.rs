//! Exact gradients and Hessians: gradients equal central finite
//! differences and Hessian-vector products equal finite differences of the gradient, for every
//! term and for the sum, on randomly perturbed meshes.

mod common;

use common::*;
use elastic::{BendingEnergy, Functional, Model, Parameters, StarKind};
use proptest::prelude::*;

fn model(y: f64, sigma: f64, kind: StarKind) -> (Model, Vec<f64>) {
    model_on(y, sigma, kind, 0.5)
}

/// Capped icosphere(1) whose solid is every facet with centroid above `z0`.
fn model_on(y: f64, sigma: f64, kind: StarKind, z0: f64) -> (Model, Vec<f64>) {
    let p = Parameters {
        young_modulus: y,
        line_tension: sigma,
        bending: kind,
        ..Parameters::default()
    };
    let (_, m, x) = capped_model(1, z0, &p);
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
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn gradients_and_hessians_match_finite_differences(seed in any::<u64>(), amp in 0.0f64..0.08, cot in any::<bool>(), z0 in 0.2f64..0.8) {
        // random meshes: the solid region (and with it the strain facets, boundary edges and
        // reference shapes) varies with z0; random perturbations of every vertex
        let kind = if cot { StarKind::Cotangent } else { StarKind::StarPerp };
        let (m, x) = model_on(1e3, 0.7, kind, z0);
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

#[test]
fn composite_mesh_gradients_and_hessians_exact() {
    // mesh's composite vesicle (eq M1 outline, α = 2.1, φs = 0.04), strained by a perturbation
    let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(2.1, 0.04, 300)).unwrap();
    let p = Parameters {
        young_modulus: 1e8,
        line_tension: 1.0,
        ..Parameters::default()
    };
    let m = Model::from_composite(&c, &p).unwrap();
    // A tenth of the shortest edge (the outline spacing is refined at the notches, below the
    // nominal outline edge): strained, never folded.
    let shortest = c
        .surface
        .edge_lengths()
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let x = perturbed(&flat(&c.surface), 0.1 * shortest, 21);
    check_all(&m, &x, 21);
}

#[test]
fn polygonal_line_energy_converges_to_exact_perimeter() {
    // eq M4: σP with P the exact perimeter of eq M1; the meshed boundary is a polygon inscribed in
    // the outline (mesh keeps its vertices on it), so it is shorter and converges as the outline
    // edge shrinks. (mesh rescales r0 per resolution to hit φs exactly, so each mesh is compared
    // with its own outline.)
    let alpha = 2.1;
    let p_exact = mesh::Outline::with_area(alpha, 0.04 * 4.0 * std::f64::consts::PI)
        .unwrap()
        .perimeter();
    let mut errs = Vec::new();
    // (The notches are resolved by curvature whatever h0 is, so start where h0 sets the spacing.)
    for k in [80.0, 160.0, 320.0] {
        let spec = mesh::CompositeSpec::new(alpha, 0.04, 2000).with_outline_edge(p_exact / k);
        let c = mesh::composite_vesicle(&spec).unwrap();
        let m = Model::from_composite(
            &c,
            &Parameters {
                line_tension: 1.0,
                ..Parameters::default()
            },
        )
        .unwrap();
        let polygon = m.line.value(&flat(&c.surface)).unwrap();
        let exact = elastic::model::continuum_line_energy(1.0, &c.outline);
        assert!(
            polygon < exact * (1.0 + 1e-12),
            "inscribed polygon is shorter: {polygon} vs {exact}"
        );
        errs.push((exact - polygon) / exact);
    }
    println!("relative perimeter deficits at h0 = P/80, P/160, P/320: {errs:?}");
    assert!(
        errs[0] > errs[1] && errs[1] > errs[2] && errs[2] < 5e-3,
        "errors {errs:?}"
    );
}

#[test]
fn parallel_and_sequential_bending_are_bitwise_identical() {
    let s = mesh::geodesic_sphere(16).unwrap(); // 5,120 facets: parallel by default
    assert!(s.n_facets() >= elastic::terms::bending::PARALLEL_MIN_FACETS);
    let x = perturbed(&flat(&s), 0.01, 9);
    let par = BendingEnergy::new(StarKind::StarPerp, 1.0, s.n_vertices(), s.triangles()).unwrap();
    let seq = BendingEnergy::new(StarKind::StarPerp, 1.0, s.n_vertices(), s.triangles())
        .unwrap()
        .with_parallel(false);
    let (mut g1, mut g2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    let e1 = par.value_gradient(&x, &mut g1).unwrap();
    let e2 = seq.value_gradient(&x, &mut g2).unwrap();
    assert_eq!(e1.to_bits(), e2.to_bits());
    assert!(g1.iter().zip(&g2).all(|(a, b)| a.to_bits() == b.to_bits()));
    // Hessians: element blocks computed on the pool, scattered in the same order
    let pattern = elastic::HessianPattern::new(s.n_vertices(), &[&par]).unwrap();
    let (mut h1, mut h2) = (pattern.zeros(), pattern.zeros());
    par.add_hessian(&x, &mut pattern.sink(0, 1.0, &mut h1).unwrap())
        .unwrap();
    seq.add_hessian(&x, &mut pattern.sink(0, 1.0, &mut h2).unwrap())
        .unwrap();
    assert!(h1.iter().zip(&h2).all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(h1.iter().any(|v| *v != 0.0));
}

#[test]
fn degenerate_facet_is_an_error_not_a_nan() {
    // collapse one facet of a sphere onto a point: area gradient, bending and Hessians are undefined
    let s = mesh::icosphere(1).unwrap();
    let mut x = flat(&s);
    let [a, b, c] = s.triangles()[0].map(|v| 3 * v as usize);
    for k in 0..3 {
        x[b + k] = x[a + k];
        x[c + k] = x[a + k];
    }
    let m = Model::new(&s, s.positions(), &Parameters::default()).unwrap();
    let mut g = vec![0.0; x.len()];
    let err = m.bending.value_gradient(&x, &mut g).unwrap_err();
    assert!(err.to_string().contains("non-finite"), "{err}");
    let pattern = elastic::HessianPattern::new(s.n_vertices(), &[&m.fluid_area]).unwrap();
    let mut values = pattern.zeros();
    let err = m
        .fluid_area
        .add_hessian(&x, &mut pattern.sink(0, 1.0, &mut values).unwrap())
        .unwrap_err();
    assert!(err.to_string().contains("fluid_area"), "{err}");
}

#[test]
fn weighted_element_hessians_add_up_to_the_whole_one() {
    // HessianSink::wants / weighted_sink (symmetry-reduced assembly): complementary 0/1 element
    // weights split the Hessian into two parts that add up to it, and weight 2 doubles an
    // element, on the parallel and the sequential bending paths and for the Model's terms.
    let s = mesh::geodesic_sphere(16).unwrap();
    let x = perturbed(&flat(&s), 0.01, 11);
    let (m, xm) = model(1e4, 0.3, StarKind::StarPerp);
    let par = BendingEnergy::new(StarKind::StarPerp, 1.0, s.n_vertices(), s.triangles()).unwrap();
    let seq = BendingEnergy::new(StarKind::StarPerp, 1.0, s.n_vertices(), s.triangles())
        .unwrap()
        .with_parallel(false);
    let cases: [(&dyn Functional, &[f64]); 5] = [
        (&par, &x),
        (&seq, &x),
        (&m.energy, &xm),
        (&m.volume, &xm),
        (&m.solid_area, &xm),
    ];
    for (f, x) in cases {
        let pattern = elastic::HessianPattern::new(f.n_vertices(), &[f]).unwrap();
        let mut stencils = elastic::Stencils::new();
        f.stencils(&mut stencils);
        let n = stencils.len();
        let a: Vec<f64> = (0..n).map(|e| ((e * 7 + 3) % 5 < 2) as u8 as f64).collect();
        let b: Vec<f64> = a.iter().map(|w| 1.0 - w).collect();
        let doubled: Vec<f64> = a.iter().map(|w| 2.0 * w).collect();
        let mut whole = pattern.zeros();
        f.add_hessian(x, &mut pattern.sink(0, 1.0, &mut whole).unwrap())
            .unwrap();
        let part = |w: &[f64]| {
            let mut h = pattern.zeros();
            let mut sink = pattern.weighted_sink(0, 1.0, w, &mut h).unwrap();
            f.add_hessian(x, &mut sink).unwrap();
            h
        };
        let (ha, hb, h2) = (part(&a), part(&b), part(&doubled));
        let scale = whole.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..whole.len() {
            assert!(
                (ha[k] + hb[k] - whole[k]).abs() <= 1e-13 * scale,
                "{}: entry {k}",
                f.name()
            );
            assert!(
                (h2[k] - 2.0 * ha[k]).abs() <= 1e-13 * scale,
                "{}: entry {k}",
                f.name()
            );
        }
        assert!(ha.iter().any(|v| *v != 0.0) && hb.iter().any(|v| *v != 0.0));
    }
    // One weight per element, finite and non-negative.
    let pattern = elastic::HessianPattern::new(s.n_vertices(), &[&par]).unwrap();
    let mut h = pattern.zeros();
    assert!(pattern.weighted_sink(0, 1.0, &[1.0], &mut h).is_err());
    let n = s.n_vertices() + s.n_facets();
    let mut w = vec![1.0; n];
    w[3] = -1.0;
    assert!(pattern.weighted_sink(0, 1.0, &w, &mut h).is_err());
    w[3] = f64::NAN;
    assert!(pattern.weighted_sink(0, 1.0, &w, &mut h).is_err());
}
