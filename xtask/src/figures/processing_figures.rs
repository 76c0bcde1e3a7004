//! Figure 2, predicted: the crystal shape class over (vesicle diameter, φs) for each composition, from the tension of
//! the paper's cooling (Figure 2, lower panels) and the energy landscape of the Figure 3 sweep
//! ([`morphology::processing`]), checked against the paper's experimental statements.

use morphology::{
    processing::{predict_shape, EnergyLandscape, Inflation, ShapePrediction},
    LineEnergyScale,
};
use tension::products::Figure2Grid;

use crate::{
    error::XtaskError,
    output::Csv,
    plot::{Chart, Figure, Heatmap},
    report::Report,
};

use super::{
    morphology_figures::{alpha_levels, SweepData},
    Options,
};

/// Largest α still "compact" (main text: up to 1.15 compact/hexagon).
const COMPACT_MAX_ALPHA: f64 = 1.15;

/// A cell's prediction: the preferred α, whichever way it was decided.
pub(super) trait Preferred {
    /// The α of the lowest total energy.
    fn preferred_alpha(&self) -> f64;
}

impl Preferred for ShapePrediction {
    fn preferred_alpha(&self) -> f64 {
        self.selection.preferred_alpha
    }
}

impl Preferred for morphology::fixed_tension::TensionPrediction {
    fn preferred_alpha(&self) -> f64 {
        self.selection.preferred_alpha
    }
}

/// The predictions of one composition: `cells[i][j]` at diameter i and φs level j of `phis` (`None`: no prediction).
pub(super) struct Panel<C = ShapePrediction> {
    pub(super) wt: f64,
    pub(super) diameters: Vec<f64>,
    pub(super) phis: Vec<f64>,
    pub(super) cells: Vec<Vec<Option<C>>>,
}

impl<C: Preferred> Panel<C> {
    fn alpha(&self, i: usize, j: usize) -> Option<f64> {
        self.cells[i][j].as_ref().map(|p| p.preferred_alpha())
    }

    fn column(&self, d: f64) -> Option<usize> {
        self.diameters.iter().position(|&x| x == d)
    }

    /// Preferred α along φs at diameter index i (cells with a prediction).
    fn along_phi(&self, i: usize) -> Vec<f64> {
        (0..self.phis.len())
            .filter_map(|j| self.alpha(i, j))
            .collect()
    }

    fn non_compact_where(&self, keep: impl Fn(f64) -> bool) -> (usize, usize) {
        let mut n = (0, 0);
        for (i, &d) in self.diameters.iter().enumerate() {
            if keep(d) {
                for j in 0..self.phis.len() {
                    if let Some(a) = self.alpha(i, j) {
                        n.1 += 1;
                        if a > COMPACT_MAX_ALPHA {
                            n.0 += 1;
                        }
                    }
                }
            }
        }
        n
    }
}

fn predictions(
    landscape: &EnergyLandscape,
    grids: &[Figure2Grid],
) -> Result<Vec<Panel>, XtaskError> {
    panels_over(landscape, grids, |g, d, phi, tau, scale| {
        let complete = landscape
            .alphas()
            .iter()
            .all(|&a| landscape.curve(a, phi).is_some());
        match tau.filter(|_| complete) {
            Some(tau) => Ok(Some(predict_shape(landscape, phi, tau, scale).map_err(
                |e| {
                    XtaskError::Compute(format!(
                        "Figure 2 prediction at {} wt%, D = {d} µm, φs = {phi}: {e}",
                        g.dppc_wt_percent
                    ))
                },
            )?)),
            None => Ok(None),
        }
    })
}

