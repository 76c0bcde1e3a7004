//! `cargo xtask reproduce-figures`: the paper's figures as data (CSV) and images (SVG, PNG), and REPORT.md.

mod legendre_check;
mod mesh_figures;
pub(crate) mod morphology_figures;
mod phase_figures;
mod processing_figures;
mod processing_tension;
mod tension_figures;

use std::{path::PathBuf, time::Instant};

use crate::{
    error::XtaskError,
    output::{prepare_dir, write_atomic},
    report::Report,
};

/// Every figure this command can produce.
pub const FIGURES: &[&str] = &[
    "fig1b",
    "fig1c",
    "fig5",
    "fig2",
    "fig2-shapes",
    "figS5",
    "fig3",
    "fig4",
    "figS3",
    "figS4",
    "work-precision",
    "evolver",
];

/// Command-line options.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output folder.
    pub out: PathBuf,
    /// Figures to produce (all if empty).
    pub only: Vec<String>,
    /// The paper's resolution and grids (`--full`) instead of the quick default profile.
    pub full: bool,
    /// Run the Figure 3 points recorded as failed by an earlier run again (`--retry-failed`).
    pub retry_failed: bool,
    /// `--shard i/n`: compute only this share of the sweep's chains into its results file, draw nothing.
    pub shard: Option<(usize, usize)>,
}

impl Options {
    /// Parses `[--out DIR] [--only a,b] [--full] [--retry-failed] [--shard i/n]`.
    pub fn parse(args: &[String]) -> Result<Self, XtaskError> {
        let mut out = PathBuf::from("figures");
        let mut only = Vec::new();
        let mut full = false;
        let mut retry_failed = false;
        let mut shard = None;
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match a.as_str() {
                "--full" => full = true,
                "--retry-failed" => retry_failed = true,
                "--shard" => {
                    let text = it.next().map_or("", String::as_str);
                    shard = Some(crate::shard::shard_option(text)?);
                }
                "--out" => {
                    out = PathBuf::from(
                        it.next()
                            .ok_or_else(|| XtaskError::Usage("`--out` needs a folder".into()))?,
                    )
                }
                "--only" => {
                    let list = it
                        .next()
                        .ok_or_else(|| XtaskError::Usage("`--only` needs a comma-separated list".into()))?;
                    for f in list.split(',').map(str::trim).filter(|f| !f.is_empty()) {
                        if !FIGURES.contains(&f) {
                            return Err(XtaskError::Usage(format!(
                                "`--only`: unknown figure `{f}`; valid: {}",
                                FIGURES.join(", ")
                            )));
                        }
                        only.push(f.to_string());
                    }
                }
                other => {
                    return Err(XtaskError::Usage(format!(
                        "unknown option `{other}` for reproduce-figures (valid: --out DIR, --only LIST, --full, --retry-failed, --shard i/n)"
                    )))
                }
            }
        }
        let opts = Self {
            out,
            only,
            full,
            retry_failed,
            shard,
        };
        if let (Some((i, n)), false) = (opts.shard, opts.wants_sweep()) {
            return Err(XtaskError::Usage(format!(
                "`--shard` = \"{i}/{n}\" is invalid with `--only` {}: none of these figures runs a sweep (fig3, fig4, \
                 figS4, fig2-shapes do)",
                opts.only.join(",")
            )));
        }
        Ok(opts)
    }

    /// Whether a requested figure needs the Figure 3 sweep.
    fn wants_sweep(&self) -> bool {
        ["fig3", "fig4", "figS4", "fig2-shapes"]
            .iter()
            .any(|f| self.wants(f))
    }

    fn wants(&self, fig: &str) -> bool {
        self.only.is_empty() || self.only.iter().any(|f| f == fig)
    }
}

/// The three compositions of Figure 1B/C, DPPC wt%.
pub const COMPOSITIONS_WT: [f64; 3] = [30.0, 50.0, 70.0];

