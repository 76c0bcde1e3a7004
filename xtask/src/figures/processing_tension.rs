//! Figure 2 predicted at fixed tension: each cell's shapes compared by G = E_el + τA + σP at the cell's tension, every
//! shape at its own reduced volume ([`morphology::fixed_tension`]), with no cell clamped: a tension that some shape's
//! computed curve does not reach leaves the cell "not computed", with the reason in the CSV.

use morphology::{
    fixed_tension::{predict_shape_at_tension, TensionPrediction},
    processing::EnergyLandscape,
    MorphologyError,
};
use tension::products::Figure2Grid;

use crate::{error::XtaskError, output::write_atomic, plot::Figure, report::Report};

use super::{
    morphology_figures::{alpha_levels, SweepData},
    processing_figures::{chart, panels_over, statements, Panel},
    Options,
};

/// One cell of the grid with its outcome.
struct Cell {
    wt: f64,
    diameter_um: f64,
    phi: f64,
    tension_mn_per_m: f64,
    outcome: Result<TensionPrediction, MorphologyError>,
}

/// Figure 2 at fixed tension: `fig2_tension_predicted_shapes.{csv,png,svg}` and a report section.
pub(super) fn fig2_at_tension(
    opts: &Options,
    sweep: &SweepData,
    grids: &[Figure2Grid],
    report: &mut Report,
) -> Result<(), XtaskError> {
    let landscape = EnergyLandscape::new(&sweep.energy_points())
        .map_err(|e| XtaskError::Compute(format!("Figure 2 at fixed tension: {e}")))?;
    let (panels, cells) = predictions(&landscape, grids)?;
    write_atomic(
        &opts.out.join("fig2_tension_predicted_shapes.csv"),
        &table(&cells)?,
    )?;
    Figure {
        panels: panels
            .iter()
            .map(|p| {
                chart(
                    p,
                    format!("Figure 2 at fixed tension: {:.0} wt% DPPC", p.wt),
                    &|x: &TensionPrediction| x.selection.preferred_alpha,
                    alpha_levels(sweep.alphas()),
                    "(α band)",
                )
            })
            .collect(),
        note: format!(
            "each shape at its own v̄ under the cell's τ (G = E + τA + σP); blank: not computed (τ beyond the \
             computed curves). {}",
            sweep.note()
        ),
    }
    .save(&opts.out.join("fig2_tension_predicted_shapes"))?;
    report.section(
        "Figure 2, predicted at fixed tension: each shape at its own inflation",
        section(&panels, &cells),
    );
    Ok(())
}

/// Every cell of the grids with φs in the swept range and a tension, predicted or refused.
fn predictions(
    landscape: &EnergyLandscape,
    grids: &[Figure2Grid],
) -> Result<(Vec<Panel<TensionPrediction>>, Vec<Cell>), XtaskError> {
    let mut cells = Vec::new();
    let panels = panels_over(landscape, grids, |g, d, phi, tau, scale| {
        let Some(tau) = tau else { return Ok(None) };
        let outcome = predict_shape_at_tension(landscape, phi, tau, scale);
        let prediction = outcome.as_ref().ok().cloned();
        cells.push(Cell {
            wt: g.dppc_wt_percent,
            diameter_um: d,
            phi,
            tension_mn_per_m: tau,
            outcome,
        });
        Ok(prediction)
    })?;
    Ok((panels, cells))
}

