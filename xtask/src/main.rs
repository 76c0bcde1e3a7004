//! Project tasks. Run as `cargo xtask <command>`:
//!
//! - `scene FILE.toml [--json]`: run a scene (see the README for the schema).
//! - `reproduce-figures [--out DIR] [--only fig1c,...] [--full] [--retry-failed]`: the paper's figures, their data
//!   and REPORT.md.
//! - `work-precision [--out DIR]`: error against run time of the tension solvers (markdown, CSV, plot).
//! - `compare-evolver [--out DIR]`: our energies and gradients next to Surface Evolver's on identical meshes.
//! - `compare-minimizer [--out DIR] [--points quick|paper|smoke|converged] [--cross-start]`: our minimiser and Surface
//!   Evolver's relaxation side by side (`--cross-start`: each restarted from the other's final state).

use std::path::PathBuf;

use xtask::{error::XtaskError, evolver_relax, figures, peers, scene};

const USAGE: &str = "usage:
  cargo xtask scene FILE.toml [--json] [--mesh-out FILE.vtk|FILE.vtu|FILE.ply]
  cargo xtask reproduce-figures [--out DIR] [--only fig1c,...] [--full] [--retry-failed]
  cargo xtask work-precision [--out DIR]
  cargo xtask compare-evolver [--out DIR]
  cargo xtask compare-minimizer [--out DIR] [--points quick|paper|smoke|converged] [--cross-start]";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Err(e) = run(&args) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}

fn run(args: &[String]) -> Result<(), XtaskError> {
    let (cmd, rest) = args
        .split_first()
        .ok_or_else(|| XtaskError::Usage(format!("no command given\n{USAGE}")))?;
    if rest.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return Ok(());
    }
    match cmd.as_str() {
        "scene" => run_scene(rest),
        "reproduce-figures" => figures::reproduce(&figures::Options::parse(rest)?),
        "work-precision" => peers::work_precision(&peers::out_dir(rest)?),
        "compare-evolver" => peers::compare_evolver(&peers::out_dir(rest)?),
        "compare-minimizer" => evolver_relax::compare_minimizer(rest),
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            Ok(())
        }
        other => Err(XtaskError::Usage(format!(
            "unknown command `{other}`\n{USAGE}"
        ))),
    }
}

fn run_scene(args: &[String]) -> Result<(), XtaskError> {
    let mut file = None;
    let mut json = false;
    let mut mesh_out: Option<PathBuf> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => json = true,
            "--mesh-out" => {
                mesh_out = Some(PathBuf::from(it.next().ok_or_else(|| {
                    XtaskError::Usage(format!("`--mesh-out` needs a file name\n{USAGE}"))
                })?))
            }
            s if s.starts_with("--") => {
                return Err(XtaskError::Usage(format!(
                    "unknown option `{s}` for `scene`\n{USAGE}"
                )))
            }
            s => {
                if file.replace(PathBuf::from(s)).is_some() {
                    return Err(XtaskError::Usage(format!(
                        "`scene` takes one file\n{USAGE}"
                    )));
                }
            }
        }
    }
    let file =
        file.ok_or_else(|| XtaskError::Usage(format!("`scene` needs a FILE.toml\n{USAGE}")))?;
    let loaded = scene::load(&file)?;
    let out = scene::run_with(&loaded, mesh_out.as_deref())?;
    if json {
        let text = serde_json::to_string(&out).map_err(|e| XtaskError::Io {
            path: "stdout".into(),
            message: format!("cannot serialise the output: {e}"),
        })?;
        println!("{text}");
    } else {
        print!("{}", scene::summary(&out));
    }
    Ok(())
}
