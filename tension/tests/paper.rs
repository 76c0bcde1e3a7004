//! Numbers and facts the paper states, on the `phase` crate's DOPC/DPPC membranes.

use std::sync::Arc;
use tension::products::*;
use tension::*;

fn curves() -> Vec<Figure5Curve> {
    figure_5(Method::Convolution, &SolverOptions::with_rtol(1e-10)).unwrap()
}

fn curve(all: &[Figure5Curve], d: f64, wt: Option<f64>) -> &Figure5Curve {
    all.iter()
        .find(|c| c.diameter_um == d && c.dppc_wt_percent == wt)
        .unwrap()
}

/// Figure 5: at fixed D every composition follows the thermal-only curve until it enters the
/// two-phase region (eq 5 with φs = 0 before the entry).
#[test]
fn figure5_compositions_share_one_curve_before_entry() {
    let all = curves();
    for d in FIGURE5_DIAMETERS_UM {
        let thermal = &curve(&all, d, None).summary.history;
        for wt in PAPER_COMPOSITIONS_WT {
            let c = &curve(&all, d, Some(wt)).summary;
            let t_liq = c.liquidus_entry_temperature_c;
            let mut compared = 0;
            for a in &c.history {
                let Some(b) = thermal.iter().find(|b| b.time_s == a.time_s) else {
                    continue;
                };
                if a.temperature_c > t_liq {
                    let rel = (a.tension_mn_per_m - b.tension_mn_per_m).abs()
                        / b.tension_mn_per_m.max(1e-300);
                    assert!(rel < 1e-9, "D {d} wt {wt} T {}: {rel:e}", a.temperature_c);
                    compared += 1;
                }
            }
            assert!(compared > 0);
        }
    }
}

/// Figure 5: the 70 wt% curve rises sharply on entry (eq 1C: −ΔA dφs/dT dominates κ'), the
/// 30 wt% curve gradually: compare the tension gained over the first 1 K inside.
#[test]
fn figure5_70wt_rises_sharply_on_entry() {
    let all = curves();
    for d in FIGURE5_DIAMETERS_UM {
        let gain = |wt: f64| {
            let s = &curve(&all, d, Some(wt)).summary;
            let t_liq = s.liquidus_entry_temperature_c;
            let at = |dt: f64| {
                s.history
                    .iter()
                    .min_by(|a, b| {
                        (a.temperature_c - (t_liq - dt))
                            .abs()
                            .total_cmp(&(b.temperature_c - (t_liq - dt)).abs())
                    })
                    .unwrap()
                    .tension_mn_per_m
            };
            at(1.0) - at(0.0)
        };
        let (g70, g30) = (gain(70.0), gain(30.0));
        assert!(g70 > 3.0 * g30, "D {d}: {g70} vs {g30}");
    }
}

/// Figure 5: at entry the 30 wt% tension exceeds the 70 wt% tension for D = 30 and 50 µm (longer
/// thermal preconditioning before the 30 wt% membrane reaches its liquidus).
#[test]
fn figure5_30wt_entry_tension_exceeds_70wt() {
    let all = curves();
    for d in [30.0, 50.0] {
        let e30 = curve(&all, d, Some(30.0))
            .summary
            .tension_at_entry_mn_per_m
            .unwrap();
        let e70 = curve(&all, d, Some(70.0))
            .summary
            .tension_at_entry_mn_per_m
            .unwrap();
        assert!(e30 > e70, "D {d}: {e30} vs {e70}");
    }
}

/// Figure 5: tension grows with vesicle size (k'' ∝ 1/D², eq 6), for every composition and for the
/// thermal-only curve.
#[test]
fn figure5_tension_grows_with_diameter() {
    let all = curves();
    for wt in [Some(30.0), Some(50.0), Some(70.0), None] {
        let m: Vec<f64> = FIGURE5_DIAMETERS_UM
            .iter()
            .map(|&d| curve(&all, d, wt).summary.max_tension_mn_per_m)
            .collect();
        assert!(m[0] < m[1] && m[1] < m[2], "{wt:?}: {m:?}");
    }
}

/// Eq 7 "in agreement with Figure 5B": for 30 µm at 0.3 °C/min the 70 wt% peak lies 3-4 K below
/// the liquidus entry, and eq 7 itself gives 3-4 K.
#[test]
fn figure5b_peak_depth_matches_eq7() {
    let all = curves();
    let s = &curve(&all, 30.0, Some(70.0)).summary;
    assert!(s.delta_t_max_eq7_k > 3.0 && s.delta_t_max_eq7_k < 4.0);
    let depth = s.liquidus_entry_temperature_c - s.peak_temperature_c.unwrap();
    assert!(depth > 3.0 && depth < 4.0, "{depth}");
}

