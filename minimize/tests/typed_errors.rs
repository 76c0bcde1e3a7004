//! A term that cannot be evaluated surfaces as a typed error naming the term
//! ([`minimize::MinimizeError::Function`]), its source an `elastic::ElasticError`, from the
//! solver and from the whole composite protocol.

use elastic::ElasticError;
use minimize::{
    relax_composite, relax_composite_from, MinimizeError, Minimizer, Protocol, Settings, StepMode,
    VesicleProblem,
};

/// The term named by `e` and its `elastic` error.
fn failed_term(e: &MinimizeError) -> (&str, &ElasticError) {
    let f = e
        .function_error()
        .unwrap_or_else(|| panic!("not a failed evaluation: {e}"));
    let source = f
        .downcast_ref::<ElasticError>()
        .unwrap_or_else(|| panic!("not an elastic error: {}", f.source));
    (&f.name, source)
}

#[test]
fn a_start_with_a_degenerate_facet_names_the_bending_term() {
    let m = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.0, 0.08, 300)).unwrap();
    let params = elastic::Parameters::default();
    let v = VesicleProblem::with_step_mode(
        &m.surface,
        &m.reference_positions,
        &params,
        0.95,
        StepMode::NormalFluid,
    )
    .unwrap();
    let mut x = v.initial_coordinates();
    // Collapse one facet onto its first vertex: the discrete bending energy of its
    // vertices is then undefined.
    let [a, b, c] = m.surface.triangles()[0].map(|v| v as usize);
    for w in [b, c] {
        for k in 0..3 {
            x[3 * w + k] = x[3 * a + k];
        }
    }
    let mut solver = Minimizer::new(&v.problem, Settings::default()).unwrap();
    let err = solver.minimize(&v.problem, &x).unwrap_err();
    assert!(matches!(err, MinimizeError::Function { .. }), "{err}");
    let (name, source) = failed_term(&err);
    assert_eq!(name, "bending", "{err}");
    assert!(
        matches!(source, ElasticError::NonFinite { .. }),
        "{source:?}"
    );
    // The message names the term too.
    assert!(err.to_string().contains("`bending`"), "{err}");
}

#[test]
fn an_unevaluable_carried_state_is_reported_typed_by_the_protocol() {
    // t/R = 1e-2: Y = 10⁴, the protocol's first stiffness, so there is no stiffness ramp.
    let protocol = Protocol::new(mesh::CompositeSpec::new(1.0, 0.08, 300), 1e-2, 0.4, 0.98);
    let mut coarse = relax_composite(&protocol, &mut |_| {}).unwrap();
    assert!(coarse.continuation_fallback.is_none());
    // A state with the ring of a vertex on the symmetry axis collapsed onto it (mirror
    // symmetric, so it stays collapsed when carried): on its own mesh the state is taken as it
    // is, the continued run's problem cannot be built (a zero metric entry of the collapsed
    // facets), and the protocol runs again from its own start.
    coarse.polish = None;
    let surface = &coarse.mesh.surface;
    let x = &mut coarse.outcome.state.x;
    let pole = (0..surface.n_vertices())
        .find(|&v| x[3 * v].abs() < 1e-12 && x[3 * v + 1].abs() < 1e-12)
        .expect("a vertex on the axis");
    for &w in surface.topology().ring(pole) {
        for k in 0..3 {
            x[3 * w as usize + k] = x[3 * pole + k];
        }
    }
    let r = relax_composite_from(&protocol, &coarse, &mut |_| {}).unwrap();
    assert!(r.outcome.state.step < 1e-9);
    let why = r
        .continuation_fallback
        .as_deref()
        .expect("the carried state failed");
    assert!(
        matches!(
            why,
            MinimizeError::InvalidInput {
                field: "metric entry",
                ..
            }
        ),
        "{why:?}"
    );
}