/// Runs the requested figures and writes REPORT.md.
pub fn reproduce(opts: &Options) -> Result<(), XtaskError> {
    prepare_dir(&opts.out)?;
    if let Some(shard) = opts.shard {
        return sweep_shard(opts, shard);
    }
    let mut report = Report::default();
    let start = Instant::now();
    if opts.wants("fig1b") {
        let t = Instant::now();
        eprintln!("[fig1b] liquidus data and fits");
        phase_figures::fig1b(opts, &mut report)?;
        report.timing("fig1b: liquidus fits", t.elapsed().as_secs_f64());
    }
    if opts.wants("fig1c") {
        let t = Instant::now();
        eprintln!("[fig1c] solid area fraction and equilibrium area");
        phase_figures::fig1c(opts, &mut report)?;
        report.timing("fig1c: phase anchors and curves", t.elapsed().as_secs_f64());
    }
    if opts.wants("fig5") {
        let t = Instant::now();
        eprintln!("[fig5] tension histories (12 curves)");
        tension_figures::fig5(opts, &mut report)?;
        report.timing(
            "fig5: tension histories and anchors",
            t.elapsed().as_secs_f64(),
        );
    }
    let mut fig2_grids = None;
    if opts.wants("fig2") {
        let t = Instant::now();
        eprintln!("[fig2] tension over vesicle size and solid fraction");
        fig2_grids = Some(tension_figures::fig2(opts, &mut report)?);
        report.timing("fig2: tension grid", t.elapsed().as_secs_f64());
    }
    if opts.wants("figS5") {
        let t = Instant::now();
        eprintln!("[figS5] composite-vesicle meshes");
        mesh_figures::fig_s5(opts, &mut report)?;
        report.timing("figS5: composite meshes", t.elapsed().as_secs_f64());
    }
    // Figures 3, 4, S4 and the predicted Figure 2 share one sweep; it runs only if one of them is requested.
    if opts.wants_sweep() {
        eprintln!("[fig3] energy sweep over (α, φs, v̄)");
        let sweep = morphology_figures::fig3_sweep(opts, &mut report)?;
        if opts.wants("fig3") {
            let t = Instant::now();
            morphology_figures::fig3(opts, &sweep, &mut report)?;
            report.timing(
                "fig3: plot, convergence, trends, Legendre check",
                t.elapsed().as_secs_f64(),
            );
        }
        if opts.wants("fig4") {
            let t = Instant::now();
            eprintln!("[fig4] line energy and shape selection");
            morphology_figures::fig4(opts, &sweep, &mut report)?;
            report.timing("fig4: selection", t.elapsed().as_secs_f64());
        }
        if opts.wants("figS4") {
            let t = Instant::now();
            eprintln!("[figS4] state diagram over v̄ and R/(B/σ)");
            morphology_figures::fig_s4(opts, &sweep, &mut report)?;
            report.timing("figS4: state diagram", t.elapsed().as_secs_f64());
        }
        if opts.wants("fig2-shapes") {
            let t = Instant::now();
            eprintln!("[fig2-shapes] predicted shape classes over vesicle size and solid fraction");
            let grids = match fig2_grids.take() {
                Some(g) => g,
                None => tension_figures::figure_2_grids()?,
            };
            processing_figures::fig2_shapes(opts, &sweep, &grids, &mut report)?;
            processing_tension::fig2_at_tension(opts, &sweep, &grids, &mut report)?;
            report.timing("fig2-shapes: predicted shapes", t.elapsed().as_secs_f64());
        }
    }
    if opts.wants("figS3") {
        let t = Instant::now();
        eprintln!("[figS3] relaxed meshes coloured by curvature");
        morphology_figures::fig_s3(opts, &mut report)?;
        report.timing(
            "figS3: two relaxations and rendering",
            t.elapsed().as_secs_f64(),
        );
    }
    if opts.wants("work-precision") {
        let t = Instant::now();
        let md = crate::peers::write_work_precision(&opts.out)?;
        report.section(
            "Work-precision of the tension solvers",
            md.replace("\n## ", "\n### ").replace("\n# ", "\n### "),
        );
        report.timing("work-precision: tension solvers", t.elapsed().as_secs_f64());
    }
    if opts.wants("evolver") {
        let t = Instant::now();
        match crate::peers::evolver_table(&opts.out)? {
            Some(table) => {
                write_atomic(&opts.out.join("evolver_comparison.md"), table.as_bytes())?;
                report.section(
                    "Surface Evolver comparison",
                    table.replacen("# ", "### ", 1),
                );
            }
            None => {
                eprintln!("[evolver] Surface Evolver is not installed: comparison skipped");
                report.section(
                    "Surface Evolver comparison",
                    "Skipped: `evolver-nox-d` is not installed (`apt-get install -y evolver-nox`)."
                        .into(),
                );
            }
        }
        report.timing("evolver: cross-check", t.elapsed().as_secs_f64());
    }
    report.timing("total", start.elapsed().as_secs_f64());
    write_atomic(&opts.out.join("REPORT.md"), report.render().as_bytes())?;
    eprintln!("wrote {}", opts.out.join("REPORT.md").display());
    Ok(())
}

/// `--shard i/n`: runs this shard's chains of the Figure 3 sweep (the one sweep the figures run) into
/// `OUT/fig3_sweep.csv` and stops: the figures and REPORT.md need every point, so a shard draws none of them.
fn sweep_shard(opts: &Options, (i, n): (usize, usize)) -> Result<(), XtaskError> {
    eprintln!(
        "[shard {i}/{n}] only the Figure 3 sweep's chains of this shard are computed; no figure and no REPORT.md is \
         written (they need every point)"
    );
    let sweep = morphology_figures::fig3_sweep(opts, &mut Report::default())?;
    let results = opts.out.join("fig3_sweep.csv");
    eprintln!(
        "shard {i}/{n} done: {} points in {}; figures not drawn. Merge the shards' files with `cargo xtask merge --out \
         DIR/fig3_sweep.csv SHARD_FILES...`, then run reproduce-figures --out DIR{} without --shard (docs/cluster.md)",
        sweep.rows.len(),
        results.display(),
        if opts.full { " --full" } else { "" }
    );
    Ok(())
}
