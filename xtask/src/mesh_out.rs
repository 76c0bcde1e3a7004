//! Relaxed vesicle meshes written for ParaView, meshio and other tools: the scenes' `--mesh-out` and the mesh
//! files of `reproduce-figures` (Figures S3 and S5).
//!
//! Every file carries the mesh's labels (`vertex_class` per vertex: 0 fluid, 1 boundary, 2 solid interior;
//! `region` per facet: 0 fluid, 1 solid) and the per-vertex fields of [`VERTEX_FIELDS`]: curvatures and the
//! bending and strain energy densities of eqs M2, M3 (S6A, S6B) from [`elastic::diagnostics::vertex_densities`].
//! Positions are written in units of R (the total area is 4πR²), energies in units of the bending modulus B.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::error::XtaskError;

/// The formats written, by extension: VTK XML (the default), legacy VTK, PLY.
pub const FORMATS: [&str; 3] = ["vtu", "vtk", "ply"];

/// Extensions of mesh formats that are not written; a `--mesh-out` path ending in one is refused rather than
/// given a second extension.
const NOT_WRITTEN: [&str; 9] = [
    "stl", "obj", "off", "msh", "vtp", "fe", "gltf", "glb", "xdmf",
];

/// The rule of `--mesh-out`, as the error message states it.
pub const VALID: &str = "the relaxed mesh is written as VTK XML (`.vtu`, the default: a name without one of the \
                         extensions below gets `.vtu`), legacy VTK (`.vtk`; both open in ParaView) or PLY (`.ply`)";

/// The per-vertex fields, in file order, with their meaning and unit.
pub const VERTEX_FIELDS: [(&str, &str); 5] = [
    (
        "mean_curvature_per_r",
        "mean curvature H (cotangent Laplacian), 1/R",
    ),
    (
        "gaussian_curvature_per_r2",
        "Gaussian curvature K: angle deficit over a third of the vertex's star area, 1/R²",
    ),
    ("angle_deficit_rad", "angle deficit 2π − Σ angles, radians"),
    (
        "bending_energy_density_b_per_r2",
        "bending energy density (B/2)(2H)² of eqs M2, M3 (star_perp discretisation), B/R²",
    ),
    (
        "strain_energy_density_b_per_r2",
        "strain energy density of eq M2 (linear elastic, against the flat reference), B/R²; 0 in the fluid",
    ),
];

/// The file `--mesh-out PATH` writes: `PATH` itself when it ends in `.vtu`, `.vtk` or `.ply`; `PATH.vtu` when it
/// has no extension or one that names no mesh format; `None` for a mesh format that is not written (`.stl`,
/// `.obj`, ...).
///
/// ```
/// use std::path::Path;
/// use xtask::mesh_out::resolve;
/// assert_eq!(resolve(Path::new("out/relaxed")).unwrap(), Path::new("out/relaxed.vtu"));
/// assert_eq!(resolve(Path::new("run.v2")).unwrap(), Path::new("run.v2.vtu"));
/// assert_eq!(resolve(Path::new("relaxed.ply")).unwrap(), Path::new("relaxed.ply"));
/// assert_eq!(resolve(Path::new("relaxed.stl")), None);
/// ```
pub fn resolve(path: &Path) -> Option<PathBuf> {
    let ext = path
        .extension()
        .and_then(|x| x.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some(e) if FORMATS.contains(&e) => Some(path.to_path_buf()),
        Some(e) if NOT_WRITTEN.contains(&e) => None,
        _ => {
            let mut name = path.as_os_str().to_os_string();
            name.push(".vtu");
            Some(PathBuf::from(name))
        }
    }
}

/// What the energy densities are measured against: the flat reference positions of the solid (one per vertex;
/// fluid entries unused) and the elastic parameters of the relaxed state.
#[derive(Debug, Clone)]
pub struct ElasticSetup {
    /// Reference (unstrained) positions, one per vertex.
    pub reference: Vec<Vector3<f64>>,
    /// B, Y, ν and the bending discretisation of the relaxed state.
    pub parameters: elastic::Parameters,
}

