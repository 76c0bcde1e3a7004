//! Figure S3: two relaxed meshes coloured by mean and by Gaussian curvature.

use std::fmt::Write as _;

use minimize::{relax_composite, Protocol};
use morphology::sweep::SweepPoint;
use nalgebra::{Rotation3, Vector3};

use super::{FULL, QUICK};
use crate::{
    engine::{PointSettings, POISSON_RATIO},
    error::XtaskError,
    figures::Options,
    render::{save_row, SurfacePicture},
    report::Report,
};

/// Figure S3: relaxed meshes (α = 1 and the profile's largest α, 3.5 with `--full`, at φs = 0.08, v̄ = 0.99)
/// coloured by mean and by Gaussian curvature.
pub(in crate::figures) fn fig_s3(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    let profile = if opts.full { FULL } else { QUICK };
    let settings = PointSettings {
        thickness_over_radius: profile.thickness_over_radius,
        poisson_ratio: POISSON_RATIO,
        coarse_facets: profile.coarse_facets,
    };
    let mut relaxed = Vec::new();
    for alpha in [profile.alphas[0], profile.alphas[profile.alphas.len() - 1]] {
        let point = SweepPoint {
            alpha,
            solid_area_fraction: 0.08,
            reduced_volume: 0.99,
            facets: profile.facets,
        };
        let protocol = Protocol::new(
            mesh::CompositeSpec::new(alpha, 0.08, profile.facets),
            settings.thickness_over_radius,
            settings.poisson_ratio,
            point.reduced_volume,
        );
        let r = relax_composite(&protocol, &mut |_| {})
            .map_err(|e| XtaskError::Compute(format!("Figure S3, α = {alpha}: {e}")))?;
        let mut s = r.mesh.surface.clone();
        let pos: Vec<Vector3<f64>> = r
            .outcome
            .state
            .x
            .chunks_exact(3)
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect();
        s.set_positions(&pos)
            .map_err(|e| XtaskError::Compute(format!("Figure S3: {e}")))?;
        let h = s.mean_curvature_cotangent();
        let deficits = s.angle_deficits();
        let mut star = vec![0.0; s.n_vertices()];
        mesh::geometry::vertex_star_areas(s.positions(), s.topology(), &mut star);
        // Pointwise K = angle deficit / (star area / 3).
        let k: Vec<f64> = deficits
            .iter()
            .zip(&star)
            .map(|(d, a)| if *a > 0.0 { 3.0 * d / a } else { 0.0 })
            .collect();
        let setup = crate::mesh_out::ElasticSetup {
            reference: r.mesh.reference_positions.clone(),
            parameters: elastic::Parameters {
                young_modulus: r.young_modulus,
                poisson_ratio: settings.poisson_ratio,
                ..elastic::Parameters::default()
            },
        };
        let vtu = format!("figS3_alpha{alpha:?}_phi0.08.vtu");
        crate::mesh_out::write(
            &opts.out.join(vtu),
            &r.mesh.surface,
            &r.outcome.state.x,
            &setup,
        )?;
        let l = &r.mesh.boundary_loop;
        let lines: Vec<[u32; 2]> = (0..l.len()).map(|i| [l[i], l[(i + 1) % l.len()]]).collect();
        relaxed.push((alpha, s, h, k, lines, r.report));
    }
    // Colour ranges: the 98th percentile of |field| over both meshes, so a few vertices at the outline do not wash
    // the picture out.
    let h_range = percentile_abs(relaxed.iter().map(|r| r.2.as_slice()), 0.98);
    let k_range = percentile_abs(relaxed.iter().map(|r| r.3.as_slice()), 0.98);
    let view = Rotation3::from_axis_angle(&Vector3::x_axis(), -0.6);
    let mut pictures = Vec::new();
    let mut rows = String::from(
        "| α | facets | E/8πB | ∫_solid K dA | max |H| | max |K| |\n|---|---|---|---|---|---|\n",
    );
    for (alpha, s, h, k, lines, rep) in &relaxed {
        let _ = writeln!(
            rows,
            "| {alpha} | {} | {:.4} | {:.3e} | {:.3} | {:.3} |",
            s.n_facets(),
            rep.energy_over_8pi_b,
            rep.solid_gaussian_curvature,
            h.iter().fold(0.0f64, |m, x| m.max(x.abs())),
            k.iter().fold(0.0f64, |m, x| m.max(x.abs()))
        );
        for (field, range, label, name) in [
            (h, h_range, "mean curvature H (1/R)", "H"),
            (k, k_range, "Gaussian curvature K (1/R²)", "K"),
        ] {
            pictures.push(SurfacePicture {
                positions: s.positions(),
                triangles: s.triangles(),
                field,
                range,
                lines,
                title: format!("α = {alpha}, φs = 0.08, v̄ = 0.99: {name}"),
                field_label: label.into(),
                view,
                wireframe: false,
            });
        }
    }
    save_row(&pictures, &opts.out.join("figS3_curvature"))?;
    report.section(
        "Figure S3: relaxed meshes coloured by curvature",
        format!(
            "`figS3_curvature.png`: {} profile (t/R = {:e}, target {} facets), solid inside the black outline. A \
             spherical cap of the solid's area would carry ∫K dA = 4π φs = {:.3}; the relaxed solids carry {} of \
             it, the rest is expelled into the fluid.\n\n{rows}",
            profile.name,
            profile.thickness_over_radius,
            profile.facets,
            4.0 * std::f64::consts::PI * 0.08,
            relaxed
                .iter()
                .map(|r| format!(
                    "{:.0}% (α = {})",
                    100.0 * r.5.solid_gaussian_curvature / (4.0 * std::f64::consts::PI * 0.08),
                    r.0
                ))
                .collect::<Vec<_>>()
                .join(" and ")
        ),
    );
    Ok(())
}

/// The `q` quantile of |x| over several fields (1 if they are empty).
fn percentile_abs<'a>(fields: impl Iterator<Item = &'a [f64]>, q: f64) -> f64 {
    let mut all: Vec<f64> = fields.flat_map(|f| f.iter().map(|x| x.abs())).collect();
    if all.is_empty() {
        return 1.0;
    }
    all.sort_by(f64::total_cmp);
    all[((q * (all.len() - 1) as f64) as usize).min(all.len() - 1)]
}
