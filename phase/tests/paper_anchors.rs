//! Every number the paper states about the phase diagram, as a test, with the default (monotone) liquidus model on
//! the embedded table.
//!
//! The embedded table is a reconstruction from the paper's anchor values (see `phase::data`), so the tolerances are
//! those the reconstruction allows: the SI example is matched to its printed digits; the two text statements to the
//! accuracy with which "≈ 0.30" and "≈ 0.14" can be read from Figure 1C.

use phase::{
    composition::wt_percent_to_mole_fraction,
    equilibrium_area::relative_equilibrium_area_equal_kappa,
    liquidus::{LiquidusModel, PaperPolynomial},
    LiquidusTable, Membrane, SolidFraction,
};

/// SI section 2: T = 34 °C, z_A = 0.517 gives x_A = 0.432, φs ≈ 0.12 and A_eq ≈ 0.95 (eq S1, eq S2 with
/// κ_F = κ_S = 0.005 /°C, ΔA = 0.17, A_eq(40 °C) = 1).
#[test]
fn si_example_34c_50wt() {
    let m = Membrane::from_mole_fraction(0.517).unwrap();
    let x = m.fluid_mole_fraction(34.0).unwrap();
    assert!((x - 0.432).abs() <= 0.005, "x_A = {x}");
    let phi = m.solid_area_fraction(34.0).unwrap();
    assert!((phi - 0.12).abs() <= 0.01, "φs = {phi}");
    let a = relative_equilibrium_area_equal_kappa(&m, 34.0, 40.0, 0.005, 0.17).unwrap();
    assert!((a - 0.95).abs() <= 0.005, "A_eq = {a}");
}

/// Main text, Figure 1C: "a 2 °C quench produces, in vesicle membranes containing 70% DPPC, a solid area fraction
/// φs of ~30%". Tolerance ± 0.05.
#[test]
fn quench_2c_below_liquidus_70wt_gives_phi_0p30() {
    let m = Membrane::from_wt_percent(70.0).unwrap();
    let phi = m
        .solid_area_fraction(m.liquidus_temperature_c() - 2.0)
        .unwrap();
    assert!((phi - 0.30).abs() <= 0.05, "φs = {phi}");
}

/// Main text, Figure 1C: "When the membrane contains 30% DPPC, φs reaches only ~14% at full cooling to room
/// temperature" (22 °C). Tolerance ± 0.03.
#[test]
fn room_temperature_30wt_gives_phi_0p14() {
    let m = Membrane::from_wt_percent(30.0).unwrap();
    let phi = m.solid_area_fraction(22.0).unwrap();
    assert!((phi - 0.14).abs() <= 0.03, "φs = {phi}");
}

/// The compositions of Figure 1B enter the two-phase region in the order 70 > 50 > 30 wt%, at the table's
/// liquidus temperatures.
#[test]
fn liquidus_entry_order_follows_composition() {
    let t: Vec<f64> = [30.0, 50.0, 70.0]
        .iter()
        .map(|&w| {
            Membrane::from_wt_percent(w)
                .unwrap()
                .liquidus_temperature_c()
        })
        .collect();
    assert!(t[0] < t[1] && t[1] < t[2], "{t:?}");
    assert!(
        (t[2] - 39.4).abs() < 0.05 && (t[0] - 29.6).abs() < 0.05,
        "{t:?}"
    );
}

/// The paper's sixth-order polynomial (SI section 2) is not monotone on the shipped data: the crate reports the
/// non-monotone / negative range and refuses to evaluate there.
#[test]
fn paper_polynomial_reports_non_monotone_range_and_refuses_it() {
    let p = PaperPolynomial::fit(&LiquidusTable::embedded()).unwrap();
    let d = p.diagnostics();
    assert!(!d.is_valid_on_whole_data_range());
    assert!(!d.out_of_unit_ranges_c.is_empty(), "{d:?}");
    let (lo, hi) = d.valid_range_c;
    assert!(lo > 16.9 && hi <= 40.9, "{lo}..{hi}");
    let e = p.fluid_mole_fraction(19.5).unwrap_err().to_string();
    assert!(e.contains("19.5") && e.contains("valid from"), "{e}");
    // A membrane on the polynomial still works inside the valid range: the SI example.
    let m = Membrane::try_new(0.517, std::sync::Arc::new(p), Default::default()).unwrap();
    let x = m.fluid_mole_fraction(34.0).unwrap();
    assert!((x - 0.432).abs() < 0.01, "{x}");
}

/// Composition outside (0, y_A) is an error naming the field and the range.
#[test]
fn composition_at_or_above_solidus_is_rejected() {
    for z in [0.95, 0.97, 0.0, -0.1, f64::NAN] {
        let e = Membrane::from_mole_fraction(z).unwrap_err().to_string();
        assert!(
            e.contains("dppc_mole_fraction") && e.contains("0.95"),
            "{e}"
        );
    }
    // 97 wt% is above the solidus in mole fraction too.
    assert!(wt_percent_to_mole_fraction(97.0).unwrap() > 0.95);
    assert!(Membrane::from_wt_percent(97.0).is_err());
}

/// Below the liquidus data the default model is not extrapolated.
#[test]
fn below_the_data_is_an_error_not_a_negative_fraction() {
    let m = Membrane::from_wt_percent(30.0).unwrap();
    let e = m.solid_area_fraction(10.0).unwrap_err().to_string();
    assert!(e.contains("10") && e.contains("16.9"), "{e}");
    // Far above the liquidus everything is fluid, whatever the model's range.
    assert_eq!(m.solid_area_fraction(55.0).unwrap(), 0.0);
}