/// A surface scaled to R = 1 with its per-vertex fields (named as in [`VERTEX_FIELDS`]).
#[derive(Debug, Clone)]
pub struct MeshFields {
    /// The relaxed surface, positions in units of R = √(A/4π).
    pub surface: mesh::Surface,
    /// One vector per entry of [`VERTEX_FIELDS`], one value per vertex.
    pub vertex: Vec<Vec<f64>>,
}

/// The relaxed surface (`surface`'s topology at the flat coordinates `x`) scaled to R = 1, with its curvatures
/// and energy densities ([`elastic::diagnostics::vertex_densities`], converted to units of R: a density times R²,
/// a curvature times R).
///
/// ```
/// let s = mesh::icosphere(3).unwrap();
/// let setup = xtask::mesh_out::ElasticSetup {
///     reference: s.positions().to_vec(),
///     parameters: elastic::Parameters::default(),
/// };
/// // A sphere of radius 2: after scaling to R = 1, H = 1 and (B/2)(2H)² = 2 on average.
/// let x: Vec<f64> = elastic::flatten(s.positions()).iter().map(|c| 2.0 * c).collect();
/// let m = xtask::mesh_out::mesh_fields(&s, &x, &setup).unwrap();
/// let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
/// assert!((m.surface.area() - 4.0 * std::f64::consts::PI).abs() < 1e-12);
/// assert!((mean(&m.vertex[0]) - 1.0).abs() < 0.01);
/// assert!((mean(&m.vertex[3]) - 2.0).abs() < 0.02);
/// ```
pub fn mesh_fields(
    surface: &mesh::Surface,
    x: &[f64],
    setup: &ElasticSetup,
) -> Result<MeshFields, XtaskError> {
    let fail = |e: String| XtaskError::Compute(format!("mesh fields: {e}"));
    let positions: Vec<Vector3<f64>> = x
        .chunks_exact(3)
        .map(|c| Vector3::new(c[0], c[1], c[2]))
        .collect();
    let mut relaxed = surface.clone();
    relaxed
        .set_positions(&positions)
        .map_err(|e| fail(e.to_string()))?;
    let model = elastic::Model::new(&relaxed, &setup.reference, &setup.parameters)
        .map_err(|e| fail(e.to_string()))?;
    let d = elastic::diagnostics::vertex_densities(&relaxed, &model, x)
        .map_err(|e| fail(e.to_string()))?;
    let r = (relaxed.area() / (4.0 * std::f64::consts::PI)).sqrt();
    let scaled: Vec<Vector3<f64>> = positions.iter().map(|p| p / r).collect();
    relaxed
        .set_positions(&scaled)
        .map_err(|e| fail(e.to_string()))?;
    let times = |v: Vec<f64>, k: f64| v.into_iter().map(|y| y * k).collect();
    let vertex = vec![
        relaxed.mean_curvature_cotangent(),
        times(d.gaussian_curvature, r * r),
        relaxed.angle_deficits(),
        times(d.bending, r * r),
        times(d.strain, r * r),
    ];
    Ok(MeshFields {
        surface: relaxed,
        vertex,
    })
}

