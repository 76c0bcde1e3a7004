//! Figure 3: the elastic energy over v̄ per (α, φs) with its error bars, the mesh-convergence table, the trend
//! checks and the Legendre check of the tension.

use std::fmt::Write as _;

use super::{
    alpha_color, curve, error_mesh_at_inflation_limit, find, pass, resolution_note, SweepData,
    MESH_LIMITED,
};
use crate::{
    engine::Row,
    error::XtaskError,
    figures::Options,
    output::Csv,
    plot::{Chart, Draw, Figure, Series},
    report::Report,
};

/// The energy axis of one Figure 3 panel: from just below the lowest energy to the top of the highest error bar, but
/// at most twice the panel's median energy, so that the divergence near v̄ = 1 (E/8πB in the hundreds) does not
/// flatten the curves whose differences the figure is about. None for an empty panel (automatic range).
fn fig3_y_range(values: &[(f64, f64)]) -> Option<(f64, f64)> {
    let mut energies: Vec<f64> = values
        .iter()
        .map(|v| v.0)
        .filter(|e| e.is_finite())
        .collect();
    if energies.is_empty() {
        return None;
    }
    energies.sort_by(f64::total_cmp);
    let median = energies[energies.len() / 2];
    let lowest = energies[0];
    let top = values
        .iter()
        .map(|(e, err)| e + if err.is_finite() { *err } else { 0.0 })
        .filter(|v| v.is_finite())
        .fold(lowest, f64::max)
        .min(2.0 * median);
    let span = (top - lowest).max(1e-6 * lowest.abs().max(1.0));
    Some((lowest - 0.08 * span, top + 0.04 * span))
}

/// Figure 3: `fig3_elastic_energy.csv`, `fig3_mesh_convergence.csv`, the plot, the trend checks and the Legendre
/// check of the tension.
pub(in crate::figures) fn fig3(
    opts: &Options,
    d: &SweepData,
    report: &mut Report,
) -> Result<(), XtaskError> {
    let p = &d.profile;
    let mut csv = Csv::new(&[
        "alpha",
        "solid_area_fraction",
        "reduced_volume",
        "facets",
        "energy_over_8pi_b",
        "energy_error_estimate",
    ]);
    let mut conv = Csv::new(&[
        "alpha",
        "solid_area_fraction",
        "reduced_volume",
        "coarse_facets",
        "fine_facets",
        "coarse_energy_over_8pi_b",
        "fine_energy_over_8pi_b",
        "richardson_energy_over_8pi_b",
        "energy_error_estimate",
        "bending_fluid_over_8pi_b",
        "bending_solid_over_8pi_b",
        "strain_over_8pi_b",
    ]);
    for r in &d.rows {
        let q = r.point;
        csv.row(&[
            q.alpha,
            q.solid_area_fraction,
            q.reduced_volume,
            r.result.mesh_facets as f64,
            r.result.energy_over_8pi_b,
            r.result.energy_error_estimate,
        ]);
        conv.row(&[
            q.alpha,
            q.solid_area_fraction,
            q.reduced_volume,
            r.result.coarse_mesh_facets as f64,
            r.result.mesh_facets as f64,
            r.result.coarse_energy_over_8pi_b,
            r.result.energy_over_8pi_b,
            r.result.energy_richardson_over_8pi_b,
            r.result.energy_error_estimate,
            r.result.bending_fluid_over_8pi_b,
            r.result.bending_solid_over_8pi_b,
            r.result.strain_over_8pi_b,
        ]);
    }
    csv.write(&opts.out.join("fig3_elastic_energy.csv"))?;
    conv.write(&opts.out.join("fig3_mesh_convergence.csv"))?;
    let mut panels = Vec::new();
    let mut clipped = false;
    for (k, &phi) in p.solid_area_fractions.iter().enumerate() {
        let values: Vec<(f64, f64)> = d
            .rows
            .iter()
            .filter(|r| r.point.solid_area_fraction == phi)
            .map(|r| (r.result.energy_over_8pi_b, r.result.energy_error_estimate))
            .collect();
        let y_range = fig3_y_range(&values);
        clipped |= y_range.is_some_and(|(_, hi)| values.iter().any(|(e, err)| e + err > hi));
        let mut chart = Chart {
            title: format!("Figure 3{}: φs = {phi}", (b'A' + k as u8) as char),
            x_label: "reduced volume v̄".into(),
            y_label: "elastic energy E / 8πB".into(),
            legend_lower_right: false,
            y_range,
            ..Default::default()
        };
        for &alpha in p.alphas {
            let c = curve(&d.rows, alpha, phi);
            let color = alpha_color(p, alpha);
            chart.series.push(Series {
                label: format!("α = {alpha}"),
                points: c
                    .iter()
                    .map(|r| (r.point.reduced_volume, r.result.energy_over_8pi_b))
                    .collect(),
                color,
                draw: Draw::Line,
            });
            for r in &c {
                let (v, e, err) = (
                    r.point.reduced_volume,
                    r.result.energy_over_8pi_b,
                    r.result.energy_error_estimate,
                );
                // Error bar: a vertical segment E ± error.
                chart.series.push(Series {
                    label: String::new(),
                    points: vec![(v, e - err), (v, e + err)],
                    color,
                    draw: Draw::Line,
                });
                chart.series.push(Series {
                    label: String::new(),
                    points: vec![(v, e)],
                    color,
                    draw: Draw::Markers,
                });
            }
        }
        panels.push(chart);
    }
    let mut note = resolution_note(d);
    if clipped {
        note.push_str(
            " The energy axis stops at twice the panel's median energy: the divergence toward v̄ = 1 continues \
             off the top (values in fig3_elastic_energy.csv).",
        );
    }
    Figure { panels, note }.save(&opts.out.join("fig3_elastic_energy"))?;
    report.section(
        "Figure 3: trends checked on the computed energies",
        fig3_trends(d),
    );
    crate::figures::legendre_check::legendre_check(opts, d, report)?;
    Ok(())
}

