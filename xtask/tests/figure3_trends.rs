//! Figure 3's trends on a coarse grid, through the user's path (`cargo xtask scene scenes/figure3-trends.toml`).
//! The paper (Figure 3 and its discussion): "increasing protruding contours of
//! solid domains shapes reduces bending costs relative to those of more compact shapes" (E falls with α at every
//! v̄), "bending energy costs are smaller in vesicles whose solid domains comprise a smaller fraction" (E rises with
//! φs), and "for smaller solid domains ... the points at which elastic energy is minimal and where it diverges shift
//! to higher inflations" (the rise toward v̄ = 1 is steeper for the larger φs).

mod common;

use common::*;

use std::{collections::BTreeMap, path::PathBuf, process::Command};

/// (α, φs, v̄) bit patterns -> E/(8πB).
type Energies = BTreeMap<(u64, u64, u64), f64>;

fn run_scene() -> Energies {
    let dir = std::env::temp_dir().join(format!("xtask-figure3-trends-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/figure3-trends.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .current_dir(&dir)
        .arg("scene")
        .arg(&scene)
        .arg("--json")
        .output()
        .unwrap();
    assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut e = Energies::new();
    for p in v["sweep"]["points"].as_array().unwrap() {
        assert_eq!(
            p["status"], "done",
            "every point of the coarse grid converges: {p}"
        );
        let f = |k: &str| p[k].as_f64().unwrap();
        let energy = f("energy_over_8pi_b");
        assert!(energy.is_finite() && energy > 0.9 && energy < 2.0, "{p}");
        e.insert(
            (
                f("alpha").to_bits(),
                f("solid_area_fraction").to_bits(),
                f("reduced_volume").to_bits(),
            ),
            energy,
        );
    }
    let _ = std::fs::remove_dir_all(dir);
    e
}

const ALPHAS: [f64; 2] = [1.0, 2.1];
const PHIS: [f64; 2] = [0.02, 0.08];
const VS: [f64; 3] = [0.985, 0.99, 0.995];

#[test]
fn figure_3_trends_hold_on_a_coarse_grid() {
    let e = run_scene();
    assert_eq!(e.len(), ALPHAS.len() * PHIS.len() * VS.len());
    let at = |a: f64, phi: f64, v: f64| e[&(a.to_bits(), phi.to_bits(), v.to_bits())];
    for &phi in &PHIS {
        for &v in &VS {
            // The flower's energy is below the circle's at every v̄.
            assert!(
                at(2.1, phi, v) < at(1.0, phi, v),
                "E falls with α at φs {phi}, v̄ {v}: {} vs {}",
                at(2.1, phi, v),
                at(1.0, phi, v)
            );
        }
    }
    for &a in &ALPHAS {
        for &v in &VS {
            assert!(
                at(a, 0.08, v) > at(a, 0.02, v),
                "E rises with φs at α {a}, v̄ {v}"
            );
        }
    }
    // The slope dE/dv̄ over the last interval (0.99 -> 0.995) is larger for the larger solid: its rise toward
    // v̄ = 1 sets in earlier; the smaller solid's sits closer to 1.
    for &a in &ALPHAS {
        let slope = |phi: f64| (at(a, phi, 0.995) - at(a, phi, 0.99)) / 0.005;
        assert!(
            slope(0.08) > slope(0.02),
            "α {a}: top slope φs 0.08 = {} vs φs 0.02 = {}",
            slope(0.08),
            slope(0.02)
        );
    }
    // The compact shape's rise is steep: over the last interval its energy climbs faster than over the first.
    let c = |v: f64| at(1.0, 0.08, v);
    assert!(
        (c(0.995) - c(0.99)) / 0.005 > (c(0.99) - c(0.985)) / 0.005,
        "steepening toward v̄ = 1 for α = 1, φs = 0.08"
    );
}
