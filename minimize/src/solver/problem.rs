//! An energy problem as data: weighted energy terms, global equality constraints
//! with targets, and fixed coordinates (a gauge that removes exact zero modes).

use crate::error::MinimizeError;
use crate::solver::function::{FunctionError, SmoothFunction};

/// One weighted energy term, E\_t = w · f(x).
pub struct Term {
    /// Name used in reports and errors.
    pub name: String,
    /// The function.
    pub function: Box<dyn SmoothFunction>,
    /// Its weight (stiffness continuation and regularisation ramps change it).
    pub weight: f64,
}

impl Term {
    /// f(x) (unweighted), its error named after the term.
    pub fn value(&self, x: &[f64]) -> Result<f64, FunctionError> {
        self.function
            .value(x)
            .map_err(|e| FunctionError::new(&self.name, e))
    }

    /// ∇f(x) (unweighted) into `g`, its error named after the term.
    pub fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), FunctionError> {
        self.function
            .gradient(x, g)
            .map_err(|e| FunctionError::new(&self.name, e))
    }
}

/// One equality constraint c(x) = target, met to `tolerance · scale`.
pub struct Constraint {
    /// Name used in reports and errors.
    pub name: String,
    /// The function c.
    pub function: Box<dyn SmoothFunction>,
    /// Target value.
    pub target: f64,
    /// Scale for relative residuals: |target| unless that is zero, then 1.
    pub scale: f64,
}

impl Constraint {
    /// c(x), its error named after the constraint.
    pub fn value(&self, x: &[f64]) -> Result<f64, FunctionError> {
        self.function
            .value(x)
            .map_err(|e| FunctionError::new(&self.name, e))
    }

    /// ∇c(x) into `g`, its error named after the constraint.
    pub fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), FunctionError> {
        self.function
            .gradient(x, g)
            .map_err(|e| FunctionError::new(&self.name, e))
    }
}

/// Minimise E(x) = Σ\_t w\_t f\_t(x) subject to c\_k(x) = target\_k, with the
/// coordinates in `fixed` held at their initial values.
///
/// ```
/// use minimize::{EvaluationError, Problem, SmoothFunction};
/// struct Sum(usize);
/// impl SmoothFunction for Sum {
///     fn dim(&self) -> usize { self.0 }
///     fn hessian_pattern(&self) -> Vec<(usize, usize)> { vec![] }
///     fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> { Ok(x.iter().sum()) }
///     fn gradient(&self, _x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
///         g.fill(1.0);
///         Ok(())
///     }
///     fn hessian_values(&self, _x: &[f64], _h: &mut [f64]) -> Result<(), EvaluationError> {
///         Ok(())
///     }
/// }
/// let mut p = Problem::new(2).unwrap();
/// p.add_constraint("sum", Box::new(Sum(2)), 1.0).unwrap();
/// assert!(p.add_constraint("nan", Box::new(Sum(2)), f64::NAN).is_err());
/// assert!(p.add_constraint("wrong dim", Box::new(Sum(3)), 1.0).is_err());
/// ```
pub struct Problem {
    dim: usize,
    terms: Vec<Term>,
    constraints: Vec<Constraint>,
    fixed: Vec<bool>,
    metric: Vec<f64>,
    frames: Option<Box<dyn StepFrames>>,
}

/// Per-vertex step directions (for 3 coordinates per vertex): the Newton step of
/// vertex v is B\_v s\_v with B\_v the first `dims()[v]` columns of an orthonormal frame
/// recomputed from x every iteration. With one column (the vertex normal) on the
/// fluid vertices, fluid steps are normal-only: the nearly flat tangential
/// (vertex-sliding) modes of a fluid membrane are removed from the Newton system.
pub trait StepFrames: Send + Sync {
    /// Number of step directions per vertex (0 to 3), fixed per topology.
    fn dims(&self) -> Vec<usize>;
    /// Frames at `x`: `out[v]` holds the directions of vertex v as columns
    /// (`out[v][3p..3p+3]` is direction p).
    fn frames(&self, x: &[f64], out: &mut [[f64; 9]]);
    /// The vertex whose reduced directions each vertex shares (`None`: every vertex
    /// its own). With a symmetry, each orbit moves with one representative
    /// (`owners[r] == r`); the other members' frames are the representative's
    /// directions mapped by the symmetry, with the same number of columns.
    fn owners(&self) -> Option<Vec<u32>> {
        None
    }
    /// The symmetry group behind [`Self::owners`], as the image of every vertex under each of
    /// its elements other than the identity (`images[g][v]`). With it, a solver assembles the
    /// Hessian from one element per orbit, weighted by the orbit's size: on the symmetric
    /// subspace the reduced Hessian is the same, for a fraction of the element Hessians
    /// (a quarter for a symmetry group of two mirror planes). `None` (the
    /// default): every element is assembled.
    fn symmetry_images(&self) -> Option<Vec<Vec<u32>>> {
        None
    }
}

