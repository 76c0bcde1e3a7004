//! Cooling programs T(t): linear ramp, ramp then hold, ramp with an exponential tail, user table.
//!
//! Every program is a list of smooth pieces (linear or exponential in time); the joints between
//! pieces are kinks of T(t) and therefore breakpoints of the tension ODE's right-hand side.

use crate::error::{finite, non_negative, positive, TensionError};

/// One smooth piece of a cooling program, valid on `[t0_s, t1_s]`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece {
    /// T = T0 + slope (t − t0).
    Linear {
        t0_s: f64,
        t1_s: f64,
        temp0_c: f64,
        slope_c_per_s: f64,
    },
    /// T = T∞ + ΔT0 exp(−(t − t0)/τ).
    Exponential {
        t0_s: f64,
        t1_s: f64,
        target_c: f64,
        offset0_c: f64,
        time_constant_s: f64,
    },
}

impl Piece {
    fn t0(&self) -> f64 {
        match *self {
            Piece::Linear { t0_s, .. } | Piece::Exponential { t0_s, .. } => t0_s,
        }
    }
    fn t1(&self) -> f64 {
        match *self {
            Piece::Linear { t1_s, .. } | Piece::Exponential { t1_s, .. } => t1_s,
        }
    }
    /// (T, dT/dt, d²T/dt²) at time t.
    fn eval(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Piece::Linear {
                t0_s,
                temp0_c,
                slope_c_per_s,
                ..
            } => (temp0_c + slope_c_per_s * (t - t0_s), slope_c_per_s, 0.0),
            Piece::Exponential {
                t0_s,
                target_c,
                offset0_c,
                time_constant_s,
                ..
            } => {
                let d = offset0_c * (-(t - t0_s) / time_constant_s).exp();
                (
                    target_c + d,
                    -d / time_constant_s,
                    d / (time_constant_s * time_constant_s),
                )
            }
        }
    }
    /// Times in [t0, t1] at which T(t) = temp (each piece is monotone or constant).
    fn crossing(&self, temp: f64) -> Option<f64> {
        let t = match *self {
            Piece::Linear {
                t0_s,
                temp0_c,
                slope_c_per_s,
                ..
            } => {
                if slope_c_per_s == 0.0 {
                    return None;
                }
                t0_s + (temp - temp0_c) / slope_c_per_s
            }
            Piece::Exponential {
                t0_s,
                target_c,
                offset0_c,
                time_constant_s,
                ..
            } => {
                let ratio = (temp - target_c) / offset0_c;
                if !(ratio > 0.0 && ratio <= 1.0) {
                    return None;
                }
                t0_s - time_constant_s * ratio.ln()
            }
        };
        (t >= self.t0() && t <= self.t1()).then_some(t)
    }
}

/// A temperature program T(t) starting at t = 0, validated at construction.
///
/// ```
/// use tension::CoolingProgram;
/// // Paper default: 40 °C → 22 °C at 0.3 °C/min.
/// let c = CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap();
/// assert_eq!(c.end_time_s(), 3600.0);
/// assert!((c.temperature_c(1800.0) - 31.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CoolingProgram {
    pieces: Vec<Piece>,
}

impl CoolingProgram {
    /// Linear ramp from `start_c` down to `end_c` at `rate_c_per_min` (> 0).
    pub fn linear_ramp(
        start_c: f64,
        end_c: f64,
        rate_c_per_min: f64,
    ) -> Result<Self, TensionError> {
        Self::ramp_hold(start_c, end_c, rate_c_per_min, 0.0)
    }

