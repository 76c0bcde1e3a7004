//! `cargo xtask compare-minimizer`: the options and the run over a point set.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::cross::cross_point;
use super::parse::EvolverRun;
use super::points::{points, Point, PointSet, SharedStart};
use super::runs::{compare_on, run_ours_warm, OursRun, Row};
use super::scripts::EvolverProtocol;
use super::tables::{cross_to_csv, cross_to_markdown, opt, to_csv, to_markdown};
use crate::{
    error::XtaskError,
    output::{prepare_dir, write_atomic},
};

/// Runs the points of `set`, writes `out/minimizer_vs_evolver.{md,csv}` (rewritten after every point,
/// so an interrupted run keeps the rows done) and returns the markdown; `Ok(None)` when Surface
/// Evolver is not installed (see [`elastic::evolver::evolver_executable`]). With `cross_start`, each
/// point is followed by both cross-starts ([`cross_point`]), written to
/// `out/minimizer_cross_start.{md,csv}` and appended to the returned markdown. A point with a
/// point of lower v̄ at equal α, φs, t/R and mesh earlier in the run is also relaxed warm from that
/// point's converged state ([`run_ours_warm`]; the nearest such v̄).
pub fn minimizer_table(
    out: &Path,
    points_set: PointSet,
    cross_start: bool,
) -> Result<Option<String>, XtaskError> {
    let Some(exe) = elastic::evolver::evolver_executable() else {
        return Ok(None);
    };
    let protocol = match points_set {
        PointSet::Smoke => EvolverProtocol {
            final_newton: 30,
            timeout: Duration::from_secs(60),
            ..EvolverProtocol::default()
        },
        _ => EvolverProtocol::default(),
    };
    let run = Run {
        exe: &exe,
        protocol: &protocol,
        set: points_set,
        cross_start,
    };
    run.points(out, &points(points_set)).map(Some)
}

/// How [`minimizer_table`] runs its points.
pub(super) struct Run<'a> {
    /// Surface Evolver's executable.
    pub exe: &'a Path,
    /// Evolver's protocol.
    pub protocol: &'a EvolverProtocol,
    /// The point set named in the legends.
    pub set: PointSet,
    /// Run both cross-starts after each point.
    pub cross_start: bool,
}

impl Run<'_> {
    /// Runs `pts` in order into `out` (see [`minimizer_table`]) and returns the markdown.
    pub(super) fn points(&self, out: &Path, pts: &[Point]) -> Result<String, XtaskError> {
        prepare_dir(out)?;
        let work = out.join("minimizer_vs_evolver");
        let mut rows = Vec::new();
        let mut cross_rows = Vec::new();
        let mut md = String::new();
        let mut cross_md = String::new();
        // Our converged cold states so far, for the warm starts of later points.
        let mut converged: Vec<(Point, minimize::CarriedState)> = Vec::new();
        for (i, p) in pts.iter().enumerate() {
            eprintln!(
                "[compare-minimizer] point {}/{}: α = {}, φs = {}, v̄ = {}, t/R = {:e}, target {}",
                i + 1,
                pts.len(),
                p.alpha,
                p.phi_s,
                p.reduced_volume,
                p.thickness_over_radius,
                p.target_facets
            );
            let shared = SharedStart::new(p)?;
            let mut row = compare_on(p, &shared, self.exe, self.protocol, &work)?;
            if let Some((q, carried)) = neighbour(&converged, p) {
                eprintln!("  ours warm from v̄ = {}:", q.reduced_volume);
                let warm = run_ours_warm(p, &shared, q.reduced_volume, carried);
                eprintln!(
                    "  warm: {}, E/8πB = {}, {} iterations, {:.1} s",
                    warm.run.error.as_deref().unwrap_or("converged"),
                    opt(warm.run.energy_over_8pi_b, 10),
                    warm.run.iterations,
                    warm.run.seconds
                );
                row.warm = Some(warm);
            }
            if let (None, Some(c)) = (&row.ours.error, row.ours.carried.take()) {
                converged.push((*p, c));
            }
            let positions = self.cross_start.then(|| row.clone());
            rows.push(Row {
                ours: OursRun {
                    positions: None,
                    ..row.ours
                },
                evolver: EvolverRun {
                    positions: None,
                    ..row.evolver
                },
                ..row
            });
            md = to_markdown(&rows, self.protocol, self.set);
            write_atomic(&out.join("minimizer_vs_evolver.md"), md.as_bytes())?;
            write_atomic(
                &out.join("minimizer_vs_evolver.csv"),
                to_csv(&rows).as_bytes(),
            )?;
            if let Some(row) = positions {
                cross_rows.push(cross_point(
                    p,
                    &shared,
                    row,
                    self.exe,
                    self.protocol,
                    &work,
                )?);
                cross_md = cross_to_markdown(&cross_rows, self.protocol, self.set);
                write_atomic(&out.join("minimizer_cross_start.md"), cross_md.as_bytes())?;
                write_atomic(
                    &out.join("minimizer_cross_start.csv"),
                    cross_to_csv(&cross_rows).as_bytes(),
                )?;
            }
        }
        if self.cross_start {
            md.push('\n');
            md.push_str(&cross_md);
        }
        Ok(md)
    }
}