impl std::fmt::Debug for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("dim", &self.dim)
            .field(
                "terms",
                &self
                    .terms
                    .iter()
                    .map(|t| (&t.name, t.weight))
                    .collect::<Vec<_>>(),
            )
            .field(
                "constraints",
                &self
                    .constraints
                    .iter()
                    .map(|c| (&c.name, c.target))
                    .collect::<Vec<_>>(),
            )
            .field("fixed", &self.fixed.iter().filter(|f| **f).count())
            .finish()
    }
}

fn invalid(
    field: &'static str,
    value: impl std::fmt::Display,
    expected: &'static str,
) -> MinimizeError {
    MinimizeError::InvalidInput {
        field,
        value: value.to_string(),
        expected,
    }
}

impl Problem {
    /// An empty problem in `dim` coordinates.
    pub fn new(dim: usize) -> Result<Self, MinimizeError> {
        if dim == 0 {
            return Err(invalid("dim", dim, "at least 1"));
        }
        Ok(Self {
            dim,
            terms: Vec::new(),
            constraints: Vec::new(),
            fixed: vec![false; dim],
            metric: vec![1.0; dim],
            frames: None,
        })
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.dim
    }

    fn check_function(&self, name: &str, f: &dyn SmoothFunction) -> Result<(), MinimizeError> {
        if f.dim() != self.dim {
            return Err(MinimizeError::BadFunction {
                name: name.to_string(),
                reason: format!("dimension {} but the problem has {}", f.dim(), self.dim),
            });
        }
        Ok(())
    }

    /// Adds the energy term `weight · f`; returns its index.
    pub fn add_term(
        &mut self,
        name: &str,
        function: Box<dyn SmoothFunction>,
        weight: f64,
    ) -> Result<usize, MinimizeError> {
        self.check_function(name, function.as_ref())?;
        if !weight.is_finite() {
            return Err(invalid("term weight", weight, "a finite number"));
        }
        self.terms.push(Term {
            name: name.to_string(),
            function,
            weight,
        });
        Ok(self.terms.len() - 1)
    }

    /// Adds the constraint `c(x) = target`; returns its index.
    pub fn add_constraint(
        &mut self,
        name: &str,
        function: Box<dyn SmoothFunction>,
        target: f64,
    ) -> Result<usize, MinimizeError> {
        self.check_function(name, function.as_ref())?;
        if !target.is_finite() {
            return Err(invalid("constraint target", target, "a finite number"));
        }
        let scale = if target != 0.0 { target.abs() } else { 1.0 };
        self.constraints.push(Constraint {
            name: name.to_string(),
            function,
            target,
            scale,
        });
        Ok(self.constraints.len() - 1)
    }

    /// Adds `c(x) = target` with an explicit residual scale (for a target near zero,
    /// such as a gauge constraint, where |target| is no scale).
    pub fn add_constraint_with_scale(
        &mut self,
        name: &str,
        function: Box<dyn SmoothFunction>,
        target: f64,
        scale: f64,
    ) -> Result<usize, MinimizeError> {
        if !(scale > 0.0 && scale.is_finite()) {
            return Err(invalid("constraint scale", scale, "finite and > 0"));
        }
        let i = self.add_constraint(name, function, target)?;
        self.constraints[i].scale = scale;
        Ok(i)
    }

    /// Changes the weight of term `index` (stiffness continuation).
    pub fn set_weight(&mut self, index: usize, weight: f64) -> Result<(), MinimizeError> {
        if !weight.is_finite() {
            return Err(invalid("term weight", weight, "a finite number"));
        }
        let n = self.terms.len();
        let t = self
            .terms
            .get_mut(index)
            .ok_or_else(|| invalid("term index", index, "an index returned by add_term"))?;
        debug_assert!(index < n);
        t.weight = weight;
        Ok(())
    }