/// Eq 9 for 30 µm: tens of mN/m at 70 wt% and a few mN/m at 30 wt% (paper: 34 and 2.9 with its own
/// liquidus slope). Ours: S_liq ≈ 10.2 K (70 wt%) and 44.1 K (30 wt%) give ≈ 35.8 and 3.46 mN/m.
/// Eq 9 overestimates the solution of eq 5 at 70 wt% (its linearisation), as the paper notes.
#[test]
fn eq9_tau_max_for_30um() {
    let all = curves();
    let s70 = &curve(&all, 30.0, Some(70.0)).summary;
    let s30 = &curve(&all, 30.0, Some(30.0)).summary;
    let t70 = s70.tau_max_eq9_mn_per_m.unwrap();
    let t30 = s30.tau_max_eq9_mn_per_m.unwrap();
    assert!(
        (t70 - 35.8).abs() < 0.5 && (10.0..100.0).contains(&t70),
        "{t70}"
    );
    assert!(
        (t30 - 3.46).abs() < 0.1 && (1.0..10.0).contains(&t30),
        "{t30}"
    );
    assert!(t70 > s70.peak_tension_mn_per_m.unwrap());
    let slope70 = Membrane::from_wt_percent(70.0)
        .unwrap()
        .liquidus_slope_k()
        .unwrap();
    assert!((slope70 - 10.2).abs() < 0.1, "{slope70}");
}

/// Figure 1C / SI section 2: A_eq(34 °C) ≈ 0.95 at 50 wt%; the quadrature of eq 1B equals the
/// closed form when κ_F = κ_S.
#[test]
fn figure1c_closed_form_and_quadrature_agree() {
    let f = figure_1c(&PhysicalProperties::default(), 0.5).unwrap();
    for c in &f {
        for r in &c.rows {
            assert!((r.equilibrium_area - r.equilibrium_area_quadrature).abs() < 1e-14);
        }
    }
    let c50 = f.iter().find(|c| c.dppc_wt_percent == 50.0).unwrap();
    let r34 = c50.rows.iter().find(|r| r.temperature_c == 34.0).unwrap();
    assert!((r34.equilibrium_area - 0.95).abs() < 0.005);
    assert!((r34.solid_area_fraction - 0.12).abs() < 0.01);
}

/// eq 1B for κ_F ≠ κ_S: the quadrature-based ln A_eq has derivative κ'(T) (eq 1C), checked by
/// central differences away from breakpoints.
#[test]
fn unequal_kappa_equilibrium_area_satisfies_eq1b() {
    let props = PhysicalProperties {
        thermal_expansivity_solid_per_c: 0.001,
        ..Default::default()
    };
    let m: Arc<dyn SolidFraction> = Arc::new(Membrane::from_wt_percent(70.0).unwrap());
    let a = EquilibriumArea::new(m, props, 40.0).unwrap();
    for t in [39.8, 37.0, 34.9, 31.0, 25.0, 22.5] {
        let h = 1e-4;
        let fd = (a.ln_area(t + h).unwrap() - a.ln_area(t - h).unwrap()) / (2.0 * h);
        let k = a.effective_expansivity_per_c(t).unwrap();
        assert!((fd - k).abs() < 1e-6 * k.abs(), "{t}: {fd} vs {k}");
    }
}

/// Figure 2 (lower panels): on the (D, φs) grid, τ grows with D at fixed φs, and the first column
/// (φs = 0) is the tension at entry.
#[test]
fn figure2_grid_tension_grows_with_diameter() {
    let g = figure_2_grid(0.05, &SolverOptions::with_rtol(1e-8)).unwrap();
    assert_eq!(g.len(), 3);
    for grid in &g {
        assert_eq!(grid.diameters_um.len(), 12);
        for j in 0..grid.solid_area_fractions.len() {
            let col: Vec<f64> = grid
                .tension_mn_per_m
                .iter()
                .map(|r| r[j].unwrap())
                .collect();
            assert!(
                col.windows(2).all(|w| w[1] > w[0]),
                "{} φ {j}",
                grid.dppc_wt_percent
            );
        }
    }
    // τ at φs = 0 and D = 30 µm is the tension at entry of the Figure 5 curve
    let all = curves();
    for grid in &g {
        let e = curve(&all, 30.0, Some(grid.dppc_wt_percent))
            .summary
            .tension_at_entry_mn_per_m
            .unwrap();
        let v = grid.tension_mn_per_m[5][0].unwrap();
        assert!((v - e).abs() < 1e-6 * e, "{v} vs {e}");
    }
}

/// The summary serialises with the scene's JSON field names.
#[test]
fn summary_json_has_scene_field_names() {
    let all = curves();
    let v = serde_json::to_value(&curve(&all, 30.0, Some(70.0)).summary).unwrap();
    for key in [
        "k_double_prime_per_s",
        "liquidus_entry_temperature_c",
        "tension_at_entry_mn_per_m",
        "peak_tension_mn_per_m",
        "peak_temperature_c",
        "final_tension_mn_per_m",
        "max_tension_mn_per_m",
        "delta_t_max_eq7_k",
        "tau_max_eq9_mn_per_m",
        "steps",
        "rhs_evaluations",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    let row = &v["history"][0];
    for key in [
        "time_s",
        "temperature_c",
        "solid_area_fraction",
        "tension_mn_per_m",
    ] {
        assert!(row.get(key).is_some(), "{key}");
    }
    // D = 50 µm, 30 wt%: τ still rising at 22 °C → no interior peak, null
    let s = &curve(&all, 50.0, Some(30.0)).summary;
    assert!(s.peak_temperature_c.is_none());
}
