//! Liquidus data: the fluid-phase boundary of the DOPC/DPPC phase diagram as a table of
//! (DPPC mole fraction, liquidus temperature) points.
//!
//! The CSV format is that of `shared/data/dopc-dppc-liquidus.csv`: a header line naming the columns, then one row per
//! composition. Required columns are `dppc_mole_fraction` and `t_liquidus_c`; `dppc_wt_percent` and `t_std_c` are
//! optional. Columns may come in any order; unknown columns are an error (they usually mean a typo). The text is read
//! with the `csv` crate: quoted fields, blank lines and `#` comment lines are fine; a UTF-8 byte-order mark (as
//! spreadsheet programs write) is dropped and reported in [`LiquidusTable::warnings`].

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
    warnings: Vec<String>,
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

    /// Parses and validates a table from CSV text; `source` names it in error messages, which give the line.
    ///
    /// ```
    /// let t = phase::LiquidusTable::from_csv_str(
    ///     "\u{feff}\"dppc_mole_fraction\",\"t_liquidus_c\"\n0.1,18\n0.4,32.5\n0.7,38\n",
    ///     "spreadsheet.csv",
    /// )
    /// .unwrap();
    /// assert_eq!(t.points().len(), 3);
    /// assert!(t.warnings()[0].contains("byte-order mark"));
    /// let e = phase::LiquidusTable::from_csv_str("dppc_mole_fraction,t_liquidus_c\n0.1,18\n0.1,20\n0.7,38\n", "dup.csv");
    /// assert!(e.unwrap_err().to_string().contains("line 3"));
    /// ```
    pub fn from_csv_str(text: &str, source: &str) -> Result<Self, PhaseError> {
        let err = |message: String| PhaseError::Table {
            source_name: format!(" {source}"),
            message,
        };
        let mut warnings = Vec::new();
        let text = match text.strip_prefix('\u{feff}') {
            Some(rest) => {
                warnings.push(
                    "starts with a UTF-8 byte-order mark (U+FEFF, as spreadsheet programs write); it was ignored"
                        .to_string(),
                );
                rest
            }
            None => text,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let mut records = reader.records().filter(|r| {
            // A line of spaces is a record of one empty field: skip it like an empty line.
            !matches!(r, Ok(rec) if rec.len() == 1 && rec[0].is_empty())
        });
        let line_of = |r: &csv::StringRecord| r.position().map_or(0, |p| p.line());
        let header = records
            .next()
            .ok_or_else(|| err("the file is empty (no header line)".into()))?
            .map_err(|e| err(format!("not valid CSV: {e}")))?;
        let cols: Vec<String> = header.iter().map(str::to_string).collect();
        let mut ix_x = None;
        let mut ix_t = None;
        let mut ix_std = None;
        let mut ix_wt = None;
        for (i, c) in cols.iter().enumerate() {
            let slot = match c.as_str() {
                "dppc_mole_fraction" => &mut ix_x,
                "t_liquidus_c" => &mut ix_t,
                "t_std_c" => &mut ix_std,
                "dppc_wt_percent" => &mut ix_wt,
                other => {
                    return Err(err(format!(
                        "line {}: unknown column `{}` in the header; expected dppc_mole_fraction, \
                         t_liquidus_c and optionally dppc_wt_percent, t_std_c",
                        line_of(&header),
                        other.escape_debug()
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
        let mut points: Vec<LiquidusPoint> = Vec::new();
        let mut lines = Vec::new();
        for rec in records {
            let rec = rec.map_err(|e| err(format!("not valid CSV: {e}")))?;
            let lineno = line_of(&rec);
            points.push(parse_row(
                &rec,
                lineno,
                &cols,
                [ix_x, ix_t],
                [ix_std, ix_wt],
                &err,
            )?);
            lines.push(lineno);
        }
        if points.len() < MIN_POINTS {
            return Err(err(format!(
                "{} data rows; at least {MIN_POINTS} are needed",
                points.len()
            )));
        }
        for (k, w) in points.windows(2).enumerate() {
            let line = lines[k + 1];
            if w[1].dppc_mole_fraction == w[0].dppc_mole_fraction {
                return Err(err(format!(
                    "line {line}: dppc_mole_fraction {} appears twice (also on line {}); each composition once",
                    w[1].dppc_mole_fraction, lines[k]
                )));
            }
            if w[1].dppc_mole_fraction < w[0].dppc_mole_fraction {
                return Err(err(format!(
                    "line {line}: dppc_mole_fraction must increase strictly from row to row: {} follows {}",
                    w[1].dppc_mole_fraction, w[0].dppc_mole_fraction
                )));
            }
            if w[1].t_liquidus_c <= w[0].t_liquidus_c {
                return Err(err(format!(
                    "line {line}: t_liquidus_c must increase strictly with dppc_mole_fraction (a liquidus is \
                     monotone): {} °C at x = {} follows {} °C at x = {}",
                    w[1].t_liquidus_c, w[1].dppc_mole_fraction, w[0].t_liquidus_c, w[0].dppc_mole_fraction
                )));
            }
        }
        Ok(Self {
            points,
            source: source.to_string(),
            warnings,
        })
    }

    /// What was tolerated while reading (a byte-order mark), for the caller to show.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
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

/// One data row: the field count, the numbers and their ranges, with the line in every message.
fn parse_row(
    rec: &csv::StringRecord,
    lineno: u64,
    cols: &[String],
    [ix_x, ix_t]: [usize; 2],
    [ix_std, ix_wt]: [Option<usize>; 2],
    err: &dyn Fn(String) -> PhaseError,
) -> Result<LiquidusPoint, PhaseError> {
    if rec.len() != cols.len() {
        return Err(err(format!(
            "line {lineno}: {} fields, but the header has {} columns",
            rec.len(),
            cols.len()
        )));
    }
    let num = |i: usize| -> Result<f64, PhaseError> {
        let v: f64 = rec[i].parse().map_err(|_| {
            err(format!(
                "line {lineno}, column `{}`: `{}` is not a number",
                cols[i], &rec[i]
            ))
        })?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(err(format!(
                "line {lineno}, column `{}`: {v} is not finite",
                cols[i]
            )))
        }
    };
    let x = num(ix_x)?;
    if !(x > 0.0 && x < 1.0) {
        return Err(err(format!(
            "line {lineno}, column `dppc_mole_fraction`: {x} is outside the valid range (0, 1)"
        )));
    }
    let t = num(ix_t)?;
    if !(-100.0..=200.0).contains(&t) {
        return Err(err(format!(
            "line {lineno}, column `t_liquidus_c`: {t} °C is outside the plausible range [-100, 200] °C"
        )));
    }
    let t_std_c = ix_std.map(num).transpose()?;
    if let Some(s) = t_std_c {
        if s < 0.0 {
            return Err(err(format!(
                "line {lineno}, column `t_std_c`: {s} must be >= 0"
            )));
        }
    }
    let dppc_wt_percent = ix_wt.map(num).transpose()?;
    if let Some(w) = dppc_wt_percent {
        if !(0.0..=100.0).contains(&w) {
            return Err(err(format!(
                "line {lineno}, column `dppc_wt_percent`: {w} is outside the valid range [0, 100]"
            )));
        }
    }
    Ok(LiquidusPoint {
        dppc_mole_fraction: x,
        t_liquidus_c: t,
        t_std_c,
        dppc_wt_percent,
    })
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
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17,3\n",
                "line 2: 3 fields",
            ),
            ("", "empty"),
            ("\u{feff}", "empty"),
            ("dppc_mole_fraction,t_liquidus_c\n0.1,17\n", "1 data rows"),
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.2,NaN\n0.3,30\n",
                "line 3, column `t_liquidus_c`: NaN is not finite",
            ),
            (
                "dppc_mole_fraction,t_liquidus_c\n-0.1,17\n0.2,20\n0.3,30\n",
                "line 2, column `dppc_mole_fraction`: -0.1",
            ),
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.2,20\n0.2,30\n",
                "line 4: dppc_mole_fraction 0.2 appears twice",
            ),
            (
                "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.3,20\n0.2,30\n",
                "line 4: dppc_mole_fraction must increase",
            ),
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
    fn quoted_header_bom_comments_and_blank_lines_are_read() {
        let text = "\u{feff}# made by a spreadsheet\n\"dppc_mole_fraction\",\"t_liquidus_c\"\n\n0.1,17\n  \n0.2,20\n0.3,30\n";
        let t = LiquidusTable::from_csv_str(text, "case.csv").unwrap();
        assert_eq!(t.mole_fractions(), vec![0.1, 0.2, 0.3]);
        assert_eq!(t.warnings().len(), 1);
        let plain = LiquidusTable::from_csv_str(
            "dppc_mole_fraction,t_liquidus_c\n0.1,17\n0.2,20\n0.3,30\n",
            "p",
        )
        .unwrap();
        assert!(plain.warnings().is_empty());
    }

    #[test]
    fn missing_file_is_reported() {
        let e = LiquidusTable::from_csv_path(Path::new("/nonexistent/liq.csv")).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/liq.csv"));
    }
}
