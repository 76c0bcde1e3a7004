//! Work-precision of the tension solvers and the cross-check against Surface Evolver.

use std::{
    path::{Path, PathBuf},
    time::Instant,
};

use tension::work_precision::{work_precision_report, WorkPrecisionConfig};

use crate::{
    error::XtaskError,
    output::{prepare_dir, write_atomic},
    plot::{Chart, Draw, Figure, Series, PALETTE},
    work_precision_minimizer::{write_minimizer_work_precision, Config as MinimizerConfig},
};

/// Parses `[--out DIR]` (default `figures`).
pub fn out_dir(args: &[String]) -> Result<PathBuf, XtaskError> {
    match args {
        [] => Ok(PathBuf::from("figures")),
        [flag, dir] if flag == "--out" => Ok(PathBuf::from(dir)),
        _ => Err(XtaskError::Usage(
            "expected no options or `--out DIR`".into(),
        )),
    }
}

/// What `cargo xtask work-precision` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkPrecisionOptions {
    /// The tension solvers' report (`work_precision_tension.*`).
    pub tension: bool,
    /// The minimiser's report (`work_precision_minimizer.*`) and its configuration.
    pub minimizer: Option<MinimizerConfig>,
}

impl WorkPrecisionOptions {
    /// The options of the command-line flags `--minimizer-only`, `--tension-only`, `--quick` (the minimiser on
    /// one point), `--no-evolver` (no Surface Evolver rows) and `--reduced-volume V` (the grid points at v̄ = V).
    ///
    /// ```
    /// use xtask::peers::WorkPrecisionOptions;
    /// let o = WorkPrecisionOptions::from_flags(true, false, true, true, None).unwrap();
    /// assert!(!o.tension);
    /// let m = o.minimizer.unwrap();
    /// assert_eq!(m.points.len(), 1);
    /// assert!(!m.evolver);
    /// assert!(WorkPrecisionOptions::from_flags(true, true, false, false, None).is_err());
    /// let half = WorkPrecisionOptions::from_flags(true, false, false, false, Some(0.997)).unwrap();
    /// assert_eq!(half.minimizer.unwrap().points.len(), 6);
    /// assert!(WorkPrecisionOptions::from_flags(true, false, false, false, Some(0.99)).is_err());
    /// ```
    pub fn from_flags(
        minimizer_only: bool,
        tension_only: bool,
        quick: bool,
        no_evolver: bool,
        reduced_volume: Option<f64>,
    ) -> Result<Self, XtaskError> {
        if minimizer_only && tension_only {
            return Err(XtaskError::Usage(
                "`--minimizer-only` and `--tension-only` exclude each other: give at most one"
                    .into(),
            ));
        }
        if tension_only && (quick || no_evolver || reduced_volume.is_some()) {
            return Err(XtaskError::Usage(
                "`--quick`, `--no-evolver` and `--reduced-volume` apply to the minimiser, which `--tension-only` \
                 leaves out"
                    .into(),
            ));
        }
        let minimizer = if tension_only {
            None
        } else {
            let mut c = if quick {
                MinimizerConfig::quick()
            } else {
                MinimizerConfig::grid()
            };
            c.evolver = !no_evolver;
            if let Some(v) = reduced_volume {
                let grid: Vec<f64> = MinimizerConfig::grid()
                    .points
                    .iter()
                    .map(|p| p.reduced_volume)
                    .fold(Vec::new(), |mut a, v| {
                        if !a.contains(&v) {
                            a.push(v);
                        }
                        a
                    });
                c.points.retain(|p| p.reduced_volume == v);
                if c.points.is_empty() {
                    return Err(XtaskError::Usage(format!(
                        "`--reduced-volume` = {v} has no grid point{}: expected one of {grid:?}",
                        if quick { " with `--quick`" } else { "" }
                    )));
                }
            }
            Some(c)
        };
        Ok(Self {
            tension: !minimizer_only,
            minimizer,
        })
    }
}