/// The converged point of `done` to start `p` warm from: equal α, φs, t/R and mesh spec, the
/// largest v̄ below `p`'s.
pub(super) fn neighbour<'a>(
    done: &'a [(Point, minimize::CarriedState)],
    p: &Point,
) -> Option<&'a (Point, minimize::CarriedState)> {
    done.iter()
        .filter(|(q, _)| {
            q.alpha == p.alpha
                && q.phi_s == p.phi_s
                && q.thickness_over_radius == p.thickness_over_radius
                && q.spec() == p.spec()
                && q.reduced_volume < p.reduced_volume
        })
        .max_by(|a, b| a.0.reduced_volume.total_cmp(&b.0.reduced_volume))
}

/// Command-line options of `compare-minimizer`.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Output folder (default `figures`).
    pub out: PathBuf,
    /// Point set (default `quick`).
    pub points: PointSet,
    /// Run both cross-starts after each point (`--cross-start`; default off).
    pub cross_start: bool,
}

impl Options {
    /// Parses `[--out DIR] [--points quick|paper|smoke|converged|pairs] [--cross-start]`.
    pub fn parse(args: &[String]) -> Result<Self, XtaskError> {
        let mut o = Self {
            out: PathBuf::from("figures"),
            points: PointSet::Quick,
            cross_start: false,
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut value = |flag: &str| {
                it.next()
                    .ok_or_else(|| XtaskError::Usage(format!("`{flag}` needs a value")))
            };
            match a.as_str() {
                "--out" => o.out = PathBuf::from(value("--out")?),
                "--points" => o.points = PointSet::parse(value("--points")?)?,
                "--cross-start" => o.cross_start = true,
                other => {
                    return Err(XtaskError::Usage(format!(
                        "unknown option `{other}` for `compare-minimizer`: expected `--out DIR`, \
`--points quick|paper|smoke|converged|pairs` or `--cross-start`"
                    )))
                }
            }
        }
        Ok(o)
    }
}

/// `cargo xtask compare-minimizer`.
pub fn compare_minimizer(args: &[String]) -> Result<(), XtaskError> {
    let o = Options::parse(args)?;
    let start = Instant::now();
    match minimizer_table(&o.out, o.points, o.cross_start)? {
        Some(md) => {
            println!("{md}");
            eprintln!(
                "wrote {}/minimizer_vs_evolver.{{md,csv}}{} in {:.1} s",
                o.out.display(),
                if o.cross_start {
                    " and minimizer_cross_start.{md,csv}"
                } else {
                    ""
                },
                start.elapsed().as_secs_f64()
            );
            Ok(())
        }
        None => Err(XtaskError::Compute(
            "Surface Evolver not found: install `evolver-nox-d` on PATH or set EVOLVER to its path"
                .into(),
        )),
    }
}
