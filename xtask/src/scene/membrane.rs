//! The `[membrane]` section: composition and phase diagram.

use std::{path::Path, sync::Arc};

use serde::Deserialize;

use phase::{composition::MolarMasses, liquidus, LeverRule, LiquidusTable, Membrane};

use super::Ctx;
use crate::error::XtaskError;

/// Which liquidus model to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LiquidusChoice {
    /// Monotone cubic (PCHIP) interpolant: the default.
    #[default]
    Monotone,
    /// The paper's sixth-order least-squares polynomial (valid only where it is monotone and inside 0..1).
    PaperPolynomial,
}

/// `[membrane]`: exactly one of `dppc_wt_percent` and `dppc_mole_fraction`, and optionally the liquidus model, a
/// liquidus CSV file, the solidus composition and the molar-area ratio.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MembraneSection {
    /// DPPC weight percent, [0, 100].
    pub dppc_wt_percent: Option<f64>,
    /// DPPC mole fraction z_A, (0, y_A).
    pub dppc_mole_fraction: Option<f64>,
    /// Liquidus model.
    #[serde(default)]
    pub liquidus: LiquidusChoice,
    /// A liquidus table in the format of `shared/data/dopc-dppc-liquidus.csv` (relative to the scene file).
    pub liquidus_csv: Option<String>,
    /// Solidus composition y_A, (0, 1].
    pub solidus_mole_fraction: Option<f64>,
    /// Molar-area ratio c = A_S / A_L, > 0.
    pub molar_area_ratio: Option<f64>,
}

impl MembraneSection {
    /// Validates the section and builds the membrane.
    pub(crate) fn build(&self, ctx: &Ctx, dir: &Path) -> Result<Membrane, XtaskError> {
        let defaults = LeverRule::default();
        let y = match self.solidus_mole_fraction {
            Some(y) => {
                if !(y.is_finite() && y > 0.0 && y <= 1.0) {
                    return Err(ctx.invalid(
                        "membrane.solidus_mole_fraction",
                        y,
                        "must be a finite number in (0, 1]",
                    ));
                }
                y
            }
            None => defaults.solidus_mole_fraction(),
        };
        let c = match self.molar_area_ratio {
            Some(c) => ctx.in_open("membrane.molar_area_ratio", c, 0.0, f64::INFINITY)?,
            None => defaults.molar_area_ratio(),
        };
        let lever = LeverRule::try_new(y, c)?;
        let z = match (self.dppc_wt_percent, self.dppc_mole_fraction) {
            (Some(_), Some(_)) => {
                return Err(ctx.invalid(
                    "membrane",
                    "both dppc_wt_percent and dppc_mole_fraction",
                    "give exactly one of `dppc_wt_percent` and `dppc_mole_fraction`",
                ))
            }
            (None, None) => {
                return Err(ctx.invalid(
                    "membrane",
                    "no composition",
                    "missing composition: give `dppc_wt_percent` (0-100) or `dppc_mole_fraction`",
                ))
            }
            (Some(w), None) => {
                let w = ctx.in_closed("membrane.dppc_wt_percent", w, 0.0, 100.0)?;
                let z = MolarMasses::default().mole_fraction(w)?;
                if !(z > 0.0 && z < y) {
                    return Err(ctx.invalid(
                        "membrane.dppc_wt_percent",
                        w,
                        format!(
                            "gives z_A = {z:.4}; the composition must lie strictly between 0 and the solidus \
                             y_A = {y} (that is, below {:.2} wt%)",
                            MolarMasses::default().wt_percent(y)?
                        ),
                    ));
                }
                z
            }
            (None, Some(z)) => ctx
                .in_open("membrane.dppc_mole_fraction", z, 0.0, y)
                .map_err(|_| {
                    ctx.invalid(
                        "membrane.dppc_mole_fraction",
                        z,
                        format!("must be in (0, {y}): strictly between 0 and the solidus composition y_A = {y}"),
                    )
                })?,
        };
        let table = match &self.liquidus_csv {
            Some(p) => {
                let path = dir.join(p);
                if !path.is_file() {
                    return Err(ctx.invalid(
                        "membrane.liquidus_csv",
                        format!("\"{p}\""),
                        format!("no such file: {}", path.display()),
                    ));
                }
                let table = LiquidusTable::from_csv_path(&path).map_err(|e| {
                    ctx.invalid("membrane.liquidus_csv", format!("\"{p}\""), e.to_string())
                })?;
                for w in table.warnings() {
                    eprintln!(
                        "warning: {}: `membrane.liquidus_csv` {}: {w}",
                        ctx.file,
                        path.display()
                    );
                }
                table
            }
            None => LiquidusTable::embedded(),
        };
        let bad_table = |e: phase::PhaseError| match &self.liquidus_csv {
            Some(p) => ctx.invalid(
                "membrane.liquidus_csv",
                format!("\"{p}\""),
                format!("the liquidus model cannot be fitted to it: {e}"),
            ),
            None => XtaskError::Phase(e),
        };
        let model: Arc<dyn liquidus::LiquidusModel> =
            match (self.liquidus, self.liquidus_csv.is_some()) {
                (LiquidusChoice::Monotone, false) => phase::default_liquidus(),
                (LiquidusChoice::Monotone, true) => {
                    Arc::new(liquidus::MonotoneCubic::fit(&table).map_err(bad_table)?)
                }
                (LiquidusChoice::PaperPolynomial, _) => {
                    Arc::new(liquidus::PaperPolynomial::fit(&table).map_err(bad_table)?)
                }
            };
        Membrane::try_new(z, model, lever).map_err(|e| {
            ctx.invalid(
                "membrane",
                format!("z_A = {z:.4}"),
                format!("the liquidus model rejects it: {e}"),
            )
        })
    }
}
