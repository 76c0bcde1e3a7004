//! Writes the tables that the Python peer (`tension/peer/solve_ivp.py`) integrates eq 5 from:
//! the problem constants and segment times (`problem.json`), φs(T) and dφs/dT on a dense grid of
//! every smooth piece (`phi.csv`) and the reference τ at the output rows (`reference_D*.csv`,
//! convolution solver at rtol 1e-13), for 70 wt% DPPC, 0.3 °C/min from 40 to 22 °C and
//! D = 30 µm and 1 µm (the cases of `benches/peers.rs`).
//!
//! `cargo run --release -p tension --example peer_tables -- tension/peer/data`

use std::fmt::Write as _;
use std::path::PathBuf;
use tension::{
    solve_convolution, CoolingProgram, Membrane, ModelOptions, PhysicalProperties, SolidFraction,
    SolverOptions, TensionProblem,
};

/// Grid spacing of the φs table (K): cubic Hermite interpolation of φs then has a derivative
/// error far below the tolerances compared.
const GRID_STEP_K: f64 = 0.002;
/// History rows (every 1 K of the ramp, plus the liquidus entry), as in the bench.
const OUTPUT_POINTS: usize = 19;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "tension/peer/data".into()),
    );
    std::fs::create_dir_all(&dir)?;
    let props = PhysicalProperties::default();
    let membrane = Membrane::from_wt_percent(70.0)?;
    let cooling = CoolingProgram::linear_ramp(40.0, 22.0, 0.3)?;

    // φs and dφs/dT on each smooth piece between breakpoints, from the liquidus down to 22 °C;
    // a piece's end points are evaluated just inside it (one-sided values at the kinks)
    let t_liq = membrane.liquidus_temperature_c();
    let mut edges = membrane.breakpoints_c();
    edges.retain(|&b| b > 22.0);
    edges.push(22.0);
    let mut phi = String::from("piece,temperature_c,phi,dphi_dt_per_c\n");
    for (piece, w) in edges.windows(2).enumerate() {
        let (hi, lo) = (w[0], w[1]);
        let n = ((hi - lo) / GRID_STEP_K).ceil().max(2.0) as usize;
        for i in 0..=n {
            let t = hi - (hi - lo) * i as f64 / n as f64;
            let inside = t.clamp(lo + 1e-12, hi - 1e-12);
            let p = membrane.solid_area_fraction(t)?;
            let d = membrane.d_solid_area_fraction_dt(inside)?;
            writeln!(phi, "{piece},{t:.17e},{p:.17e},{d:.17e}")?;
        }
    }
    std::fs::write(dir.join("phi.csv"), phi)?;

    let mut cases = Vec::new();
    for d in [30.0, 1.0] {
        let p = TensionProblem::new(
            std::sync::Arc::new(membrane.clone()),
            d,
            cooling.clone(),
            props,
            ModelOptions::default(),
        )?;
        let opts = SolverOptions {
            output_points: OUTPUT_POINTS,
            ..SolverOptions::with_rtol(1e-13)
        };
        let sol = solve_convolution(&p, &opts)?;
        let mut csv = String::from("time_s,temperature_c,tension_mn_per_m\n");
        for r in &sol.history {
            writeln!(
                csv,
                "{:.17e},{:.17e},{:.17e}",
                r.time_s, r.temperature_c, r.tension_mn_per_m
            )?;
        }
        let file = format!("reference_D{d}.csv");
        std::fs::write(dir.join(&file), csv)?;
        cases.push(serde_json::json!({
            "diameter_um": d,
            "k_double_prime_per_s": p.k_double_prime_per_s(),
            "segment_times_s": p.segment_times_s(),
            "reference": file,
        }));
    }
    let meta = serde_json::json!({
        "dppc_wt_percent": 70.0,
        "start_c": 40.0,
        "end_c": 22.0,
        "rate_c_per_s": -0.3 / 60.0,
        "liquidus_c": t_liq,
        "kappa_fluid_per_c": props.thermal_expansivity_fluid_per_c,
        "kappa_solid_per_c": props.thermal_expansivity_solid_per_c,
        "area_change_fluid_to_solid": props.area_change_fluid_to_solid,
        "area_modulus_mn_per_m": props.area_modulus_mn_per_m,
        "cases": cases,
    });
    std::fs::write(
        dir.join("problem.json"),
        serde_json::to_string_pretty(&meta)?,
    )?;
    println!("wrote {}", dir.display());
    Ok(())
}