/// The Figure 3 statements, checked on the data: E falls with α at every v̄; E rises with φs; the steep rise sets
/// in closer to v̄ = 1 for smaller φs (the slope at the top of the v̄ range grows with φs).
fn fig3_trends(d: &SweepData) -> String {
    let p = &d.profile;
    let e = |r: &Row| r.result.energy_over_8pi_b;
    let er = |r: &Row| r.result.energy_error_estimate;
    // (1) E(α) decreasing at each (φs, v̄).
    let (mut pairs, mut strict, mut beyond) = (0, 0, 0);
    let mut worst = 0.0f64;
    for &phi in p.solid_area_fractions {
        for &v in p.reduced_volumes {
            let c: Vec<&Row> = p
                .alphas
                .iter()
                .filter_map(|&a| find(&d.rows, a, phi, v))
                .collect();
            for w in c.windows(2) {
                pairs += 1;
                let rise = e(w[1]) - e(w[0]);
                if rise < 0.0 {
                    strict += 1;
                } else {
                    worst = worst.max(rise);
                    if rise > (er(w[0]).powi(2) + er(w[1]).powi(2)).sqrt() {
                        beyond += 1;
                    }
                }
            }
        }
    }
    let mut s = String::from(
        "| statement (paper, Figure 3) | check | measured | result |\n|---|---|---|---|\n",
    );
    let _ = writeln!(
        s,
        "| E falls with α at every v̄ | consecutive α pairs at equal (φs, v̄) | {strict}/{pairs} pairs decrease; {beyond} \
         rise by more than the combined error (largest rise {worst:.2e}) | {} |",
        pass(pairs > 0 && beyond == 0)
    );
    // (2) E(φs) increasing at each (α, v̄).
    let (mut pairs, mut strict, mut beyond) = (0, 0, 0);
    let mut least = f64::INFINITY;
    for &a in p.alphas {
        for &v in p.reduced_volumes {
            let c: Vec<&Row> = p
                .solid_area_fractions
                .iter()
                .filter_map(|&phi| find(&d.rows, a, phi, v))
                .collect();
            for w in c.windows(2) {
                pairs += 1;
                let rise = e(w[1]) - e(w[0]);
                least = least.min(rise);
                if rise > 0.0 {
                    strict += 1;
                } else if -rise > (er(w[0]).powi(2) + er(w[1]).powi(2)).sqrt() {
                    beyond += 1;
                }
            }
        }
    }
    let _ = writeln!(
        s,
        "| E rises with φs | consecutive φs pairs at equal (α, v̄) | {strict}/{pairs} pairs increase; {beyond} fall by \
         more than the combined error (smallest rise {least:.2e}) | {} |",
        pass(pairs > 0 && beyond == 0)
    );
    // (3) Steep rise toward v̄ = 1: the slope of the last v̄ interval is positive and larger than the first; and it
    // is smaller for smaller φs (the divergence sits closer to 1).
    let slope = |c: &[&Row], i: usize| {
        (e(c[i + 1]) - e(c[i])) / (c[i + 1].point.reduced_volume - c[i].point.reduced_volume)
    };
    let (mut curves, mut steep) = (0, 0);
    let (mut ordered, mut compared) = (0, 0);
    let mut detail = String::new();
    for &a in p.alphas {
        let mut tops = Vec::new();
        for &phi in p.solid_area_fractions {
            let c = curve(&d.rows, a, phi);
            if c.len() < 2 {
                continue;
            }
            let n = c.len() - 1;
            let top = slope(&c, n - 1);
            curves += 1;
            if top > 0.0 && (n < 2 || top > slope(&c, 0)) {
                steep += 1;
            }
            tops.push((phi, top));
        }
        for w in tops.windows(2) {
            compared += 1;
            if w[1].1 > w[0].1 {
                ordered += 1;
            }
        }
        if !tops.is_empty() {
            let list: Vec<String> = tops
                .iter()
                .map(|(phi, t)| format!("φs {phi}: {t:.1}"))
                .collect();
            let _ = write!(detail, "α {a}: {}; ", list.join(", "));
        }
    }
    let _ = writeln!(
        s,
        "| steep rise as v̄ → 1 | slope of the last v̄ interval > 0 and > slope of the first | {steep}/{curves} curves | {} |",
        pass(curves > 0 && steep == curves)
    );
    let _ = writeln!(
        s,
        "| the rise sets in closer to 1 for smaller φs | slope dE/dv̄ at the top of the range grows with φs at each α | \
         {ordered}/{compared} pairs ({detail}) | {} |",
        pass(compared > 0 && ordered == compared)
    );
    s.push_str(&divergence_check(d));
    s
}

