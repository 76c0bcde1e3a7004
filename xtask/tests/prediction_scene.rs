//! The `[prediction]` scene: which shape a vesicle's crystal takes at its membrane tension. Bad input is refused
//! naming the key; the reported free energy is the elastic energy plus the tension's work on the excess area of the
//! held volume; the result does not depend on the start state of the tension continuation.

mod common;

use common::*;

use std::process::{Command, Output};

fn run_text(name: &str, text: &str) -> Output {
    let dir = std::env::temp_dir().join(format!("xtask-prediction-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("scene")
        .arg(&path)
        .arg("--json")
        .output()
        .unwrap()
}

fn assert_bad(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(out.stdout.is_empty(), "no partial output on stdout");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
}

const TENSION: &str = "[vesicle]\ndiameter_um = 30.0\n[prediction]\ntension_mn_per_m = 0.001\n";
const COOLING: &str =
    "[membrane]\ndppc_wt_percent = 30.0\n[vesicle]\ndiameter_um = 30.0\n[cooling]\n\
                       rate_c_per_min = 3.0\n[tension]\nrtol = 1e-6\n[prediction]\n";

#[test]
fn bad_prediction_input_names_the_key_and_the_range() {
    let cases: &[(&str, &[&str])] = &[
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nalphas = [1.0]\n"),
            &["prediction.alphas", "at least two"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nalphas = [1.4, 1.0]\n"),
            &["prediction.alphas[1]", "increasing"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nalphas = [1.0, 9.0]\n"),
            &["prediction.alphas[1]", "[1, 4]"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.5]\n"),
            &["prediction.solid_area_fractions[0]", "(0, 0.3]"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = []\n"),
            &["prediction.solid_area_fractions", "at least one"],
        ),
        (TENSION, &["prediction.solid_area_fractions", "missing"]),
        (
            &format!("{TENSION}temperatures_c = [25.0]\n"),
            &["prediction.temperatures_c", "cooling program"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nfacets = 10\n"),
            &["prediction.facets", "[300, 100000]"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nfacets = 800\ncoarse_facets = 800\n"),
            &["prediction.coarse_facets", "[200, 800)"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nbending_kt = -1.0\n"),
            &["prediction.bending_kt"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nstart_reduced_volume = 1.0\n"),
            &["prediction.start_reduced_volume", "[0.9, 0.999]"],
        ),
        (
            "[vesicle]\ndiameter_um = 30.0\n[prediction]\ntension_mn_per_m = -1.0\nsolid_area_fractions = [0.08]\n",
            &["prediction.tension_mn_per_m", "[0, 100]"],
        ),
        (
            "[prediction]\ntension_mn_per_m = 1.0\nsolid_area_fractions = [0.08]\n",
            &["vesicle.diameter_um", "missing"],
        ),
        (
            "[vesicle]\ndiameter_um = 30.0\n[prediction]\nsolid_area_fractions = [0.08]\n",
            &["prediction", "needs a tension"],
        ),
        (
            &format!("{COOLING}tension_mn_per_m = 1.0\nsolid_area_fractions = [0.08]\n"),
            &["prediction.tension_mn_per_m", "remove it"],
        ),
        (
            &format!("{COOLING}solid_area_fractions = [0.08]\ntemperatures_c = [25.0]\n"),
            &["prediction.temperatures_c", "exactly one"],
        ),
        // 30 wt% enters the two-phase region at 29.6 °C: a warmer decision point is never reached.
        (
            &format!("{COOLING}temperatures_c = [35.0]\n"),
            &["prediction.temperatures_c[0]", "never reached", "liquidus entry"],
        ),
        (
            &format!("{COOLING}solid_area_fractions = [0.3]\n"),
            &["prediction.solid_area_fractions[0]", "never reached"],
        ),
        (
            &format!("{TENSION}solid_area_fractions = [0.08]\nunknown_key = 1\n"),
            &["unknown_key"],
        ),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        assert_bad(&run_text(&format!("bad-{i}.toml"), text), needles);
    }
}

fn prediction(start_reduced_volume: f64) -> serde_json::Value {
    let text = format!(
        "{TENSION}solid_area_fractions = [0.08]\nalphas = [1.0, 1.4]\nfacets = 400\ncoarse_facets = 200\n\
         thickness_over_radius = 1e-2\nstart_reduced_volume = {start_reduced_volume}\n"
    );
    let out = run_text(&format!("v0-{start_reduced_volume}.toml"), &text);
    let stderr = assert_success(&out);
    assert!(
        stderr.contains("[prediction] 1/4"),
        "progress on stderr: {stderr}"
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    json["prediction"]["points"][0].clone()
}

/// G/8πB = e + (τ̃/2)(A/A_V − 1), and for a closed surface of volume V, A/A_V = v̄^{-2/3} exactly: the held volume
/// is the one the tension was converted for. Relaxing from another start state (another reference sphere, so
/// another reduced tension, solid fraction and t/R handed to the minimiser) reaches the same states.
#[test]
fn free_energy_is_consistent_and_independent_of_the_start_state() {
    let a = prediction(0.995);
    let b = prediction(0.95);
    let tau = a["reduced_tension"].as_f64().unwrap();
    // τ(D/2)²/B for τ = 10⁻³ mN/m, D = 30 µm, B = 25 k_BT at 25 °C.
    let expected = 1e-6 * 15e-6f64.powi(2) / (25.0 * 1.380_649e-23 * 298.15);
    assert!(
        (tau - expected).abs() < 1e-9 * expected,
        "{tau} vs {expected}"
    );
    for p in [&a, &b] {
        assert!(p["not_computed"].is_null(), "{p}");
        for s in p["shapes"].as_array().unwrap() {
            let f = |k: &str| s[k].as_f64().unwrap();
            let work = 0.5 * tau * (f("reduced_volume").powf(-2.0 / 3.0) - 1.0);
            let g = f("free_energy_over_8pi_b");
            assert!(
                (g - f("elastic_energy_over_8pi_b") - work).abs() < 1e-6 * g.abs(),
                "{s}"
            );
            assert!(f("free_energy_error_estimate") >= 0.0);
        }
    }
    for (sa, sb) in a["shapes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["shapes"].as_array().unwrap())
    {
        let f = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
        let gap = (f(sa, "free_energy_over_8pi_b") - f(sb, "free_energy_over_8pi_b")).abs();
        let bound = f(sa, "free_energy_error_estimate") + f(sb, "free_energy_error_estimate");
        assert!(
            gap <= bound,
            "α = {}: G differs by {gap} > {bound}",
            sa["alpha"]
        );
        let dv = (f(sa, "reduced_volume") - f(sb, "reduced_volume")).abs();
        assert!(dv < 1e-3, "α = {}: v̄ differs by {dv}", sa["alpha"]);
        // The same physical vesicle (φs of the held volume's sphere, t/R of its radius): the same elastic energy.
        // Converted, the two agree to 10⁻⁶ (α = 1) and 3·10⁻⁴ (α = 1.4, whose two meshes differ by 36 facets);
        // handing φs and t/R to the minimiser unconverted makes them differ by 3·10⁻³ and 6·10⁻³.
        let (ea, eb) = (
            f(sa, "elastic_energy_over_8pi_b"),
            f(sb, "elastic_energy_over_8pi_b"),
        );
        assert!(
            (ea - eb).abs() < 1.5e-3 * ea,
            "α = {}: e = {ea} vs {eb}",
            sa["alpha"]
        );
    }
    assert!(a["preferred_alpha"].is_number() && a["distinguishable"].is_boolean());
}

const VESICLE: &str =
    "[domain]\nalpha = 1.0\nsolid_area_fraction = 0.08\n[mesh]\nfacets = 500\n[elasticity]\nthickness_over_radius = 1e-2\n";

fn vesicle_json(name: &str, text: &str) -> serde_json::Value {
    let out = run_text(name, text);
    assert_success(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    json["vesicle"].clone()
}

#[test]
fn a_vesicle_scene_holds_exactly_one_of_volume_and_tension() {
    let cases: &[(String, &[&str])] = &[
        (
            format!("{VESICLE}[vesicle]\nreduced_volume = 0.99\nreduced_tension = 100.0\n"),
            &["vesicle.reduced_tension", "exactly one"],
        ),
        (
            format!("{VESICLE}[vesicle]\ntension_mn_per_m = 0.1\n"),
            &["vesicle.diameter_um", "missing"],
        ),
        (
            format!("{VESICLE}bending_kt = 20.0\n[vesicle]\nreduced_volume = 0.99\n"),
            &["elasticity.bending_kt", "remove it"],
        ),
        (
            format!("{VESICLE}[vesicle]\nreduced_tension = -1.0\n"),
            &["vesicle.reduced_tension", "[0, 100000000]"],
        ),
        (
            "[domain]\nsolid_area_fraction = 0.0\n[vesicle]\nreduced_tension = 10.0\n".to_string(),
            &["domain.solid_area_fraction", "composite"],
        ),
        (
            format!(
                "{}refinements = [2.0]\n[vesicle]\nreduced_tension = 10.0\n",
                VESICLE.replace("[elasticity]\nthickness_over_radius = 1e-2\n", "")
            ),
            &["mesh.refinements", "tension ensemble"],
        ),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        assert_bad(&run_text(&format!("held-{i}.toml"), text), needles);
    }
}

/// The tension ensemble and the v̄ ensemble are Legendre partners: the v̄ ensemble at the v̄ the held tension reached
/// (on the same physical vesicle: the tension run's solid fraction and t/R of its reached area) reports that
/// tension back from its fluid-area multiplier, and the same elastic energy. The tension run holds the volume of
/// v̄₀ = 0.995 at the reference area A₀, so its area is A = A₀ (v̄₀/v̄)^{2/3} and τR²/B in the area's radius is
/// τ̃ A/A₀. Unconverted (φs and t/R as given), the partner's tension is 30 % off.
#[test]
fn tension_and_volume_ensembles_are_legendre_partners_in_a_scene() {
    let held = vesicle_json(
        "held-tension.toml",
        &format!("{VESICLE}[vesicle]\nreduced_tension = 1000.0\n"),
    );
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    let v = f(&held, "reduced_volume");
    assert_eq!(f(&held, "reduced_tension"), 1000.0);
    let g = f(&held, "grand_energy_over_8pi_b");
    let a = (0.995 / v).powf(2.0 / 3.0);
    assert!(
        (g - f(&held, "energy_over_8pi_b") - 500.0 * a).abs() < 1e-9 * g,
        "{held}"
    );
    let partner = vesicle_json(
        "partner.toml",
        &format!(
            "[domain]\nalpha = 1.0\nsolid_area_fraction = {}\n[mesh]\nfacets = 500\n[elasticity]\n\
             thickness_over_radius = {}\n[vesicle]\nreduced_volume = {v}\n",
            0.08 / a,
            1e-2 / a.sqrt()
        ),
    );
    let tau = f(&partner, "reduced_tension");
    assert!(
        (tau - 1000.0 * a).abs() < 0.05 * 1000.0,
        "τR²/B {tau} vs {}",
        1000.0 * a
    );
    let (e1, e2) = (
        f(&held, "energy_over_8pi_b"),
        f(&partner, "energy_over_8pi_b"),
    );
    assert!((e1 - e2).abs() < 1e-3 * e1, "E/8πB {e1} vs {e2}");
    assert!(partner["grand_energy_over_8pi_b"].is_null());
}
