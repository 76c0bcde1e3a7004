//! The abstraction every energy term and constraint is adapted to, and the typed error of a
//! failed evaluation.

/// Why one evaluation of a [`SmoothFunction`] failed: the function's own error type, boxed
/// (for a mesh energy, an `elastic::ElasticError`; recover it with
/// [`FunctionError::downcast_ref`]).
pub type EvaluationError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// A function of a [`crate::Problem`] could not be evaluated: the name it was registered
/// with and the function's own error.
///
/// ```
/// use minimize::FunctionError;
/// let e = FunctionError::new("bending", std::fmt::Error);
/// assert_eq!(e.name, "bending");
/// assert!(e.downcast_ref::<std::fmt::Error>().is_some());
/// ```
#[derive(Debug, thiserror::Error)]
#[error("function `{name}`: {source}")]
pub struct FunctionError {
    /// The name the function was registered with.
    pub name: String,
    /// The function's error.
    #[source]
    pub source: EvaluationError,
}

impl FunctionError {
    /// The error of function `name`.
    pub fn new(name: &str, source: impl Into<EvaluationError>) -> Self {
        Self {
            name: name.to_string(),
            source: source.into(),
        }
    }

    /// The function's error as its own type, if it is an `E`.
    pub fn downcast_ref<E: std::error::Error + 'static>(&self) -> Option<&E> {
        self.source.downcast_ref::<E>()
    }
}

/// A twice differentiable scalar function of all `dim()` coordinates, with its
/// Hessian on a sparsity pattern that is fixed once (per mesh topology).
///
/// The pattern lists lower-triangle entries: `(i, j)` with the value meaning
/// H\_ij (= H\_ji). An off-diagonal pair is given once, in either order; duplicates are
/// allowed and summed (so a finite-element term can list each element's block as is).
/// `hessian_values` writes one value per pattern entry, in pattern order.
///
/// Implement this for an energy term (bending, strain) or a global constraint
/// (area, volume). Constraint gradients are dense; their Hessians are sparse.
///
/// Evaluation is fallible ([`EvaluationError`]): an `Err` at a line search's trial point
/// rejects the point (the search backs off, as from a folded mesh); anywhere else it ends the
/// run with [`crate::MinimizeError::Function`], which names the function and keeps its error.
///
/// ```
/// use minimize::{EvaluationError, SmoothFunction};
/// /// f(x) = ½ Σ x_i²
/// struct HalfSquare(usize);
/// impl SmoothFunction for HalfSquare {
///     fn dim(&self) -> usize { self.0 }
///     fn hessian_pattern(&self) -> Vec<(usize, usize)> { (0..self.0).map(|i| (i, i)).collect() }
///     fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
///         Ok(0.5 * x.iter().map(|v| v * v).sum::<f64>())
///     }
///     fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
///         g.copy_from_slice(x);
///         Ok(())
///     }
///     fn hessian_values(&self, _x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
///         h.fill(1.0);
///         Ok(())
///     }
/// }
/// let f = HalfSquare(3);
/// assert_eq!(f.value(&[1.0, 2.0, 2.0]).unwrap(), 4.5);
/// ```
pub trait SmoothFunction: Send + Sync {
    /// Number of coordinates the function takes.
    fn dim(&self) -> usize;
    /// Lower-triangle Hessian entries; called once when a solver workspace is built.
    fn hessian_pattern(&self) -> Vec<(usize, usize)>;
    /// f(x), or why it cannot be evaluated at `x`.
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError>;
    /// ∇f(x), overwriting `g` (length `dim()`).
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError>;
    /// Hessian values at `x`, one per entry of [`Self::hessian_pattern`], overwriting `h`.
    fn hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError>;
    /// The elements whose local Hessians [`Self::hessian_values`] sums (each a list of vertex
    /// indices; vertex v owns coordinates 3v, 3v + 1, 3v + 2), for symmetry-reduced assembly
    /// (see [`crate::StepFrames::symmetry_images`]). `None`, the default, for a function that is
    /// not assembled from elements; a function that returns `Some` must also implement
    /// [`Self::weighted_hessian_values`].
    fn hessian_elements(&self) -> Option<Vec<Vec<u32>>> {
        None
    }
    /// Hessian values like [`Self::hessian_values`], with element e (of
    /// [`Self::hessian_elements`]) counted `weights[e]` times and not computed where the weight
    /// is 0. The default ignores the weights, which is right only for all-one weights; it is
    /// never called for a function whose `hessian_elements` is `None`.
    fn weighted_hessian_values(
        &self,
        x: &[f64],
        weights: &[f64],
        h: &mut [f64],
    ) -> Result<(), EvaluationError> {
        let _ = weights;
        self.hessian_values(x, h)
    }
    /// A positive semidefinite approximation of the Hessian where the exact one has negative
    /// curvature from the function's own nonconvexity (a projected-Newton Hessian), one value per
    /// pattern entry. Used by [`crate::HessianChoice::ConvexifiedUntilUnshifted`]; the default is
    /// the exact Hessian.
    fn convexified_hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        self.hessian_values(x, h)
    }
    /// [`Self::convexified_hessian_values`] with element weights, as
    /// [`Self::weighted_hessian_values`]; the default is the exact weighted Hessian.
    fn weighted_convexified_hessian_values(
        &self,
        x: &[f64],
        weights: &[f64],
        h: &mut [f64],
    ) -> Result<(), EvaluationError> {
        self.weighted_hessian_values(x, weights, h)
    }
    /// `Err(why)` if `x` is not an admissible configuration (for a mesh: an inverted or
    /// degenerate facet). The line search backs off from such points; a start that is not
    /// admissible is [`crate::MinimizeError::Tangled`], with this error as its source.
    fn check(&self, _x: &[f64]) -> Result<(), EvaluationError> {
        Ok(())
    }
}

/// A linear function aᵀx (dense gradient, zero Hessian), e.g. a gauge constraint.
///
/// ```
/// use minimize::{LinearFunction, SmoothFunction};
/// assert_eq!(LinearFunction(vec![1.0, 2.0]).value(&[3.0, 4.0]).unwrap(), 11.0);
/// ```
#[derive(Debug, Clone)]
pub struct LinearFunction(pub Vec<f64>);

impl SmoothFunction for LinearFunction {
    fn dim(&self) -> usize {
        self.0.len()
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok(self.0.iter().zip(x).map(|(a, b)| a * b).sum())
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.copy_from_slice(&self.0);
        Ok(())
    }
    fn hessian_values(&self, _x: &[f64], _h: &mut [f64]) -> Result<(), EvaluationError> {
        Ok(())
    }
}
