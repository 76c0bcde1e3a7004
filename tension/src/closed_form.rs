//! Closed forms: the thermal-only solution of eq 5 (φs = 0), eq 7 (ΔT_max) and eq 9 (τ_max).

use crate::error::{non_negative, positive, TensionError};
use crate::properties::PhysicalProperties;

/// The solution of eq 5 with φs = 0 (κ' = κ_F constant) for a linear ramp at rate r (> 0,
/// cooling) followed by an optional hold.
///
/// During the ramp du/dt = −(k'' − κr) u + κr with u(0) = 0, so with λ = k'' − κr
/// u(t) = κr (1 − e^{−λt})/λ (λ may be negative for very large vesicles: no steady state);
/// during the hold (dT/dt = 0) du/dt = −k'' u and u decays as e^{−k''(t − t_ramp)}.
/// The quasi-steady strain of the ramp is κr/(k'' − κr) ≈ κr/k'', τ ≈ K_a κ |dT/dt| / k''.
///
/// ```
/// use tension::ThermalRamp;
/// let r = ThermalRamp::new(0.0013, 0.005, 0.3 / 60.0, f64::INFINITY).unwrap();
/// // long times: the quasi-steady strain κr/(k'' − κr)
/// let qs = 0.005 * 0.005 / (0.0013 - 0.005 * 0.005);
/// assert!((r.strain_at(1e6) - qs).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalRamp {
    k: f64,
    kappa: f64,
    rate: f64,
    ramp_end_s: f64,
}

impl ThermalRamp {
    /// k'' (1/s), κ (1/°C, >= 0), cooling rate r = −dT/dt (°C/s, > 0), end of the ramp (s, may be ∞).
    pub fn new(
        k_double_prime_per_s: f64,
        kappa_per_c: f64,
        cooling_rate_c_per_s: f64,
        ramp_end_s: f64,
    ) -> Result<Self, TensionError> {
        Ok(Self {
            k: positive("k_double_prime_per_s", k_double_prime_per_s)?,
            kappa: non_negative("kappa_per_c", kappa_per_c)?,
            rate: positive("cooling_rate_c_per_s", cooling_rate_c_per_s)?,
            ramp_end_s: if ramp_end_s == f64::INFINITY {
                ramp_end_s
            } else {
                non_negative("ramp_end_s", ramp_end_s)?
            },
        })
    }

    fn ramp(&self, t: f64) -> f64 {
        let lambda = self.k - self.kappa * self.rate;
        let x = lambda * t;
        // (1 − e^{−x})/λ = t · (1 − e^{−x})/x, stable for x → 0
        let g = if x.abs() < 1e-8 {
            t * (1.0 - 0.5 * x)
        } else {
            -(-x).exp_m1() / lambda
        };
        self.kappa * self.rate * g
    }

    /// Areal strain u(t).
    pub fn strain_at(&self, t: f64) -> f64 {
        if t <= self.ramp_end_s {
            self.ramp(t)
        } else {
            self.ramp(self.ramp_end_s) * (-self.k * (t - self.ramp_end_s)).exp()
        }
    }

    /// Quasi-steady strain of the ramp, κr/(k'' − κr) (None when κr >= k'').
    pub fn quasi_steady_strain(&self) -> Option<f64> {
        let lambda = self.k - self.kappa * self.rate;
        (lambda > 0.0).then(|| self.kappa * self.rate / lambda)
    }
}

/// Eq 7: ΔT_max = |dT/dt| / k'' (K), the quench depth at the tension peak.
///
/// ```
/// // 30 µm at 0.3 °C/min: between 3 and 4 K (paper)
/// let dt = tension::delta_t_max_eq7_k(0.3 / 60.0, 0.0013);
/// assert!(dt > 3.0 && dt < 4.0);
/// ```
pub fn delta_t_max_eq7_k(cooling_rate_c_per_s: f64, k_double_prime_per_s: f64) -> f64 {
    cooling_rate_c_per_s.abs() / k_double_prime_per_s
}

/// Eq 9: τ_max = ΔT_max K_a ΔA^{f-s} c / (S_liq (1 − z_A)) (mN/m), written with the signs that make
/// it positive on cooling (the paper's (dT/dt)/(z_A − 1) has two negative factors).
///
/// The paper's 34 mN/m (70 wt%) and 2.9 mN/m (30 wt%) for a 30 µm vesicle at 0.3 °C/min come from
/// its own polynomial liquidus. The `phase` crate's default (monotone cubic) liquidus has
/// S_liq = 10.2 K at z = 0.714 (70 wt%) and 44.1 K at z = 0.315 (30 wt%), which give 35.8 and
/// 3.46 mN/m (ΔT_max = 3.89 K); the paper's values correspond to S_liq ≈ 10.8 K and ≈ 53 K.
pub fn tau_max_eq9_mn_per_m(
    props: &PhysicalProperties,
    delta_t_max_k: f64,
    dppc_mole_fraction: f64,
    liquidus_slope_k: f64,
) -> f64 {
    delta_t_max_k
        * props.area_modulus_mn_per_m
        * props.area_change_fluid_to_solid
        * props.molar_area_ratio()
        / (liquidus_slope_k * (1.0 - dppc_mole_fraction))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thermal_ramp_satisfies_its_ode() {
        // du/dt = −k'' u + (1 + u) κ r, checked by central differences
        let r = ThermalRamp::new(0.0116, 0.005, 0.005, f64::INFINITY).unwrap();
        for t in [1.0, 100.0, 1000.0] {
            let h = 1e-3;
            let du = (r.strain_at(t + h) - r.strain_at(t - h)) / (2.0 * h);
            let u = r.strain_at(t);
            let rhs = -0.0116 * u + (1.0 + u) * 0.005 * 0.005;
            assert!((du - rhs).abs() < 1e-9 * 0.005 * 0.005, "{t}");
        }
    }

    /// Paper eq 7 example: 30 µm vesicle (1/k'' ≈ 12.8 min) at 0.3 K/min: ΔT_max in 3-4 K.
    #[test]
    fn eq7_for_30um_is_between_3_and_4_k() {
        let k = crate::relaxation_rate_per_s(&PhysicalProperties::default(), 30.0).unwrap();
        let dt = delta_t_max_eq7_k(0.3 / 60.0, k);
        assert!(dt > 3.0 && dt < 4.0, "{dt}");
    }

    /// Eq 9 inverted with the paper's own numbers: the 34 mN/m at 70 wt% (z ≈ 0.716) needs
    /// S_liq ≈ 10.8 K; eq 9 is linear in 1/S_liq.
    #[test]
    fn eq9_is_inverse_in_slope_and_matches_paper_scale() {
        let p = PhysicalProperties::default();
        let k = crate::relaxation_rate_per_s(&p, 30.0).unwrap();
        let dt = delta_t_max_eq7_k(0.3 / 60.0, k);
        let a = tau_max_eq9_mn_per_m(&p, dt, 0.716, 10.8);
        let b = tau_max_eq9_mn_per_m(&p, dt, 0.716, 21.6);
        assert!((a / b - 2.0).abs() < 1e-12);
        assert!((a - 34.0).abs() < 1.0, "{a}");
    }
}
