//! Figure S5: the composite-vesicle meshing protocol of SI section 4 (flat top with the eq M1 outline, graded band,
//! solid facets inside), rendered for the seven-shape range of the paper.

use mesh::{composite_vesicle, CompositeSpec, Region};
use nalgebra::{Rotation3, Vector3};

use crate::{
    error::XtaskError,
    render::{save_row, SurfacePicture},
    report::Report,
};

use super::Options;

/// The file name of the Figure S5 mesh at α, φs, e.g. `figS5_alpha1.4_phi0.08.vtu`.
pub(super) fn s5_mesh_file(alpha: f64, phi: f64) -> String {
    format!("figS5_alpha{alpha:?}_phi{phi:?}.vtu")
}

/// The initial (unrelaxed) composite meshes for α = 1.0, 1.4, 2.1, 3.5 at φs = 0.08, coloured by phase, with the
/// facet counts and the checks of the protocol in the report; each mesh is also written as a `.vtu` file
/// ([`s5_mesh_file`]) with the fields of [`crate::mesh_out`].
pub(super) fn fig_s5(opts: &Options, report: &mut Report) -> Result<(), XtaskError> {
    let alphas = [1.0, 1.4, 2.1, 3.5];
    let phi = 0.08;
    let mut meshes = Vec::new();
    let mut rows = String::from(
        "| α | facets | solid facets | min angle at outline (°) | solid flat: max |z| | boundary on eq M1 |\n|---|---|---|---|---|---|\n",
    );
    for &alpha in &alphas {
        let cm = composite_vesicle(&CompositeSpec::new(alpha, phi, 1200))
            .map_err(|e| XtaskError::Compute(format!("Figure S5 mesh α = {alpha}: {e}")))?;
        let s = &cm.surface;
        let solid: Vec<usize> = (0..s.n_facets())
            .filter(|&f| s.regions()[f] == Region::Solid)
            .collect();
        let touching: Vec<usize> = (0..s.n_facets())
            .filter(|&f| {
                s.triangles()[f]
                    .iter()
                    .any(|&v| s.vertex_classes()[v as usize] == mesh::VertexClass::Boundary)
            })
            .collect();
        let zmax = solid
            .iter()
            .flat_map(|&f| s.triangles()[f])
            .map(|v| s.positions()[v as usize].z.abs())
            .fold(0.0f64, f64::max);
        let on_outline = cm
            .boundary_loop
            .iter()
            .map(|&v| {
                let p = s.positions()[v as usize];
                let (r, th) = (p.x.hypot(p.y), p.y.atan2(p.x));
                (r - cm.outline.radius(th)).abs()
            })
            .fold(0.0f64, f64::max);
        rows.push_str(&format!(
            "| {alpha} | {} | {} | {:.1} | {:.1e} | {:.1e} |\n",
            s.n_facets(),
            solid.len(),
            s.min_angle_of(touching).to_degrees(),
            zmax,
            on_outline
        ));
        // The mesh itself, for ParaView and meshio (its flat top is the solid's unstrained reference).
        let setup = crate::mesh_out::ElasticSetup {
            reference: cm.reference_positions.clone(),
            parameters: elastic::Parameters::default(),
        };
        crate::mesh_out::write(
            &opts.out.join(s5_mesh_file(alpha, phi)),
            s,
            &elastic::flatten(s.positions()),
            &setup,
        )?;
        meshes.push(cm);
    }
    let fields: Vec<Vec<f64>> = meshes
        .iter()
        .map(|cm| {
            cm.surface
                .vertex_classes()
                .iter()
                .map(|c| match c {
                    mesh::VertexClass::SolidInterior => 0.8,
                    mesh::VertexClass::Boundary => 0.0,
                    mesh::VertexClass::Fluid => -0.45,
                })
                .collect()
        })
        .collect();
    let boundary: Vec<Vec<[u32; 2]>> = meshes
        .iter()
        .map(|cm| {
            let l = &cm.boundary_loop;
            (0..l.len()).map(|i| [l[i], l[(i + 1) % l.len()]]).collect()
        })
        .collect();
    // Seen from above and slightly to the side, so that the flat top and the outline are both visible.
    let view = Rotation3::from_axis_angle(&Vector3::x_axis(), -0.5);
    let pictures: Vec<SurfacePicture> = meshes
        .iter()
        .zip(&fields)
        .zip(&boundary)
        .zip(alphas)
        .map(|(((cm, f), b), alpha)| SurfacePicture {
            positions: cm.surface.positions(),
            triangles: cm.surface.triangles(),
            field: f,
            range: 1.0,
            lines: b,
            title: format!("α = {alpha}, φs = {phi}: {} facets", cm.surface.n_facets()),
            field_label: "fluid (blue) | boundary | solid (red)".into(),
            view,
            wireframe: true,
        })
        .collect();
    save_row(&pictures, &opts.out.join("figS5_composite_meshes"))?;
    report.section(
        "Figure S5: composite-vesicle meshes (SI section 4, steps 1-4)",
        format!(
            "Unrelaxed meshes: flat top (the unstrained solid reference), hemispherical bottom, outline of eq M1 \
             with a graded band, solid facets inside. The meshes are in {} (VTK XML, for ParaView or meshio).\n\n{rows}",
            alphas.map(|a| format!("`{}`", s5_mesh_file(a, phi))).join(", ")
        ),
    );
    Ok(())
}
