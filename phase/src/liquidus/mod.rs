//! Liquidus models: the fluid-phase DPPC fraction x_A(T) on the liquidus, its temperature derivative, and the
//! temperature at which a composition enters the two-phase region.
//!
//! Two models share the [`LiquidusModel`] trait:
//! - [`PaperPolynomial`]: the paper's sixth-order least-squares polynomial x_A = f(T) (SI section 2), solved in a
//!   Chebyshev basis by SVD. On the shipped table it is not monotone (it dips below x_A = 0 near 19-20 °C); its
//!   [`FitDiagnostics`] report where it is valid and evaluation elsewhere is an error.
//! - [`MonotoneCubic`]: a monotone piecewise-cubic Hermite interpolant (Fritsch-Carlson / PCHIP) of T(x_A),
//!   inverted. Monotone by construction and the default for every higher layer.

mod monotone;
mod polynomial;

pub use monotone::MonotoneCubic;
pub use polynomial::PaperPolynomial;

use crate::error::PhaseError;

/// A model of the liquidus line of a binary phase diagram.
pub trait LiquidusModel: Send + Sync + std::fmt::Debug {
    /// Short name (`"monotone"`, `"paper-polynomial"`).
    fn name(&self) -> &str;
    /// DPPC mole fraction x_A of the fluid on the liquidus at temperature T (°C).
    fn fluid_mole_fraction(&self, temperature_c: f64) -> Result<f64, PhaseError>;
    /// dx_A/dT at temperature T, per °C (positive: the fluid gets richer in DPPC as T rises).
    fn d_fluid_mole_fraction_dt(&self, temperature_c: f64) -> Result<f64, PhaseError>;
    /// The temperature at which the liquidus passes through x_A = z, i.e. where a membrane of overall composition z
    /// enters the two-phase region on cooling.
    fn liquidus_temperature_c(&self, composition: f64) -> Result<f64, PhaseError>;
    /// The temperature interval (°C) on which the model is valid: inside the data, monotone, and inside 0..1.
    fn valid_range_c(&self) -> (f64, f64);
    /// Temperatures (ascending) inside the valid range where the model is not infinitely smooth (knots of a
    /// piecewise model). Empty for a polynomial.
    fn knots_c(&self) -> Vec<f64>;
    /// Fit quality and validity diagnostics.
    fn diagnostics(&self) -> &FitDiagnostics;
}

/// Diagnostics of a liquidus fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitDiagnostics {
    /// Model name.
    pub model: String,
    /// Residuals x_A(data) − x_A(model) at each data temperature (zero for an interpolant).
    pub residuals: Vec<f64>,
    /// Root-mean-square residual.
    pub rms_residual: f64,
    /// 2-norm condition number of the least-squares design matrix (`None` for an interpolant).
    pub condition_number: Option<f64>,
    /// Temperature range covered by the data, °C.
    pub data_range_c: (f64, f64),
    /// The largest interval within the data range on which the model is monotone increasing and inside 0..1, and
    /// which contains the hottest data point; the model's valid range.
    pub valid_range_c: (f64, f64),
    /// Sub-intervals of the data range where the model is not monotone increasing.
    pub non_monotone_ranges_c: Vec<(f64, f64)>,
    /// Sub-intervals of the data range where the model leaves 0..1.
    pub out_of_unit_ranges_c: Vec<(f64, f64)>,
}

impl FitDiagnostics {
    /// True if the model is monotone and inside 0..1 over the whole data range.
    pub fn is_valid_on_whole_data_range(&self) -> bool {
        self.non_monotone_ranges_c.is_empty() && self.out_of_unit_ranges_c.is_empty()
    }
}

/// Scans the predicate `ok` on a fine grid over `range` and returns the maximal runs where the
/// predicate fails, as (start, end) temperature intervals.
pub(crate) fn failing_runs(
    range: (f64, f64),
    samples: usize,
    ok: impl Fn(f64) -> bool,
) -> Vec<(f64, f64)> {
    let mut runs = Vec::new();
    let mut start: Option<f64> = None;
    let mut last_bad = range.0;
    for i in 0..=samples {
        let t = range.0 + (range.1 - range.0) * i as f64 / samples as f64;
        if ok(t) {
            if let Some(s) = start.take() {
                runs.push((s, last_bad));
            }
        } else {
            if start.is_none() {
                start = Some(t);
            }
            last_bad = t;
        }
    }
    if let Some(s) = start {
        runs.push((s, last_bad));
    }
    runs
}

/// Builds the model selected by name on `table`: `"monotone"` (default) or `"paper-polynomial"`.
pub fn model_by_name(
    name: &str,
    table: &crate::LiquidusTable,
) -> Result<std::sync::Arc<dyn LiquidusModel>, PhaseError> {
    match name {
        "monotone" => Ok(std::sync::Arc::new(MonotoneCubic::fit(table)?)),
        "paper-polynomial" => Ok(std::sync::Arc::new(PaperPolynomial::fit(table)?)),
        other => Err(PhaseError::Fit {
            model: other.to_string(),
            message: "unknown liquidus model; valid: \"monotone\", \"paper-polynomial\"".into(),
        }),
    }
}
