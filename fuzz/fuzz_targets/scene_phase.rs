//! Fuzz target for the validation behind the scene parser: scenes that ask only for the `[membrane]` and
//! `[phase]` stages (the cheap ones) go through `xtask::scene::run_with`, which checks every value against its
//! valid range, builds the membrane (liquidus model, lever rule) and evaluates φs, dφs/dT, x_A and A_eq at the
//! given temperatures (eqs 1B and S1). Any scene must give either finite results or a typed error; it must never
//! panic. Scenes with a tension, vesicle or sweep stage are skipped (they run solvers for seconds). See
//! `fuzz/README.md`.
#![no_main]

use std::path::{Component, Path, PathBuf};

use libfuzzer_sys::fuzz_target;
use xtask::scene;

/// Relative `liquidus_csv` paths resolve against the repository's `scenes/` (so `data/example-liquidus.csv`
/// exercises the table-backed liquidus models).
const SCENES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes");

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(loaded) = scene::parse(text, "fuzz.toml", PathBuf::from(SCENES)) else {
        return;
    };
    let sc = &loaded.scene;
    let only_phase = sc.cooling.is_none()
        && sc.tension.is_none()
        && sc.domain.is_none()
        && sc.mesh.is_none()
        && sc.elasticity.is_none()
        && sc.sweep.is_none()
        && sc
            .vesicle
            .as_ref()
            .is_none_or(|v| v.reduced_volume.is_none());
    // Stay inside `scenes/`: no absolute paths, no `..`.
    let hermetic = sc.membrane.liquidus_csv.as_deref().is_none_or(|p| {
        Path::new(p)
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
    });
    if !(only_phase && hermetic) {
        return;
    }
    let Ok(out) = scene::run_with(&loaded, None) else {
        return;
    };
    assert!(out.tension.is_none() && out.vesicle.is_none() && out.sweep.is_none());
    if let Some(p) = out.phase {
        let scalars = [
            p.dppc_mole_fraction,
            p.liquidus_temperature_c,
            p.liquidus_slope_k,
        ];
        assert!(scalars.iter().all(|v| v.is_finite()), "{p:?} for {text:?}");
        for q in &p.points {
            let values = [
                q.temperature_c,
                q.fluid_mole_fraction,
                q.solid_area_fraction,
                q.d_solid_area_fraction_dt,
                q.equilibrium_area,
            ];
            assert!(values.iter().all(|v| v.is_finite()), "{q:?} for {text:?}");
            assert!(
                (0.0..=1.0).contains(&q.solid_area_fraction),
                "φs = {} outside [0, 1] for {text:?}",
                q.solid_area_fraction
            );
            assert!(q.equilibrium_area > 0.0, "{q:?} for {text:?}");
        }
    }
});
