//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong when building or evaluating an energy or constraint.
///
/// Every variant names the offending field, its value and the valid range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ElasticError {
    /// A physical parameter is out of its valid range.
    #[error("parameter `{name}` = {value} is out of range: must be {valid}")]
    Parameter {
        /// Name of the parameter (e.g. `poisson_ratio`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// Human-readable description of the valid range.
        valid: &'static str,
    },
    /// A position or gradient buffer has the wrong length.
    #[error("`{name}` has length {len}, expected {expected} (3 coordinates per vertex)")]
    Length {
        /// Name of the buffer.
        name: &'static str,
        /// Its length.
        len: usize,
        /// The length expected.
        expected: usize,
    },
    /// A facet or edge names a vertex that does not exist, or repeats a vertex.
    #[error("{element} {index} is invalid: {reason}")]
    Topology {
        /// Kind of element (`facet`, `edge`, `stencil`).
        element: &'static str,
        /// Its index.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A reference (unstrained) triangle is degenerate.
    #[error("reference triangle of solid facet {facet} is degenerate (form factors {s11}, {s12}, {s22}; Gram determinant must be > 0)")]
    DegenerateReference {
        /// Index of the facet in the term's facet list.
        facet: usize,
        /// Squared length of the first reference edge.
        s11: f64,
        /// Dot product of the two reference edges.
        s12: f64,
        /// Squared length of the second reference edge.
        s22: f64,
    },
    /// An evaluation produced a non-finite value (degenerate facet or vertex star).
    #[error(
        "term `{term}` evaluated to a non-finite value {value} (degenerate facet or vertex star?)"
    )]
    NonFinite {
        /// The term's name.
        term: String,
        /// The value obtained.
        value: f64,
    },
    /// A Hessian sink was used with a functional it was not built for.
    #[error("Hessian group {group} does not exist (pattern built for {groups} functionals)")]
    Group {
        /// The group asked for.
        group: usize,
        /// How many groups the pattern has.
        groups: usize,
    },
    /// Running or parsing Surface Evolver failed.
    #[error("Surface Evolver cross-check failed: {0}")]
    Evolver(#[from] crate::evolver::EvolverError),
}

/// Shorthand for results in this crate.
pub type Result<T> = std::result::Result<T, ElasticError>;