/// The central statement of Figure 3: at the largest φs the compact shape's energy diverges toward v̄ = 1 (its
/// energy at the top v̄, less its error, is at least ten times its energy at the lowest v̄) while the most petaled
/// shape's stays finite (less than twice its lowest-v̄ energy, error included). Where the top points' error
/// meshes are at their inflation limit the check is made on the fine energies alone and reported as
/// [`MESH_LIMITED`].
fn divergence_check(d: &SweepData) -> String {
    let p = &d.profile;
    let (Some(&phi), Some(&compact), Some(&petaled)) = (
        p.solid_area_fractions.last(),
        p.alphas.first(),
        p.alphas.last(),
    ) else {
        return String::new();
    };
    let ends = |a: f64| {
        let c = curve(&d.rows, a, phi);
        Some((*c.first()?, *c.last()?)).filter(|_| c.len() >= 2)
    };
    let (measured, result) = match (ends(compact), ends(petaled)) {
        (Some((c0, c1)), Some((p0, p1))) => {
            let e = |r: &Row| r.result.energy_over_8pi_b;
            let er = |r: &Row| r.result.energy_error_estimate;
            let holds = |ec: f64, ep: f64| e(c1) - ec >= 10.0 * e(c0) && e(p1) + ep < 2.0 * e(p0);
            let limited = [c1, p1].iter().any(|r| error_mesh_at_inflation_limit(r));
            let result = if holds(er(c1), er(p1)) {
                pass(true)
            } else if limited && holds(0.0, 0.0) {
                MESH_LIMITED
            } else {
                pass(false)
            };
            (
                format!(
                    "α = {compact}: E/8πB = {:.3} at v̄ = {} → {:.3} ± {:.2} at v̄ = {}; α = {petaled}: {:.3} → \
                     {:.3} ± {:.2}; error meshes of {} and {} facets",
                    e(c0),
                    c0.point.reduced_volume,
                    e(c1),
                    er(c1),
                    c1.point.reduced_volume,
                    e(p0),
                    e(p1),
                    er(p1),
                    c1.result.coarse_mesh_facets,
                    p1.result.coarse_mesh_facets
                ),
                result,
            )
        }
        _ => ("an α has fewer than two v̄ points".into(), pass(false)),
    };
    format!(
        "| the compact shape's energy diverges toward v̄ = 1, the petaled one's does not (φs = {phi}) | E(α = {compact}) \
         at the top v̄, less its error, ≥ 10 × its lowest-v̄ value; E(α = {petaled}) plus its error < 2 × its \
         lowest-v̄ value | {measured} | {result} |\n"
    )
}

#[cfg(test)]
mod tests {
    use super::fig3_y_range;

    #[test]
    fn fig3_axis_keeps_ordinary_panels_whole_and_cuts_the_divergence() {
        // No divergence: the axis covers every error bar.
        let flat = [(1.03, 0.002), (1.02, 0.001), (1.01, 0.003)];
        let (lo, hi) = fig3_y_range(&flat).unwrap();
        assert!(lo < 1.01 && hi >= 1.032, "{lo} {hi}");
        // The compact curve's divergence (E/8πB = 324 at v̄ = 0.999) stops at twice the median.
        let diverging = [
            (1.05, 0.001),
            (1.06, 0.001),
            (1.13, 0.01),
            (2.5, 0.3),
            (324.0, 210.0),
        ];
        let (lo, hi) = fig3_y_range(&diverging).unwrap();
        assert!(
            lo < 1.05 && (2.0 * 1.13..2.0 * 1.13 * 1.1).contains(&hi),
            "{lo} {hi}"
        );
        assert!(fig3_y_range(&[]).is_none());
        assert!(fig3_y_range(&[(f64::NAN, 0.0)]).is_none());
    }
}