    /// Linear ramp from `start_c` down to `hold_c`, then constant at `hold_c` for `hold_minutes`
    /// (the paper's shallow quenches).
    pub fn ramp_hold(
        start_c: f64,
        hold_c: f64,
        rate_c_per_min: f64,
        hold_minutes: f64,
    ) -> Result<Self, TensionError> {
        finite("start_c", start_c)?;
        finite("end_c", hold_c)?;
        let rate = positive("rate_c_per_min", rate_c_per_min)? / 60.0;
        let hold = non_negative("hold_minutes", hold_minutes)? * 60.0;
        if hold_c >= start_c {
            return Err(TensionError::InvalidParameter {
                field: "end_c",
                value: hold_c,
                valid: "below start_c (a cooling program)",
            });
        }
        let t1 = (start_c - hold_c) / rate;
        let mut pieces = vec![Piece::Linear {
            t0_s: 0.0,
            t1_s: t1,
            temp0_c: start_c,
            slope_c_per_s: -rate,
        }];
        if hold > 0.0 {
            pieces.push(Piece::Linear {
                t0_s: t1,
                t1_s: t1 + hold,
                temp0_c: hold_c,
                slope_c_per_s: 0.0,
            });
        }
        Ok(Self { pieces })
    }

    /// Linear ramp at `rate_c_per_min` that turns, without a kink in T(t), into an exponential
    /// approach to `target_c` with time constant `tail_time_constant_minutes` (Methods: "a modest
    /// tail, a reduction in cooling rate towards zero"). The tail starts where
    /// T = target + rate·τ (so that dT/dt is continuous) and lasts `tail_minutes`.
    pub fn ramp_tail(
        start_c: f64,
        target_c: f64,
        rate_c_per_min: f64,
        tail_time_constant_minutes: f64,
        tail_minutes: f64,
    ) -> Result<Self, TensionError> {
        finite("start_c", start_c)?;
        finite("target_c", target_c)?;
        let rate = positive("rate_c_per_min", rate_c_per_min)? / 60.0;
        let tau = positive("tail_time_constant_minutes", tail_time_constant_minutes)? * 60.0;
        let tail = positive("tail_minutes", tail_minutes)? * 60.0;
        let offset = rate * tau;
        if start_c - target_c <= offset {
            return Err(TensionError::InvalidParameter {
                field: "target_c",
                value: target_c,
                valid: "below start_c − rate·tail_time_constant (the ramp must come first)",
            });
        }
        let t1 = (start_c - target_c - offset) / rate;
        Ok(Self {
            pieces: vec![
                Piece::Linear {
                    t0_s: 0.0,
                    t1_s: t1,
                    temp0_c: start_c,
                    slope_c_per_s: -rate,
                },
                Piece::Exponential {
                    t0_s: t1,
                    t1_s: t1 + tail,
                    target_c,
                    offset0_c: offset,
                    time_constant_s: tau,
                },
            ],
        })
    }