/// The CSV: one row per cell; the decision columns are empty where the cell was not computed, and `reason` says why.
fn table(cells: &[Cell]) -> Result<Vec<u8>, XtaskError> {
    let io = |e: csv::Error| XtaskError::Io {
        path: "fig2_tension_predicted_shapes.csv".into(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "dppc_wt_percent",
        "diameter_um",
        "solid_area_fraction",
        "tension_mn_per_m",
        "reduced_tension",
        "computed",
        "preferred_alpha",
        "preferred_reduced_volume",
        "compact_reduced_volume",
        "distinguishable",
        "margin_over_8pi_b",
        "critical_line_energy_kt_per_nm",
        "reason",
    ])
    .map_err(io)?;
    let num = |x: f64| format!("{x}");
    for c in cells {
        let head = [c.wt, c.diameter_um, c.phi, c.tension_mn_per_m].map(num);
        let rest: Vec<String> = match &c.outcome {
            Ok(p) => {
                let preferred = p
                    .states
                    .iter()
                    .find(|s| s.alpha == p.selection.preferred_alpha)
                    .map_or(String::new(), |s| num(s.reduced_volume));
                vec![
                    num(p.reduced_tension),
                    "1".into(),
                    num(p.selection.preferred_alpha),
                    preferred,
                    num(p.states[0].reduced_volume),
                    if p.selection.distinguishable {
                        "1"
                    } else {
                        "0"
                    }
                    .into(),
                    p.selection.margin_over_8pi_b.map_or(String::new(), num),
                    p.critical_line_energy_kt_per_nm.map_or(String::new(), num),
                    String::new(),
                ]
            }
            Err(e) => {
                let reduced = match e {
                    MorphologyError::TensionNotComputed {
                        reduced_tension, ..
                    } => num(*reduced_tension),
                    _ => String::new(),
                };
                let mut r = vec![reduced, "0".into()];
                r.extend(std::iter::repeat_n(String::new(), 6));
                r.push(e.to_string());
                r
            }
        };
        w.write_record(head.iter().chain(&rest)).map_err(io)?;
    }
    w.into_inner().map_err(|e| XtaskError::Io {
        path: "fig2_tension_predicted_shapes.csv".into(),
        message: e.to_string(),
    })
}

/// The report's text: how many cells were computed, how far the computed curves reach against the cells' tensions,
/// and the paper's statements on the computed cells.
fn section(panels: &[Panel<TensionPrediction>], cells: &[Cell]) -> String {
    let computed = cells.iter().filter(|c| c.outcome.is_ok()).count();
    let (mut need_lo, mut need_hi, mut reach_hi) = (f64::INFINITY, 0.0f64, 0.0f64);
    for c in cells {
        if let Err(MorphologyError::TensionNotComputed {
            reduced_tension,
            reachable,
            ..
        }) = &c.outcome
        {
            need_lo = need_lo.min(*reduced_tension);
            need_hi = need_hi.max(*reduced_tension);
            reach_hi = reach_hi.max(reachable.1);
        }
    }
    let refused = cells.len() - computed;
    let other = cells
        .iter()
        .filter(|c| {
            matches!(&c.outcome, Err(e) if !matches!(e, MorphologyError::TensionNotComputed { .. }))
        })
        .count();
    let mut s = format!(
        "The same grid as the section above, decided the way the membrane does: the cell's tension is held, every α \
         takes the reduced volume at which its own curve's Legendre tension balances it, and the shapes are compared \
         by G + σP = E_el + τA + σP (`morphology::fixed_tension`; `fig2_tension_predicted_shapes.csv`, \
         `fig2_tension_predicted_shapes.png`). No cell is clamped to the nearest computed state.\n\n\
         - {} cells with a tension: {computed} computed, {refused} not computed",
        cells.len()
    );
    if refused > other {
        s.push_str(&format!(
            " ({} of them because their τR²/B, {need_lo:.2e}-{need_hi:.2e}, lies beyond what some shape's computed \
             curve reaches (at most {reach_hi:.2e}): the cooled vesicles are more inflated than the sweep's states; \
             the reason of each is in the CSV)",
            refused - other
        ));
    }
    if other > 0 {
        s.push_str(&format!("; {other} for another reason (in the CSV)"));
    }
    s.push_str(".\n");
    if computed == 0 {
        s.push_str(
            "- With no computed cell there is nothing to compare with the paper's statements: the tensions of cooled \
             vesicles need states closer to v̄ = 1 than these meshes reach (`[prediction]` scenes relax each shape \
             at the tension directly and flag meshes at their inflation limit).\n",
        );
        return s;
    }
    s.push_str("\nThe paper's statements on the computed cells:\n\n");
    s.push_str(&statements(panels));
    s
}