/// Writes the relaxed surface with its labels and [`VERTEX_FIELDS`] to `path` (format by extension, see
/// [`FORMATS`]; the path is used as given, [`resolve`] it first), atomically.
///
/// ```
/// let s = mesh::icosphere(2).unwrap();
/// let setup = xtask::mesh_out::ElasticSetup {
///     reference: s.positions().to_vec(),
///     parameters: elastic::Parameters::default(),
/// };
/// let path = std::env::temp_dir().join(format!("mesh-out-doc-{}.vtu", std::process::id()));
/// xtask::mesh_out::write(&path, &s, &elastic::flatten(s.positions()), &setup).unwrap();
/// let text = std::fs::read_to_string(&path).unwrap();
/// assert!(text.contains(r#"Name="strain_energy_density_b_per_r2""#));
/// std::fs::remove_file(&path).unwrap();
/// ```
pub fn write(
    path: &Path,
    surface: &mesh::Surface,
    x: &[f64],
    setup: &ElasticSetup,
) -> Result<(), XtaskError> {
    let m = mesh_fields(surface, x, setup)?;
    let point: Vec<mesh::io::Field> = VERTEX_FIELDS
        .iter()
        .zip(&m.vertex)
        .map(|((name, _), values)| mesh::io::Field { name, values })
        .collect();
    let mut buf = Vec::new();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let written = match ext.as_deref() {
        Some("vtu") => mesh::io::write_vtu(&mut buf, &m.surface, &point, &[]),
        Some("vtk") => mesh::io::write_vtk(&mut buf, &m.surface, &point, &[]),
        Some("ply") => mesh::io::write_ply(&mut buf, &m.surface, &point, &[]),
        _ => {
            return Err(XtaskError::Io {
                path: path.display().to_string(),
                message: format!("not a mesh file: {VALID}"),
            })
        }
    };
    written.map_err(|e| XtaskError::Io {
        path: path.display().to_string(),
        message: format!("cannot write the mesh: {e}"),
    })?;
    crate::output::write_atomic(path, &buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The strain density integrates back to the strain energy of eq M2: Σ_v ρ_v A_v/3 = E_strain (R = 1 for a
    /// composite mesh), and it is zero on the fluid and on the unstrained reference.
    #[test]
    fn strain_density_integrates_to_the_strain_energy() {
        let cm = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.4, 0.08, 800)).unwrap();
        let setup = ElasticSetup {
            reference: cm.reference_positions.clone(),
            parameters: elastic::Parameters {
                young_modulus: 1e4,
                ..Default::default()
            },
        };
        let flat = elastic::flatten(cm.surface.positions());
        let m = mesh_fields(&cm.surface, &flat, &setup).unwrap();
        assert!(m.vertex[4].iter().all(|&e| e.abs() < 1e-20), "reference");
        // Stretch the solid by 1 % in x (the fluid follows): R changes by much less than 1 %.
        let strained: Vec<Vector3<f64>> = cm
            .surface
            .positions()
            .iter()
            .map(|p| Vector3::new(1.01 * p.x, p.y, p.z))
            .collect();
        let x = elastic::flatten(&strained);
        let mut s = cm.surface.clone();
        s.set_positions(&strained).unwrap();
        let model = elastic::Model::new(&s, &setup.reference, &setup.parameters).unwrap();
        let energy = elastic::diagnostics::energy_split(&s, &model, &x).unwrap();
        let m = mesh_fields(&cm.surface, &x, &setup).unwrap();
        let mut star = vec![0.0; s.n_vertices()];
        mesh::geometry::vertex_star_areas(m.surface.positions(), m.surface.topology(), &mut star);
        let integral: f64 = m.vertex[4]
            .iter()
            .zip(&star)
            .map(|(e, a)| e * a / 3.0)
            .sum();
        // The density is per R² and the star areas are in R², so the integral is the energy whatever R is.
        assert!(energy.strain > 0.0);
        assert!(
            (integral - energy.strain).abs() < 1e-9 * energy.strain,
            "{integral} vs {}",
            energy.strain
        );
        for (v, c) in m.surface.vertex_classes().iter().enumerate() {
            if *c == mesh::VertexClass::Fluid {
                assert_eq!(m.vertex[4][v], 0.0);
            }
        }
        // And the bending density integrates to the bending energy.
        let bending: f64 = m.vertex[3]
            .iter()
            .zip(&star)
            .map(|(e, a)| e * a / 3.0)
            .sum();
        let total = energy.fluid_bending + energy.solid_bending;
        assert!(
            (bending - total).abs() < 1e-9 * total,
            "{bending} vs {total}"
        );
    }

    #[test]
    fn each_format_is_written_with_every_field() {
        let s = mesh::icosphere(2).unwrap();
        let setup = ElasticSetup {
            reference: s.positions().to_vec(),
            parameters: elastic::Parameters::default(),
        };
        let dir = std::env::temp_dir().join(format!("mesh-out-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for ext in FORMATS {
            let path = dir.join(format!("sphere.{ext}"));
            write(&path, &s, &elastic::flatten(s.positions()), &setup).unwrap();
            let text = std::fs::read_to_string(&path).unwrap();
            for (name, _) in VERTEX_FIELDS {
                assert!(text.contains(name), "{ext}: {name}");
            }
        }
        let bad = write(
            &dir.join("sphere.stl"),
            &s,
            &elastic::flatten(s.positions()),
            &setup,
        );
        assert!(matches!(bad, Err(XtaskError::Io { .. })));
        assert!(!dir.join("sphere.stl").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
