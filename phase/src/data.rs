//! Liquidus data: the fluid-phase boundary of the DOPC/DPPC phase diagram as a table of
//! (DPPC mole fraction, liquidus temperature) points.
//!
//! The CSV format is that of `shared/data/dopc-dppc-liquidus.csv`: a header line naming the columns, then one row per
//! composition. Required columns are `dppc_mole_fraction` and `t_liquidus_c`; `dppc_wt_percent` and `t_std_c` are
//! optional. Columns may come in any order; unknown columns are an error (they usually mean a typo).

use std::path::Path;

use crate::error::PhaseError;

/// The default table, embedded so that everything runs with no input file.
///
/// **Provenance: this is a reconstruction, not measured data.** The paper's Figure S1 points are not published as
/// numbers; this table is a smooth curve made to agree with what the paper states (the SI example: x_A = 0.432 at
/// 34 °C; φs ≈ 0.30 two degrees below the 70 wt% liquidus; φs ≈ 0.14 at room temperature for 30 wt%; the liquidus
/// slopes implied by the eq 9 values; pure DPPC melting at 41 °C). Cite it as a reconstruction.
pub const EMBEDDED_TABLE_CSV: &str = include_str!("../data/dopc-dppc-liquidus.csv");

/// One row of a liquidus table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiquidusPoint {
    /// Overall DPPC mole fraction z_A (equal to the fluid composition x_A on the liquidus).
    pub dppc_mole_fraction: f64,
    /// Liquidus temperature, °C.
    pub t_liquidus_c: f64,
    /// Standard deviation of the liquidus temperature, °C, if given.
    pub t_std_c: Option<f64>,
    /// DPPC weight percent, if given.
    pub dppc_wt_percent: Option<f64>,
}

/// A validated liquidus table: at least three points, compositions strictly inside (0, 1) and strictly increasing,
/// temperatures finite and strictly increasing with composition.
#[derive(Debug, Clone, PartialEq)]
pub struct LiquidusTable {
    points: Vec<LiquidusPoint>,
    source: String,
}

/// The fewest points any liquidus model accepts.
pub const MIN_POINTS: usize = 3;

impl LiquidusTable {
    /// The embedded default table (a reconstruction; see [`EMBEDDED_TABLE_CSV`]).
    ///
    /// ```
    /// let t = phase::LiquidusTable::embedded();
    /// assert_eq!(t.points().len(), 10);
    /// ```
    pub fn embedded() -> Self {
        Self::from_csv_str(EMBEDDED_TABLE_CSV, "embedded dopc-dppc-liquidus.csv")
            .expect("the embedded liquidus table is valid (checked by a unit test)")
    }

    /// Reads and validates a table from a CSV file.
    pub fn from_csv_path(path: &Path) -> Result<Self, PhaseError> {
        let text = std::fs::read_to_string(path).map_err(|e| PhaseError::Table {
            source_name: format!(" {}", path.display()),
            message: format!("cannot read the file: {e}"),
        })?;
        Self::from_csv_str(&text, &path.display().to_string())
    }

