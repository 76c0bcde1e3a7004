#![doc = include_str!("../README.md")]
// Index loops over small fixed-size blocks read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

pub mod diagnostics;
pub mod error;
pub mod evolver;
pub mod functional;
pub mod kernels;
pub mod model;
pub mod pattern;
pub mod terms;

pub use error::{ElasticError, Result};
pub use functional::Functional;
pub use kernels::star::StarKind;
pub use model::{flatten, region_facets, Model, Parameters};
pub use pattern::{HessianPattern, HessianSink, Stencils};
pub use terms::area::{EnclosedVolume, FacetArea};
pub use terms::bending::BendingEnergy;
pub use terms::line::LineEnergy;
pub use terms::strain::StrainEnergy;
pub use terms::total::Total;

/// Default Poisson ratio `ν = 0.4` (SI, "Elastic energy").
pub const DEFAULT_POISSON: f64 = 0.4;

/// Default dimensionless thickness `t/R = √(B/Y)/R = 10⁻⁴` (SI, "Elastic energy").
pub const DEFAULT_THICKNESS: f64 = 1e-4;

/// 2D Young's modulus from the dimensionless thickness: `Y = B / (t/R · R)²`.
///
/// ```
/// let y = elastic::young_from_thickness(1.0, 1.0, elastic::DEFAULT_THICKNESS).unwrap();
/// assert!((y - 1e8).abs() < 1e-6);
/// ```
pub fn young_from_thickness(bending_modulus: f64, radius: f64, thickness: f64) -> Result<f64> {
    for (name, v) in [
        ("bending_modulus", bending_modulus),
        ("radius", radius),
        ("thickness", thickness),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ElasticError::Parameter {
                name,
                value: v,
                valid: "finite and > 0",
            });
        }
    }
    let t = thickness * radius;
    Ok(bending_modulus / (t * t))
}
