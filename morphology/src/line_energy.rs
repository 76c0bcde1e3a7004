//! Line energy of the solid-fluid boundary (eq M4) in the units of Figures 3-4.

use mesh::Outline;

use crate::error::{MorphologyError, Result};

/// The physical scales that set the line energy against the scale-invariant bending energy: B, σ and the vesicle
/// size. Defaults are the paper's: B = 25 k_BT, σ = 1 k_BT/nm, D = 30 µm (Methods, Figure 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineEnergyScale {
    /// Bending modulus B, k_BT.
    pub bending_kt: f64,
    /// Line energy σ, k_BT/nm.
    pub line_energy_kt_per_nm: f64,
    /// Vesicle diameter D, µm.
    pub diameter_um: f64,
}

impl Default for LineEnergyScale {
    fn default() -> Self {
        Self {
            bending_kt: 25.0,
            line_energy_kt_per_nm: 1.0,
            diameter_um: 30.0,
        }
    }
}

impl LineEnergyScale {
    /// Validated scales (all finite and positive).
    pub fn try_new(bending_kt: f64, line_energy_kt_per_nm: f64, diameter_um: f64) -> Result<Self> {
        for (field, v) in [
            ("bending_kt", bending_kt),
            ("line_energy_kt_per_nm", line_energy_kt_per_nm),
            ("diameter_um", diameter_um),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(MorphologyError::OutOfRange {
                    field,
                    value: v.to_string(),
                    valid: "must be finite and > 0".into(),
                });
            }
        }
        Ok(Self {
            bending_kt,
            line_energy_kt_per_nm,
            diameter_um,
        })
    }

    /// The reduced vesicle size R/(B/σ) of Figure S4 (R the radius of the sphere of the same area).
    ///
    /// ```
    /// // D = 30 µm, B = 25 kT, σ = 1 kT/nm: R = 15 000 nm, B/σ = 25 nm.
    /// let s = morphology::LineEnergyScale::default();
    /// assert!((s.reduced_size() - 600.0).abs() < 1e-9);
    /// ```
    pub fn reduced_size(&self) -> f64 {
        let radius_nm = 0.5 * self.diameter_um * 1e3;
        radius_nm * self.line_energy_kt_per_nm / self.bending_kt
    }

    /// A scale with the given reduced size R/(B/σ), keeping B and σ.
    pub fn with_reduced_size(self, reduced_size: f64) -> Self {
        let radius_nm = reduced_size * self.bending_kt / self.line_energy_kt_per_nm;
        Self {
            diameter_um: 2.0 * radius_nm / 1e3,
            ..self
        }
    }
}

/// Perimeter P/R of the eq M1 outline with ratio α that encloses the solid area φs · 4πR² (flat reference).
///
/// ```
/// // A circle (α = 1) of area 0.02 · 4π: P = 2π r with r = √(0.08).
/// let p = morphology::line_energy::reduced_perimeter(1.0, 0.02).unwrap();
/// assert!((p - 2.0 * std::f64::consts::PI * 0.08f64.sqrt()).abs() < 1e-12);
/// ```
pub fn reduced_perimeter(alpha: f64, solid_area_fraction: f64) -> Result<f64> {
    if !(solid_area_fraction.is_finite() && solid_area_fraction > 0.0 && solid_area_fraction < 1.0)
    {
        return Err(MorphologyError::OutOfRange {
            field: "solid_area_fraction",
            value: solid_area_fraction.to_string(),
            valid: "must be in (0, 1)".into(),
        });
    }
    let outline = Outline::with_area(alpha, 4.0 * std::f64::consts::PI * solid_area_fraction)
        .map_err(|e| MorphologyError::OutOfRange {
            field: "alpha",
            value: alpha.to_string(),
            valid: e.to_string(),
        })?;
    Ok(outline.perimeter())
}

/// Line energy σP in units of 8πB (eq M4, Figure 4): σ P/(8πB) = (R/(B/σ)) (P/R)/(8π).
pub fn line_energy_over_8pi_b(
    alpha: f64,
    solid_area_fraction: f64,
    scale: &LineEnergyScale,
) -> Result<f64> {
    Ok(
        scale.reduced_size() * reduced_perimeter(alpha, solid_area_fraction)?
            / (8.0 * std::f64::consts::PI),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Figure 4: line energy grows with √φs and with α (longer perimeter for more petaled outlines).
    #[test]
    fn line_energy_grows_with_area_and_alpha() {
        let s = LineEnergyScale::default();
        let e = |a: f64, p: f64| line_energy_over_8pi_b(a, p, &s).unwrap();
        assert!((e(1.0, 0.08) / e(1.0, 0.02) - 2.0).abs() < 1e-12);
        let alphas = [1.0, 1.1, 1.2, 1.4, 1.7, 2.1, 3.5];
        for w in alphas.windows(2) {
            assert!(e(w[1], 0.04) > e(w[0], 0.04));
        }
        // Order of magnitude at the paper's parameters: tens of 8πB, far above the elastic energy (~1).
        assert!(
            e(1.0, 0.02) > 30.0 && e(1.0, 0.02) < 60.0,
            "{}",
            e(1.0, 0.02)
        );
    }

    #[test]
    fn bad_scales_are_rejected() {
        assert!(LineEnergyScale::try_new(25.0, -1.0, 30.0).is_err());
        assert!(LineEnergyScale::try_new(f64::NAN, 1.0, 30.0).is_err());
        assert!(reduced_perimeter(0.5, 0.02).is_err());
        assert!(reduced_perimeter(1.0, 0.0).is_err());
    }
}