/// One panel per composition over the cells (D, φs) of the Figure 2 grids with φs in the landscape's swept range:
/// `cell(grid, D, φs, τ of the cell if the cooling reaches φs, the line-energy scale of D)` gives each cell's
/// prediction.
pub(super) fn panels_over<C>(
    landscape: &EnergyLandscape,
    grids: &[Figure2Grid],
    mut cell: impl FnMut(
        &Figure2Grid,
        f64,
        f64,
        Option<f64>,
        &LineEnergyScale,
    ) -> Result<Option<C>, XtaskError>,
) -> Result<Vec<Panel<C>>, XtaskError> {
    let base = LineEnergyScale::default();
    let mut out = Vec::new();
    for g in grids {
        let keep: Vec<usize> = (0..g.solid_area_fractions.len())
            .filter(|&j| landscape.covers(g.solid_area_fractions[j]))
            .collect();
        let mut cells = Vec::with_capacity(g.diameters_um.len());
        for (i, &d) in g.diameters_um.iter().enumerate() {
            let scale = LineEnergyScale::try_new(base.bending_kt, base.line_energy_kt_per_nm, d)
                .map_err(|e| XtaskError::Compute(format!("Figure 2 prediction: {e}")))?;
            let row = keep
                .iter()
                .map(|&j| {
                    cell(
                        g,
                        d,
                        g.solid_area_fractions[j],
                        g.tension_mn_per_m[i][j],
                        &scale,
                    )
                })
                .collect::<Result<Vec<_>, _>>()?;
            cells.push(row);
        }
        out.push(Panel {
            wt: g.dppc_wt_percent,
            diameters: g.diameters_um.clone(),
            phis: keep.iter().map(|&j| g.solid_area_fractions[j]).collect(),
            cells,
        });
    }
    Ok(out)
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "agrees"
    } else {
        "**disagrees**"
    }
}

/// The paper's experimental statements (abstract, Figures 1-2) against the predicted map (cells without a prediction
/// take no part).
pub(super) fn statements<C: Preferred>(panels: &[Panel<C>]) -> String {
    let mut s =
        String::from("| the paper (experiments) | ours (predicted) | verdict |\n|---|---|---|\n");
    let fmt_alphas = |v: &[f64]| {
        let mut u: Vec<String> = v.iter().map(|a| format!("{a}")).collect();
        u.dedup();
        u.join(" → ")
    };
    for p in panels {
        let smallest_d = 0;
        let largest_d = p.diameters.len() - 1;
        if p.wt < 40.0 {
            // 30 wt%: set early, depends on size, kept while growing.
            let first: Vec<f64> = (0..p.diameters.len())
                .filter_map(|i| p.along_phi(i).first().copied())
                .collect();
            let mut distinct = first.clone();
            distinct.sort_by(f64::total_cmp);
            distinct.dedup();
            let kept = (0..p.diameters.len()).all(|i| {
                let a = p.along_phi(i);
                a.windows(2).all(|w| w[0] == w[1])
            });
            let size_dependent = distinct.len() > 1;
            s.push_str(&format!(
                "| {:.0} wt%: the shape is set early, depends on vesicle size and is kept while the crystal grows | \
                 initial α over D = {}-{} µm: {}; α constant along φs on every D: {} | {} |\n",
                p.wt,
                p.diameters[smallest_d],
                p.diameters[largest_d],
                fmt_alphas(&distinct),
                if kept { "yes" } else { "no" },
                verdict(kept && size_dependent)
            ));
        } else {
            let a = p.along_phi(largest_d);
            let starts_compact = a.first().is_some_and(|&x| x <= COMPACT_MAX_ALPHA);
            let ends_petaled = a.last().is_some_and(|&x| x > COMPACT_MAX_ALPHA);
            let monotone = a.windows(2).all(|w| w[1] >= w[0]);
            let (big, nb) = p.non_compact_where(|d| d >= 40.0);
            let (small, ns) = p.non_compact_where(|d| d <= 20.0);
            let frac = |k: usize, n: usize| k as f64 / n.max(1) as f64;
            let more_on_large = frac(big, nb) > frac(small, ns);
            s.push_str(&format!(
                "| {:.0} wt%: crystals start compact and turn into stars, then flowers, as they grow; more so on large \
                 vesicles | α along φs at D = {} µm: {}; non-compact cells: {big}/{nb} at D ≥ 40 µm, {small}/{ns} at \
                 D ≤ 20 µm | {} |\n",
                p.wt,
                p.diameters[largest_d],
                fmt_alphas(&a),
                verdict(starts_compact && ends_petaled && monotone && more_on_large)
            ));
        }
    }
    let small_compact: Vec<String> = panels
        .iter()
        .map(|p| {
            let ok = p
                .column(10.0)
                .is_some_and(|i| p.along_phi(i).iter().all(|&a| a <= COMPACT_MAX_ALPHA));
            format!(
                "{:.0} wt%: {}",
                p.wt,
                if ok { "compact" } else { "not compact" }
            )
        })
        .collect();
    let all_small = small_compact.iter().all(|x| x.ends_with(": compact"));
    s.push_str(&format!(
        "| small (about 10 µm) vesicles give compact crystals at every composition | D = 10 µm, every φs: {} | {} |\n",
        small_compact.join(", "),
        verdict(all_small)
    ));
    s
}

