//! A term that cannot be evaluated surfaces as a typed error naming the term
//! ([`minimize::MinimizeError::Function`]), its source an `elastic::ElasticError`, from the
//! solver and from the whole composite protocol.

use elastic::ElasticError;
use minimize::{MinimizeError, Minimizer, Settings, StepMode, VesicleProblem};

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