    /// Parses and validates a table from CSV text; `source` names it in error messages.
    pub fn from_csv_str(text: &str, source: &str) -> Result<Self, PhaseError> {
        let err = |message: String| PhaseError::Table {
            source_name: format!(" {source}"),
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (_, header) = lines
            .next()
            .ok_or_else(|| err("the file is empty".into()))?;
        let cols: Vec<&str> = header.split(',').map(|c| c.trim()).collect();
        let mut ix_x = None;
        let mut ix_t = None;
        let mut ix_std = None;
        let mut ix_wt = None;
        for (i, c) in cols.iter().enumerate() {
            let slot = match *c {
                "dppc_mole_fraction" => &mut ix_x,
                "t_liquidus_c" => &mut ix_t,
                "t_std_c" => &mut ix_std,
                "dppc_wt_percent" => &mut ix_wt,
                other => {
                    return Err(err(format!(
                        "unknown column `{other}` in the header; expected dppc_mole_fraction, t_liquidus_c \
                         and optionally dppc_wt_percent, t_std_c"
                    )))
                }
            };
            if slot.replace(i).is_some() {
                return Err(err(format!("column `{c}` appears twice in the header")));
            }
        }
        let ix_x =
            ix_x.ok_or_else(|| err("missing required column `dppc_mole_fraction`".into()))?;
        let ix_t = ix_t.ok_or_else(|| err("missing required column `t_liquidus_c`".into()))?;
        let mut points = Vec::new();
        for (lineno, line) in lines {
            let fields: Vec<&str> = line.split(',').map(|f| f.trim()).collect();
            if fields.len() != cols.len() {
                return Err(err(format!(
                    "line {}: {} fields, but the header has {} columns",
                    lineno + 1,
                    fields.len(),
                    cols.len()
                )));
            }
            let num = |i: usize| -> Result<f64, PhaseError> {
                let v: f64 = fields[i].parse().map_err(|_| {
                    err(format!(
                        "line {}, column `{}`: `{}` is not a number",
                        lineno + 1,
                        cols[i],
                        fields[i]
                    ))
                })?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(err(format!(
                        "line {}, column `{}`: {v} is not finite",
                        lineno + 1,
                        cols[i]
                    )))
                }
            };
            let x = num(ix_x)?;
            if !(x > 0.0 && x < 1.0) {
                return Err(err(format!(
                    "line {}, column `dppc_mole_fraction`: {x} is outside the valid range (0, 1)",
                    lineno + 1
                )));
            }
            let t = num(ix_t)?;
            if !(-100.0..=200.0).contains(&t) {
                return Err(err(format!(
                    "line {}, column `t_liquidus_c`: {t} °C is outside the plausible range [-100, 200] °C",
                    lineno + 1
                )));
            }
            let t_std_c = ix_std.map(num).transpose()?;
            if let Some(s) = t_std_c {
                if s < 0.0 {
                    return Err(err(format!(
                        "line {}, column `t_std_c`: {s} must be >= 0",
                        lineno + 1
                    )));
                }
            }
            let dppc_wt_percent = ix_wt.map(num).transpose()?;
            points.push(LiquidusPoint {
                dppc_mole_fraction: x,
                t_liquidus_c: t,
                t_std_c,
                dppc_wt_percent,
            });
        }
        if points.len() < MIN_POINTS {
            return Err(err(format!(
                "{} data rows; at least {MIN_POINTS} are needed",
                points.len()
            )));
        }
        for w in points.windows(2) {
            if w[1].dppc_mole_fraction <= w[0].dppc_mole_fraction {
                return Err(err(format!(
                    "dppc_mole_fraction must increase strictly from row to row: {} follows {}",
                    w[1].dppc_mole_fraction, w[0].dppc_mole_fraction
                )));
            }
            if w[1].t_liquidus_c <= w[0].t_liquidus_c {
                return Err(err(format!(
                    "t_liquidus_c must increase strictly with dppc_mole_fraction (a liquidus is monotone): {} °C \
                     at x = {} follows {} °C at x = {}",
                    w[1].t_liquidus_c, w[1].dppc_mole_fraction, w[0].t_liquidus_c, w[0].dppc_mole_fraction
                )));
            }
        }
        Ok(Self {
            points,
            source: source.to_string(),
        })
    }

    /// The rows, in increasing composition.
    pub fn points(&self) -> &[LiquidusPoint] {
        &self.points
    }

    /// Where the table came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Compositions x_A of the rows.
    pub fn mole_fractions(&self) -> Vec<f64> {
        self.points.iter().map(|p| p.dppc_mole_fraction).collect()
    }

    /// Liquidus temperatures of the rows, °C.
    pub fn temperatures_c(&self) -> Vec<f64> {
        self.points.iter().map(|p| p.t_liquidus_c).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_table_is_valid() {
        let t = LiquidusTable::from_csv_str(EMBEDDED_TABLE_CSV, "embedded").unwrap();
        assert_eq!(t.points().len(), 10);
        assert_eq!(t.points()[0].t_liquidus_c, 16.9);
    }

    #[test]
    fn bad_tables_are_rejected_with_the_row_and_column() {
        let cases = [
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.2,x\n0.3,30\n",
                "not a number",
            ),
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n1.2,20\n0.3,30\n",
                "(0, 1)",
            ),
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.2,16\n0.3,30\n",
                "increase strictly",
            ),
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.2,20\n",
                "at least 3",
            ),
            (
                "dppc_mole_fraction,t_liq\n0.1,17\n",
                "unknown column `t_liq`",
            ),
            ("t_liquidus_c\n17\n20\n30\n", "dppc_mole_fraction"),
            ("dppc_mole_fraction,t_liquidus_c\n0.1,17,3\n", "3 fields"),
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.2,inf\n0.3,30\n",
                "not finite",
            ),
        ];
        for (text, needle) in cases {
            let e = LiquidusTable::from_csv_str(text, "case.csv")
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(needle) && e.contains("case.csv"),
                "{e} (wanted {needle})"
            );
        }
    }

    #[test]
    fn missing_file_is_reported() {
        let e = LiquidusTable::from_csv_path(Path::new("/nonexistent/liq.csv")).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/liq.csv"));
    }
}