/// Figure 2 with the predicted shape classes and the critical line energy; CSV and report section.
pub(super) fn fig2_shapes(
    opts: &Options,
    sweep: &SweepData,
    grids: &[Figure2Grid],
    report: &mut Report,
) -> Result<(), XtaskError> {
    let landscape = EnergyLandscape::new(&sweep.energy_points())
        .map_err(|e| XtaskError::Compute(format!("Figure 2 prediction: {e}")))?;
    let panels = predictions(&landscape, grids)?;
    let (csv, tally) = prediction_table(&panels);
    csv.write(&opts.out.join("fig2_predicted_shapes.csv"))?;
    prediction_plots(opts, sweep, &landscape, &panels)?;
    report.section(
        "Figure 2, predicted: shape classes over vesicle size and φs",
        prediction_section(&landscape, &panels, &tally),
    );
    Ok(())
}

/// Counts over the predicted cells, for the report.
#[derive(Debug, Default)]
struct Tally {
    cells: usize,
    above: usize,
    within: usize,
    non_compact: usize,
    blank: usize,
    sigma_lo: f64,
    sigma_hi: f64,
    max_reduced_tension: f64,
}

/// `fig2_predicted_shapes.csv` (one row per predicted cell) and the counts over the cells.
fn prediction_table(panels: &[Panel]) -> (Csv, Tally) {
    let mut csv = Csv::new(&[
        "dppc_wt_percent",
        "diameter_um",
        "solid_area_fraction",
        "tension_mn_per_m",
        "reduced_tension",
        "reduced_volume",
        "inflation",
        "preferred_alpha",
        "distinguishable",
        "margin_over_8pi_b",
        "critical_line_energy_kt_per_nm",
    ]);
    let mut t = Tally {
        blank: panels
            .iter()
            .map(|p| p.cells.iter().flatten().filter(|c| c.is_none()).count())
            .sum(),
        sigma_lo: f64::INFINITY,
        ..Tally::default()
    };
    for p in panels {
        for (i, &d) in p.diameters.iter().enumerate() {
            for (j, &phi) in p.phis.iter().enumerate() {
                let Some(x) = &p.cells[i][j] else { continue };
                let sigma = x.critical_line_energy_kt_per_nm.unwrap_or(0.0);
                csv.row(&[
                    p.wt,
                    d,
                    phi,
                    x.tension_mn_per_m,
                    x.reduced_tension,
                    x.reduced_volume,
                    match x.inflation {
                        Inflation::BelowSweep => -1.0,
                        Inflation::Within => 0.0,
                        Inflation::AboveSweep => 1.0,
                    },
                    x.selection.preferred_alpha,
                    if x.selection.distinguishable {
                        1.0
                    } else {
                        0.0
                    },
                    x.selection.margin_over_8pi_b.unwrap_or(0.0),
                    sigma,
                ]);
                t.cells += 1;
                t.above += usize::from(x.inflation == Inflation::AboveSweep);
                t.within += usize::from(x.inflation == Inflation::Within);
                t.non_compact += usize::from(x.selection.preferred_alpha > COMPACT_MAX_ALPHA);
                t.sigma_lo = t.sigma_lo.min(sigma);
                t.sigma_hi = t.sigma_hi.max(sigma);
                t.max_reduced_tension = t.max_reduced_tension.max(x.reduced_tension);
            }
        }
    }
    (csv, t)
}

/// One composition's heatmap over (D, φs) of `value` of each predicted cell (blank where there is none).
pub(super) fn chart<C>(
    p: &Panel<C>,
    title: String,
    value: &dyn Fn(&C) -> f64,
    levels: Vec<f64>,
    unit: &str,
) -> Chart {
    Chart {
        title,
        x_label: "vesicle diameter (µm)".into(),
        y_label: "solid area fraction φs".into(),
        heatmap: Some(Heatmap {
            x: p.diameters.clone(),
            y: p.phis.clone(),
            values: p
                .cells
                .iter()
                .map(|col| col.iter().map(|c| c.as_ref().map(value)).collect())
                .collect(),
            levels,
            unit: unit.into(),
        }),
        legend_lower_right: true,
        ..Default::default()
    }
}