    /// Changes the target of constraint `index` (continuation in reduced volume).
    pub fn set_target(&mut self, index: usize, target: f64) -> Result<(), MinimizeError> {
        if !target.is_finite() {
            return Err(invalid("constraint target", target, "a finite number"));
        }
        let c = self.constraints.get_mut(index).ok_or_else(|| {
            invalid(
                "constraint index",
                index,
                "an index returned by add_constraint",
            )
        })?;
        c.target = target;
        c.scale = if target != 0.0 { target.abs() } else { 1.0 };
        Ok(())
    }

    /// Holds coordinates `indices` at their initial values (for example the six
    /// coordinates chosen by [`crate::rigid_body_gauge`]).
    pub fn fix(&mut self, indices: &[usize]) -> Result<(), MinimizeError> {
        for &i in indices {
            if i >= self.dim {
                return Err(invalid(
                    "fixed coordinate",
                    i,
                    "below the problem dimension",
                ));
            }
            self.fixed[i] = true;
        }
        if self.fixed.iter().all(|f| *f) {
            return Err(invalid(
                "fixed coordinates",
                indices.len(),
                "fewer than the dimension",
            ));
        }
        Ok(())
    }

    /// Diagonal metric M used for inertia-control shifts H + δM and for the
    /// restoration and gradient steps (for a mesh: lumped vertex areas). Default 1.
    pub fn set_metric(&mut self, metric: Vec<f64>) -> Result<(), MinimizeError> {
        if metric.len() != self.dim {
            return Err(invalid(
                "metric length",
                metric.len(),
                "equal to the problem dimension",
            ));
        }
        if let Some(bad) = metric.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
            return Err(invalid("metric entry", bad, "finite and > 0"));
        }
        self.metric = metric;
        Ok(())
    }

    /// Restricts Newton steps to per-vertex directions (see [`StepFrames`]). Use
    /// linear gauge constraints ([`crate::rigid_body_constraints`]) instead of fixed
    /// coordinates with frames.
    pub fn set_step_frames(&mut self, frames: Box<dyn StepFrames>) -> Result<(), MinimizeError> {
        if frames.dims().len() * 3 != self.dim {
            return Err(invalid(
                "step frames",
                frames.dims().len(),
                "one per 3 coordinates",
            ));
        }
        if self.fixed.iter().any(|f| *f) {
            return Err(invalid(
                "step frames",
                "fixed coordinates",
                "no fixed coordinates",
            ));
        }
        self.frames = Some(frames);
        Ok(())
    }

    /// The step frames, if set.
    pub fn step_frames(&self) -> Option<&dyn StepFrames> {
        self.frames.as_deref()
    }

    /// The energy terms.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// The constraints.
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// Which coordinates are fixed.
    pub fn fixed(&self) -> &[bool] {
        &self.fixed
    }

    /// The metric.
    pub fn metric(&self) -> &[f64] {
        &self.metric
    }

    /// E(x); the first term that cannot be evaluated is the error.
    pub fn energy(&self, x: &[f64]) -> Result<f64, FunctionError> {
        self.terms.iter().map(|t| Ok(t.weight * t.value(x)?)).sum()
    }

    /// The weighted value of every term, by name.
    pub fn term_energies(&self, x: &[f64]) -> Result<Vec<(String, f64)>, FunctionError> {
        self.terms
            .iter()
            .map(|t| Ok((t.name.clone(), t.weight * t.value(x)?)))
            .collect()
    }

    /// Largest relative constraint residual max\_k |c\_k(x) − target\_k| / scale\_k.
    pub fn constraint_residual(&self, x: &[f64]) -> Result<f64, FunctionError> {
        self.constraints.iter().try_fold(0.0, |m: f64, c| {
            Ok(m.max((c.value(x)? - c.target).abs() / c.scale))
        })
    }

    /// The first `Err` of any function's [`SmoothFunction::check`].
    pub fn check(&self, x: &[f64]) -> Result<(), FunctionError> {
        for t in &self.terms {
            t.function
                .check(x)
                .map_err(|e| FunctionError::new(&t.name, e))?;
        }
        for c in &self.constraints {
            c.function
                .check(x)
                .map_err(|e| FunctionError::new(&c.name, e))?;
        }
        Ok(())
    }
}