    /// A user table of (time_s, temperature_c) rows, interpolated linearly: at least two rows,
    /// times from exactly 0 and strictly increasing, temperatures finite and never rising (a
    /// cooling program: cooling and holds, no warming). Eq 5 describes a taut vesicle whose
    /// equilibrium area shrinks; on warming A_eq grows past the area the volume fills, the vesicle
    /// goes flaccid, and eq 5 would report a negative tension. Each error names the row.
    ///
    /// ```
    /// use tension::{CoolingProgram, TensionError};
    /// let c = CoolingProgram::table(&[(0.0, 40.0), (600.0, 35.0), (1200.0, 35.0)]).unwrap();
    /// assert_eq!(c.temperature_c(300.0), 37.5);
    /// let e = CoolingProgram::table(&[(0.0, 30.0), (600.0, 40.0)]).unwrap_err();
    /// assert!(matches!(e, TensionError::TableRow { row: 1, column: "temperature_c", .. }));
    /// ```
    pub fn table(points: &[(f64, f64)]) -> Result<Self, TensionError> {
        if points.len() < 2 {
            return Err(TensionError::InvalidInput {
                field: "cooling.table",
                reason: format!("needs at least 2 rows, got {}", points.len()),
            });
        }
        let row_error =
            |row: usize, column: &'static str, value: f64, valid: String| TensionError::TableRow {
                table: "cooling.table",
                row,
                column,
                value,
                valid,
            };
        for (row, &(time_s, temperature_c)) in points.iter().enumerate() {
            if !temperature_c.is_finite() {
                return Err(row_error(
                    row,
                    "temperature_c",
                    temperature_c,
                    "finite".into(),
                ));
            }
            if row == 0 && time_s != 0.0 {
                return Err(row_error(0, "time_s", time_s, "exactly 0".into()));
            }
            if row == 0 {
                continue;
            }
            let (t_prev, temp_prev) = points[row - 1];
            if !(time_s.is_finite() && time_s > t_prev) {
                return Err(row_error(
                    row,
                    "time_s",
                    time_s,
                    format!("finite and above the previous row's {t_prev} s"),
                ));
            }
            if temperature_c > temp_prev {
                return Err(row_error(
                    row,
                    "temperature_c",
                    temperature_c,
                    format!(
                        "at most the previous row's {temp_prev} °C (a cooling program cools or \
                         holds; on warming the vesicle goes flaccid and eq 5 does not apply)"
                    ),
                ));
            }
        }
        let pieces = points
            .windows(2)
            .map(|w| {
                let ((ta, xa), (tb, xb)) = (w[0], w[1]);
                Piece::Linear {
                    t0_s: ta,
                    t1_s: tb,
                    temp0_c: xa,
                    slope_c_per_s: (xb - xa) / (tb - ta),
                }
            })
            .collect();
        Ok(Self { pieces })
    }

    fn piece(&self, t: f64) -> &Piece {
        let i = self.pieces.partition_point(|p| p.t0() <= t);
        &self.pieces[i.saturating_sub(1)]
    }

    /// T(t) in °C. At a joint the value of the piece that starts there (T is continuous anyway).
    pub fn temperature_c(&self, time_s: f64) -> f64 {
        self.piece(time_s).eval(time_s).0
    }

    /// dT/dt in °C/s; at a joint, the value of the piece that starts there.
    pub fn rate_c_per_s(&self, time_s: f64) -> f64 {
        self.piece(time_s).eval(time_s).1
    }

    /// (T, dT/dt, d²T/dt²) at `time_s`.
    pub fn evaluate(&self, time_s: f64) -> (f64, f64, f64) {
        self.piece(time_s).eval(time_s)
    }

    /// (T, dT/dt, d²T/dt²) at `time_s` on the piece that contains `piece_time_s` (one-sided
    /// values at a joint: evaluate a segment's end point with the segment's own piece).
    pub fn evaluate_on_piece_of(&self, time_s: f64, piece_time_s: f64) -> (f64, f64, f64) {
        self.piece(piece_time_s).eval(time_s)
    }

    /// T at t = 0 (the zero-tension reference of eq 5).
    pub fn start_temperature_c(&self) -> f64 {
        self.temperature_c(0.0)
    }

    /// Time at which the program ends (s).
    pub fn end_time_s(&self) -> f64 {
        self.pieces.last().map_or(0.0, Piece::t1)
    }

    /// Interior joints between pieces (s), increasing.
    pub fn joint_times_s(&self) -> Vec<f64> {
        self.pieces.iter().skip(1).map(Piece::t0).collect()
    }

    /// Every time in [0, end] at which T(t) = `temperature_c`, increasing, duplicates removed.
    pub fn crossing_times_s(&self, temperature_c: f64) -> Vec<f64> {
        let mut out: Vec<f64> = self
            .pieces
            .iter()
            .filter_map(|p| p.crossing(temperature_c))
            .collect();
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// (lowest, highest) temperature visited.
    pub fn temperature_span_c(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for p in &self.pieces {
            for t in [p.t0(), p.t1()] {
                let x = p.eval(t).0;
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_hold_has_a_joint_and_holds() {
        let c = CoolingProgram::ramp_hold(40.0, 38.0, 0.3, 10.0).unwrap();
        let tj = 2.0 / 0.3 * 60.0;
        assert_eq!(c.joint_times_s(), vec![tj]);
        assert_eq!(c.temperature_c(tj + 100.0), 38.0);
        assert_eq!(c.rate_c_per_s(tj), 0.0);
        assert!((c.end_time_s() - (tj + 600.0)).abs() < 1e-9);
    }

    /// The tail joins the ramp with a continuous cooling rate and approaches the target.
    #[test]
    fn ramp_tail_is_c1_and_approaches_target() {
        let c = CoolingProgram::ramp_tail(40.0, 22.0, 0.3, 5.0, 60.0).unwrap();
        let tj = c.joint_times_s()[0];
        let left = c.pieces[0].eval(tj).1;
        let right = c.pieces[1].eval(tj).1;
        assert!((left - right).abs() < 1e-15);
        let t_end = c.temperature_c(c.end_time_s());
        assert!(t_end > 22.0 && t_end - 22.0 < 0.3 * 5.0 * (-12.0f64).exp() * 1.01);
    }

    #[test]
    fn table_interpolates_and_finds_crossings() {
        let c = CoolingProgram::table(&[(0.0, 40.0), (100.0, 30.0), (200.0, 30.0), (300.0, 25.0)])
            .unwrap();
        assert!((c.temperature_c(50.0) - 35.0).abs() < 1e-12);
        assert_eq!(c.crossing_times_s(35.0), vec![50.0]);
        // the hold at 30 °C has no crossing of its own: its ends are the ramps' crossings
        assert_eq!(c.crossing_times_s(30.0), vec![100.0, 200.0]);
        assert_eq!(c.temperature_span_c(), (25.0, 40.0));
    }

    #[test]
    fn non_increasing_table_time_is_rejected_with_its_row() {
        let e = CoolingProgram::table(&[(0.0, 40.0), (10.0, 35.0), (10.0, 30.0)]).unwrap_err();
        assert!(
            matches!(
                e,
                TensionError::TableRow {
                    row: 2,
                    column: "time_s",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(
            e.to_string().contains("cooling.table[2].time_s = 10"),
            "{e}"
        );
        let e = CoolingProgram::table(&[(5.0, 40.0), (10.0, 35.0)]).unwrap_err();
        assert!(e.to_string().contains("cooling.table[0].time_s = 5"), "{e}");
        let e = CoolingProgram::table(&[(0.0, 40.0), (10.0, f64::NAN)]).unwrap_err();
        assert!(
            e.to_string()
                .contains("cooling.table[1].temperature_c = NaN"),
            "{e}"
        );
    }

    /// A table that warms (here from 30 °C to 40 °C, across a 36.3 °C liquidus) is an error naming
    /// the row where T rises: eq 5 would report a negative tension for the flaccid vesicle.
    #[test]
    fn warming_table_is_rejected_with_the_row_where_t_rises() {
        let e = CoolingProgram::table(&[(0.0, 30.0), (600.0, 30.0), (1200.0, 40.0)]).unwrap_err();
        assert!(
            matches!(e, TensionError::TableRow { row: 2, column: "temperature_c", value, .. } if value == 40.0),
            "{e:?}"
        );
        let msg = e.to_string();
        assert!(msg.contains("cooling.table[2].temperature_c = 40"), "{msg}");
        assert!(msg.contains("previous row's 30 °C"), "{msg}");
        // a hold (equal temperatures) is a cooling program
        assert!(CoolingProgram::table(&[(0.0, 30.0), (600.0, 30.0)]).is_ok());
    }

    #[test]
    fn heating_ramp_is_rejected() {
        assert!(CoolingProgram::linear_ramp(22.0, 40.0, 0.3).is_err());
        assert!(CoolingProgram::linear_ramp(40.0, 22.0, 0.0).is_err());
    }
}
