//! Figure S4: the state diagram over v̄ and the reduced vesicle size R/(B/σ).

use morphology::{selection::Selection, LineEnergyScale};
use plotters::style::RGBColor;

use super::{alpha_levels, resolution_note, SweepData};
use crate::{
    engine::selections,
    error::XtaskError,
    figures::Options,
    output::Csv,
    plot::{Chart, Draw, Figure, Heatmap, Series},
    report::Report,
};

/// Figure S4: preferred shape over v̄ and the reduced size R/(B/σ), one panel per φs; and how much of the diagram
/// keeps the preferred shape of D = 30 µm when the size changes by a factor of two either way.
pub(in crate::figures) fn fig_s4(
    opts: &Options,
    d: &SweepData,
    report: &mut Report,
) -> Result<(), XtaskError> {
    let p = &d.profile;
    let base = LineEnergyScale::default();
    // log10 R/(B/σ) from 1 to 3.5 (R/(B/σ) = 10 to ~3000; the paper's D = 30 µm is 600).
    let logs: Vec<f64> = (0..=20).map(|k| 1.0 + 0.125 * k as f64).collect();
    let mut csv = Csv::new(&[
        "solid_area_fraction",
        "reduced_volume",
        "reduced_size",
        "preferred_alpha",
        "distinguishable",
    ]);
    let mut per_size: Vec<Vec<Selection>> = Vec::with_capacity(logs.len());
    for &l in &logs {
        let (s, _) = selections(&d.rows, p.alphas, &base.with_reduced_size(10f64.powf(l)))?;
        for x in &s {
            csv.row(&[
                x.solid_area_fraction,
                x.reduced_volume,
                10f64.powf(l),
                x.preferred_alpha,
                if x.distinguishable { 1.0 } else { 0.0 },
            ]);
        }
        per_size.push(s);
    }
    csv.write(&opts.out.join("figS4_state_diagram.csv"))?;
    let mut panels = Vec::new();
    let default_log = base.reduced_size().log10();
    for &phi in p.solid_area_fractions {
        let values: Vec<Vec<Option<f64>>> = p
            .reduced_volumes
            .iter()
            .map(|&v| {
                per_size
                    .iter()
                    .map(|s| {
                        s.iter()
                            .find(|x| x.solid_area_fraction == phi && x.reduced_volume == v)
                            .map(|x| x.preferred_alpha)
                    })
                    .collect()
            })
            .collect();
        let (v0, v1) = (
            p.reduced_volumes[0],
            p.reduced_volumes[p.reduced_volumes.len() - 1],
        );
        panels.push(Chart {
            title: format!("Figure S4: φs = {phi}"),
            x_label: "reduced volume v̄".into(),
            y_label: "log10 R/(B/σ)".into(),
            heatmap: Some(Heatmap {
                x: p.reduced_volumes.to_vec(),
                y: logs.clone(),
                values,
                levels: alpha_levels(p.alphas),
                unit: "(α band)".into(),
            }),
            series: vec![Series {
                label: "D = 30 µm".into(),
                points: vec![(v0, default_log), (v1, default_log)],
                color: RGBColor(255, 255, 255),
                draw: Draw::Dashed,
            }],
            legend_lower_right: true,
            ..Default::default()
        });
    }
    Figure {
        panels,
        note: format!(
            "B = 25 kT, σ = 1 kT/nm; R/(B/σ) = 600 is D = 30 µm (dashed). {}",
            resolution_note(d)
        ),
    }
    .save(&opts.out.join("figS4_state_diagram"))?;
    // Insensitivity: cells that keep the D = 30 µm choice for R/(B/σ) within a factor of two of 600.
    let (at_default, _) = selections(&d.rows, p.alphas, &base)?;
    let (mut same, mut cells) = (0, 0);
    for (s, &l) in per_size.iter().zip(&logs) {
        if (l - default_log).abs() > 2f64.log10() + 1e-9 {
            continue;
        }
        for x in s {
            if let Some(y) = at_default.iter().find(|y| {
                y.solid_area_fraction == x.solid_area_fraction
                    && y.reduced_volume == x.reduced_volume
            }) {
                cells += 1;
                if y.preferred_alpha == x.preferred_alpha {
                    same += 1;
                }
            }
        }
    }
    let compact_all = per_size
        .iter()
        .zip(&logs)
        .filter(|(s, _)| s.iter().all(|x| x.preferred_alpha == p.alphas[0]))
        .map(|(_, l)| 10f64.powf(*l))
        .fold(f64::INFINITY, f64::min);
    report.section(
        "Figure S4: state diagram over v̄ and R/(B/σ)",
        format!(
            "Insensitivity to the vesicle size (the SI): for R/(B/σ) within a factor of two of 600 (D = 15-60 µm), \
             {same}/{cells} (φs, v̄) cells keep the preferred shape of D = 30 µm. The compact shape wins everywhere in \
             the computed (φs, v̄) range from R/(B/σ) = {} on (`figS4_state_diagram.csv`).\n",
            if compact_all.is_finite() {
                format!("{compact_all:.0}")
            } else {
                "(never on this grid)".into()
            }
        ),
    );
    Ok(())
}