/// `cargo xtask work-precision`: writes `work_precision_tension.{md,csv,png,svg}` and
/// `work_precision_minimizer.{md,csv,png,svg}` (see [`crate::work_precision_minimizer`]), as `options` asks.
pub fn work_precision(out: &Path, options: &WorkPrecisionOptions) -> Result<(), XtaskError> {
    prepare_dir(out)?;
    if options.tension {
        write_work_precision(out)?;
    }
    if let Some(config) = &options.minimizer {
        let start = Instant::now();
        write_minimizer_work_precision(config, out)?;
        eprintln!(
            "wrote {}/work_precision_minimizer.{{md,csv,png,svg}} in {:.1} s",
            out.display(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Computes the tension work-precision report, writes its files into `out` and returns its markdown.
pub fn write_work_precision(out: &Path) -> Result<String, XtaskError> {
    eprintln!("[work-precision] tension solvers over rtol 1e-3 .. 1e-12, twelve cases");
    let start = Instant::now();
    let report = work_precision_report(&WorkPrecisionConfig::default())
        .map_err(|e| XtaskError::Compute(format!("work-precision report: {e}")))?;
    write_atomic(
        &out.join("work_precision_tension.md"),
        report.to_markdown().as_bytes(),
    )?;
    write_atomic(
        &out.join("work_precision_tension.csv"),
        report.to_csv().as_bytes(),
    )?;
    work_precision_plot(&report, out)?;
    eprintln!(
        "wrote {}/work_precision_tension.{{md,csv,png,svg}} in {:.1} s",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(report.to_markdown())
}

/// Error against wall time and against RHS evaluations, one line per (case, method), for the two cases with a
/// reference: the φs = 0 closed form and the sharp 70 wt% / 30 µm entry.
pub fn work_precision_plot(
    report: &tension::work_precision::WorkPrecisionReport,
    out: &Path,
) -> Result<(), XtaskError> {
    let mut cases: Vec<&str> = Vec::new();
    for r in &report.rows {
        if !cases.contains(&r.case.as_str()) {
            cases.push(&r.case);
        }
    }
    let mut by_time = Chart {
        title: "Tension ODE: error against run time".into(),
        x_label: "log10 wall time per solve (s)".into(),
        y_label: "log10 max relative error of τ".into(),
        ..Default::default()
    };
    let mut by_rhs = Chart {
        title: "Tension ODE: error against RHS evaluations".into(),
        x_label: "log10 right-hand-side evaluations".into(),
        y_label: "log10 max relative error of τ".into(),
        ..Default::default()
    };
    let mut k = 0;
    for case in cases.iter().take(2) {
        for method in ["convolution", "rodas4", "dopri5"] {
            let rows: Vec<_> = report
                .rows
                .iter()
                .filter(|r| r.case == *case && r.method == method)
                .filter_map(|r| r.error.map(|e| (r, e.max(1e-16))))
                .collect();
            if rows.is_empty() {
                continue;
            }
            let label = format!("{method}: {case}");
            let color = PALETTE[k % PALETTE.len()];
            let draw = if k < 3 { Draw::Line } else { Draw::Dashed };
            // Markers: single timings are noisy on a loaded machine; lines between them would zigzag.
            by_time.series.push(Series {
                label: label.clone(),
                points: rows
                    .iter()
                    .map(|(r, e)| (r.seconds.max(1e-9).log10(), e.log10()))
                    .collect(),
                color,
                draw: Draw::Markers,
            });
            by_rhs.series.push(Series {
                label,
                points: rows
                    .iter()
                    .map(|(r, e)| ((r.rhs_evaluations.max(1) as f64).log10(), e.log10()))
                    .collect(),
                color,
                draw,
            });
            k += 1;
        }
    }
    Figure {
        panels: vec![by_time, by_rhs],
        note: "Tolerance ladder 1e-3 .. 1e-12; measured on this machine (see work_precision_tension.md for every case)."
            .into(),
    }
    .save(&out.join("work_precision_tension"))
}

/// `cargo xtask compare-evolver`: writes `evolver_comparison.md`. Needs `evolver-nox-d`.
pub fn compare_evolver(out: &Path) -> Result<(), XtaskError> {
    prepare_dir(out)?;
    let table = evolver_table(out)?.ok_or_else(|| {
        XtaskError::Compute(
            "Surface Evolver (`evolver-nox-d`) is not installed: `apt-get install -y evolver-nox`, or set \
             EVOLVER to its path"
                .into(),
        )
    })?;
    write_atomic(&out.join("evolver_comparison.md"), table.as_bytes())?;
    eprintln!("wrote {}", out.join("evolver_comparison.md").display());
    Ok(())
}

/// Runs the standard comparison with Surface Evolver; `None` when it is not installed.
pub fn evolver_table(out: &Path) -> Result<Option<String>, XtaskError> {
    let work = out.join("evolver-work");
    std::fs::create_dir_all(&work).map_err(|e| XtaskError::Io {
        path: work.display().to_string(),
        message: format!("cannot create the work folder: {e}"),
    })?;
    eprintln!("[compare-evolver] icosphere and perturbed composite vesicle");
    let start = Instant::now();
    let table = elastic::evolver::standard_report(&work).map_err(|e| match e {
        elastic::ElasticError::Evolver(e) => XtaskError::Evolver(e),
        other => XtaskError::Compute(format!("Surface Evolver comparison: {other}")),
    })?;
    Ok(table.map(|t| {
        format!(
            "# Energies and gradients: ours against Surface Evolver on identical meshes\n\n{t}\n\nRun time of the \
             comparison: {:.2} s.\n",
            start.elapsed().as_secs_f64()
        )
    }))
}
