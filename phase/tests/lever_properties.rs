//! Property tests of the lever rule (eq S1) on the default model.

use phase::{Membrane, SolidFraction};
use proptest::prelude::*;

fn membrane(z: f64) -> Membrane {
    Membrane::from_mole_fraction(z).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// φs ∈ [0, 1] everywhere the model is valid.
    #[test]
    fn phi_is_a_fraction(z in 0.107f64..0.949, t in 16.9f64..60.0) {
        let phi = membrane(z).solid_area_fraction(t).unwrap();
        prop_assert!((0.0..=1.0).contains(&phi), "{}", phi);
    }

    /// φs is non-increasing in T, and dφs/dT ≤ 0 agrees with a finite difference away from the liquidus kink.
    #[test]
    fn phi_non_increasing_in_t(z in 0.107f64..0.949, t in 16.9f64..45.0, dt in 1e-4f64..2.0) {
        let m = membrane(z);
        let t2 = t + dt;
        prop_assert!(m.solid_area_fraction(t2).unwrap() <= m.solid_area_fraction(t).unwrap());
        let d = m.d_solid_area_fraction_dt(t).unwrap();
        prop_assert!(d <= 0.0);
        let h = 1e-6;
        let tl = m.liquidus_temperature_c();
        if t - h > 16.9 && (t - tl).abs() > 1e-3 {
            let fd = (m.solid_area_fraction(t + h).unwrap() - m.solid_area_fraction(t - h).unwrap()) / (2.0 * h);
            prop_assert!((fd - d).abs() <= 1e-5 * (1.0 + d.abs()), "{} vs {}", fd, d);
        }
    }

    /// φs is continuous at the liquidus (it is zero there and grows linearly below it).
    #[test]
    fn phi_continuous_at_liquidus(z in 0.107f64..0.949) {
        let m = membrane(z);
        let tl = m.liquidus_temperature_c();
        prop_assert_eq!(m.solid_area_fraction(tl).unwrap(), 0.0);
        let eps = 1e-7;
        if tl - eps > 16.9 {
            // Just below the liquidus φs is small and grows linearly, with the one-sided slope at the kink
            // (steep next to the solidus, where y_A − z is small).
            let below = m.solid_area_fraction(tl - eps).unwrap();
            let d = m.d_solid_area_fraction_dt(tl).unwrap();
            prop_assert!(below >= 0.0 && below <= 2.0 * eps * d.abs(), "{} vs slope {}", below, d);
            prop_assert!((below / eps + d).abs() <= 1e-3 * d.abs().max(1e-6), "{} vs {}", below / eps, d);
        }
    }

    /// Mass balance: the solid (y_A) and fluid (x_A) compositions recombine to z with the lipid fractions implied by
    /// the area fraction and c = A_S/A_L.
    #[test]
    fn mass_balance_recombines_to_z(z in 0.107f64..0.949, t in 16.9f64..40.9) {
        let m = membrane(z);
        let phi = m.solid_area_fraction(t).unwrap();
        let x = m.fluid_mole_fraction(t).unwrap();
        let y = m.solidus_mole_fraction();
        let c = m.molar_area_ratio();
        // Solid lipids n_s occupy n_s c of the area units; fluid lipids n_f occupy n_f.
        let ns = phi / (phi + c * (1.0 - phi));
        let recombined = ns * y + (1.0 - ns) * x;
        prop_assert!((recombined - z).abs() < 1e-12, "{} vs {}", recombined, z);
    }
}
