//! The command line of the project's tasks (`xtask`, also run as `cargo xtask ...` inside the repository, or
//! installed with `cargo install --path xtask`). See `docs/cli.md` and `xtask --help`; every subcommand has its own
//! `--help`.
//!
//! Exit codes: 0 on success (also when the reader of standard output stops early, as `| head` does), 2 for a usage
//! error or bad input (scene, liquidus file, an output file we will not touch), 1 for a failure while computing or
//! writing (a full disk included).

use std::{
    io::Write,
    path::{Path, PathBuf},
};

use clap::{Args, Parser, Subcommand};

use xtask::{error::XtaskError, evolver_relax, figures, peers, scene, shard};

/// Sculpting 2D crystals via membrane contractions: scenes, the paper's figures and comparisons.
#[derive(Debug, Parser)]
#[command(name = "xtask", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scene file (TOML; see docs/cli.md and the README for the schema).
    Scene(SceneArgs),
    /// The paper's figures, their data and REPORT.md.
    ReproduceFigures(ReproduceArgs),
    /// Error against run time of the tension solvers and of the minimiser (markdown, CSV, plot).
    WorkPrecision(WorkPrecisionArgs),
    /// Our energies and gradients next to Surface Evolver's on identical meshes.
    CompareEvolver(OutArgs),
    /// Our minimiser and Surface Evolver's relaxation side by side.
    CompareMinimizer(MinimizerArgs),
    /// Join the results files of a sweep's shards (`--shard i/n`) into the file an unsharded run resumes from.
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
struct SceneArgs {
    /// The scene file, or `-` to read it from standard input (relative paths in it are then relative to the
    /// current directory).
    file: PathBuf,
    /// Print the output as one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
    /// Write the relaxed vesicle mesh (FILE.vtk, FILE.vtu or FILE.ply) into an existing folder.
    #[arg(long, value_name = "FILE")]
    mesh_out: Option<PathBuf>,
    /// Run only the chains i, i + n, i + 2n, ... of the `[sweep]` (a cluster job array); overrides `sweep.shard`.
    #[arg(long, value_name = "I/N", value_parser = shard_value)]
    shard: Option<(usize, usize)>,
    /// Write the `[sweep]` results to FILE instead of `sweep.output` (one file per shard; relative to the current
    /// directory).
    #[arg(long, value_name = "FILE")]
    sweep_output: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct ReproduceArgs {
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR", default_value = "figures")]
    out: PathBuf,
    /// Only these figures, comma-separated (e.g. fig1c,fig3).
    #[arg(long, value_name = "LIST")]
    only: Option<String>,
    /// The paper's full grid instead of the quick one.
    #[arg(long)]
    full: bool,
    /// Run the sweep points that an earlier run recorded as failed again.
    #[arg(long)]
    retry_failed: bool,
    /// Compute only the chains i, i + n, ... of the Figure 3 sweep into OUT/fig3_sweep.csv and draw nothing (a
    /// cluster job array; `merge` joins the shards).
    #[arg(long, value_name = "I/N", value_parser = shard_value)]
    shard: Option<(usize, usize)>,
}

#[derive(Debug, Args)]
struct MergeArgs {
    /// The merged results file: new, or a results file of the same sweep (its rows are kept).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// The shards' results files.
    #[arg(value_name = "SHARD_FILES", required = true)]
    inputs: Vec<PathBuf>,
}

/// `--shard` through clap: the same rule and message as everywhere else (`shard::shard_option`).
fn shard_value(text: &str) -> Result<(usize, usize), String> {
    shard::parse_shard(text).ok_or_else(|| shard::SHARD_RULE.to_string())
}

#[derive(Debug, Args)]
struct OutArgs {
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR", default_value = "figures")]
    out: PathBuf,
}

#[derive(Debug, Args)]
struct WorkPrecisionArgs {
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR", default_value = "figures")]
    out: PathBuf,
    /// Only the minimiser's report.
    #[arg(long)]
    minimizer_only: bool,
    /// Only the tension solvers' report.
    #[arg(long)]
    tension_only: bool,
    /// The minimiser on one grid point (α = 1, φs = 0.08, v̄ = 0.985) instead of twelve.
    #[arg(long)]
    quick: bool,
    /// No Surface Evolver rows in the minimiser's report.
    #[arg(long)]
    no_evolver: bool,
    /// Only the minimiser's grid points at this reduced volume (0.985 or 0.997).
    #[arg(long, value_name = "V")]
    reduced_volume: Option<f64>,
}

#[derive(Debug, Args)]
struct MinimizerArgs {
    /// Output folder (created if needed; default `figures`).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Point set.
    #[arg(long, value_parser = ["quick", "paper", "smoke", "converged", "pairs"])]
    points: Option<String>,
    /// Restart each program from the other's final state.
    #[arg(long)]
    cross_start: bool,
}

fn main() {
    let cli = Cli::try_parse().unwrap_or_else(|e| e.exit());
    if let Err(e) = run(cli.command) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}

fn run(command: Command) -> Result<(), XtaskError> {
    match command {
        Command::Scene(a) => run_scene(&a),
        Command::ReproduceFigures(a) => {
            let mut args = vec!["--out".to_string(), path_arg(&a.out)?];
            if let Some(only) = a.only {
                args.extend(["--only".to_string(), only]);
            }
            if a.full {
                args.push("--full".into());
            }
            if a.retry_failed {
                args.push("--retry-failed".into());
            }
            if let Some((i, n)) = a.shard {
                args.extend(["--shard".to_string(), format!("{i}/{n}")]);
            }
            figures::reproduce(&figures::Options::parse(&args)?)
        }
        Command::WorkPrecision(a) => peers::work_precision(
            &a.out,
            &peers::WorkPrecisionOptions::from_flags(
                a.minimizer_only,
                a.tension_only,
                a.quick,
                a.no_evolver,
                a.reduced_volume,
            )?,
        ),
        Command::CompareEvolver(a) => peers::compare_evolver(&a.out),
        Command::CompareMinimizer(a) => {
            let mut args = Vec::new();
            if let Some(out) = &a.out {
                args.extend(["--out".to_string(), path_arg(out)?]);
            }
            if let Some(points) = a.points {
                args.extend(["--points".to_string(), points]);
            }
            if a.cross_start {
                args.push("--cross-start".into());
            }
            evolver_relax::compare_minimizer(&args)
        }
        Command::Merge(a) => {
            let m = shard::merge(&a.inputs, &a.out)?;
            eprintln!(
                "merged {} shard file(s) into {}: {} rows{}{}",
                a.inputs.len(),
                a.out.display(),
                m.rows,
                if m.output_existed {
                    " (its earlier rows kept)"
                } else {
                    ""
                },
                if m.failures > 0 {
                    format!(
                        ", {} failed points in {}",
                        m.failures,
                        morphology::sweep::failures_path(&a.out).display()
                    )
                } else {
                    String::new()
                }
            );
            Ok(())
        }
    }
}

/// A path as the text the task parsers take (they read UTF-8 arguments).
fn path_arg(p: &Path) -> Result<String, XtaskError> {
    p.to_str().map(str::to_string).ok_or_else(|| {
        XtaskError::Usage(format!(
            "the path {} is not valid UTF-8",
            p.to_string_lossy()
        ))
    })
}

fn run_scene(a: &SceneArgs) -> Result<(), XtaskError> {
    let mut loaded = if a.file.as_os_str() == "-" {
        scene::load_stdin()?
    } else {
        scene::load(&a.file)?
    };
    if a.shard.is_some() || a.sweep_output.is_some() {
        let option = if a.shard.is_some() {
            "--shard"
        } else {
            "--sweep-output"
        };
        let sweep = loaded.scene.sweep.as_mut().ok_or_else(|| {
            XtaskError::Usage(format!(
                "`{option}` applies to a sweep, and {} has no `[sweep]` section",
                loaded.file
            ))
        })?;
        if let Some((i, n)) = a.shard {
            sweep.shard = Some(format!("{i}/{n}"));
        }
        if let Some(out) = &a.sweep_output {
            sweep.output = out.clone();
        }
    }
    let out = scene::run_with(&loaded, a.mesh_out.as_deref())?;
    let text = if a.json {
        let mut t = serde_json::to_string(&out).map_err(|e| XtaskError::Io {
            path: "stdout".into(),
            message: format!("cannot serialise the output: {e}"),
        })?;
        t.push('\n');
        t
    } else {
        scene::summary(&out)
    };
    write_stdout(&text)
}

/// Writes `text` to standard output. A reader that stopped early (broken pipe, `| head`) ends the program quietly;
/// any other failure (a full disk) is a typed I/O error, never a panic.
fn write_stdout(text: &str) -> Result<(), XtaskError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(XtaskError::Io {
            path: "standard output".into(),
            message: format!("cannot write the result: {e}"),
        }),
    }
}