/// `fig2_predicted_shapes` (preferred α per cell) and `fig2_critical_line_energy` (σ* per cell).
fn prediction_plots(
    opts: &Options,
    sweep: &SweepData,
    landscape: &EnergyLandscape,
    panels: &[Panel],
) -> Result<(), XtaskError> {
    let note = format!(
        "τ of Figure 2 (lower) → reduced volume on the α = {} curve; B = 25 kT, σ = 1 kT/nm. {}",
        landscape.alphas()[0],
        sweep.note()
    );
    Figure {
        panels: panels
            .iter()
            .map(|p| {
                chart(
                    p,
                    format!("Figure 2 (predicted): {:.0} wt% DPPC", p.wt),
                    &|x| x.selection.preferred_alpha,
                    alpha_levels(sweep.alphas()),
                    "(α band)",
                )
            })
            .collect(),
        note: note.clone(),
    }
    .save(&opts.out.join("fig2_predicted_shapes"))?;
    Figure {
        panels: panels
            .iter()
            .map(|p| {
                chart(
                    p,
                    format!("σ* below which petals win: {:.0} wt%", p.wt),
                    &|x| x.critical_line_energy_kt_per_nm.unwrap_or(0.0),
                    vec![0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0],
                    "kT/nm",
                )
            })
            .collect(),
        note: format!("σ* = 0: no shape has a lower elastic energy than the compact one. {note}"),
    }
    .save(&opts.out.join("fig2_critical_line_energy"))?;
    Ok(())
}

/// The report's text on the predicted Figure 2.
fn prediction_section(landscape: &EnergyLandscape, panels: &[Panel], t: &Tally) -> String {
    let phis = panels.first().map_or(String::new(), |p| {
        format!(
            "{}-{}",
            p.phis.first().copied().unwrap_or(f64::NAN),
            p.phis.last().copied().unwrap_or(f64::NAN)
        )
    });
    format!(
        "Each (composition, D, φs) cell of the Figure 2 tension grid with φs in the swept range ({phis}): the tension \
         τ at the moment φs is reached maps to the reduced volume at which the compact (α = {}) curve's Legendre \
         tension 3v̄ ∂e/∂v̄ · B/R² equals it, and the shapes are compared there by elastic + line energy (B = 25 kT, \
         σ = 1 kT/nm, the cell's D). σ* is the line energy below which some non-compact shape would win at the \
         same state. Nothing is fitted (`morphology::processing`; `fig2_predicted_shapes.csv`, \
         `fig2_predicted_shapes.png`, `fig2_critical_line_energy.png`).\n\n\
         - {cells} cells: {non_compact} predict a non-compact shape (α > {COMPACT_MAX_ALPHA}); {blank} cells have \
         no prediction (φs not reached by 22 °C, or a shape of the sweep lacks 3 converged v̄ next to that φs).\n\
         - {above} cells have a tension above every computed state's (the largest computed τR²/B is of order \
         {max_tau:.0}, while the largest cell's is {max_reduced_tension:.2e}): the cooling keeps the vesicles \
         taut, far closer to v̄ = 1 than a minimisation reaches, so these cells use the most inflated computed \
         state and understate the elastic drive to petal; {within} cells fall inside the computed range.\n\
         - σ* over the map: {sigma_lo:.2e}-{sigma_hi:.2e} kT/nm, against σ = 1 kT/nm: {factor}.\n\n\
         {}",
        landscape.alphas()[0],
        statements(panels),
        cells = t.cells,
        non_compact = t.non_compact,
        blank = t.blank,
        above = t.above,
        within = t.within,
        max_reduced_tension = t.max_reduced_tension,
        sigma_lo = t.sigma_lo,
        sigma_hi = t.sigma_hi,
        max_tau = largest_computed_tension(landscape),
        factor = if t.sigma_hi >= 1.0 {
            "in some cells petals would win at the paper's line energy".to_string()
        } else if t.sigma_hi > 0.0 {
            format!(
                "the line energy outweighs the elastic gain of petals by at least a factor {:.0} on this landscape",
                1.0 / t.sigma_hi
            )
        } else {
            "no shape has a lower elastic energy than the compact one anywhere".to_string()
        },
    )
}

/// The largest Legendre tension τR²/B on any compact (smallest-α) curve of the landscape.
fn largest_computed_tension(landscape: &EnergyLandscape) -> f64 {
    let a = landscape.alphas()[0];
    landscape
        .solid_area_fractions()
        .iter()
        .filter_map(|&phi| {
            let c = landscape.curve(a, phi)?;
            morphology::legendre::tension_along_curve(&c.reduced_volumes, &c.energies, phi)
                .ok()?
                .into_iter()
                .reduce(f64::max)
        })
        .fold(0.0, f64::max)
}
