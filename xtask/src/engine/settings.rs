//! The settings of a composite-vesicle sweep that change its values, as the settings columns of its results file
//! (`morphology::sweep::SweepOptions::settings`): a rerun with any of them changed computes its points again instead
//! of serving the old rows.

use super::point::PointSettings;

/// Version of the per-point computation ([`super::coarse_state`] and [`super::finish_point`]: two resolutions,
/// the outline scaling of the coarse mesh, the warm starts along the chain and from the coarse to the fine mesh,
/// the error estimate). Raise it when that code changes its values; the protocol's own defaults are covered by
/// [`protocol_fingerprint`]. Version 1 started every relaxation cold; version 2 had no secant predictor and
/// no half-turn continuation.
pub const SWEEP_PROTOCOL_VERSION: f64 = 3.0;

/// A 48-bit FNV-1a hash (exact as an `f64`) of the relaxation protocol's every default (stages, tolerances,
/// Hessian choice, mesh defaults) at the given t/R and ν, so that a change of a default changes the rows' identity.
///
/// ```
/// let a = xtask::engine::protocol_fingerprint(1e-4, 0.4);
/// assert_eq!(a, xtask::engine::protocol_fingerprint(1e-4, 0.4));
/// assert_ne!(a, xtask::engine::protocol_fingerprint(1e-4, 0.3));
/// assert!(a < 2f64.powi(48) && a.fract() == 0.0);
/// ```
pub fn protocol_fingerprint(thickness_over_radius: f64, poisson_ratio: f64) -> f64 {
    let protocol = minimize::Protocol::new(
        mesh::CompositeSpec::new(1.0, 0.08, 800),
        thickness_over_radius,
        poisson_ratio,
        0.99,
    );
    (morphology::sweep::fingerprint(&format!("{protocol:?}")) >> 16) as f64
}

impl PointSettings {
    /// The settings columns: t/R, ν, the Young modulus Y = B/t² (B = R = 1, the protocol's units), the coarse
    /// mesh's target facets, the computation's version and the protocol's fingerprint. The fine mesh's target
    /// facets are a key column already.
    pub fn columns(&self) -> Vec<(String, f64)> {
        let t = self.thickness_over_radius;
        vec![
            ("thickness_over_radius".into(), t),
            ("poisson_ratio".into(), self.poisson_ratio),
            ("young_modulus".into(), 1.0 / (t * t)),
            ("coarse_facets".into(), self.coarse_facets as f64),
            ("protocol_version".into(), SWEEP_PROTOCOL_VERSION),
            (
                "protocol_fingerprint".into(),
                protocol_fingerprint(t, self.poisson_ratio),
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each value-affecting setting changes its own column (and so the rows' identity): a sweep rerun with it
    /// changed computes its points again (`morphology::sweep`'s tests check that mechanism).
    #[test]
    fn every_setting_changes_the_identity() {
        let base = PointSettings {
            thickness_over_radius: 1e-4,
            poisson_ratio: 0.4,
            coarse_facets: 200,
        };
        let changed = [
            PointSettings {
                thickness_over_radius: 1e-3,
                ..base
            },
            PointSettings {
                poisson_ratio: 0.3,
                ..base
            },
            PointSettings {
                coarse_facets: 400,
                ..base
            },
        ];
        let names = |s: &PointSettings| s.columns().into_iter().map(|c| c.0).collect::<Vec<_>>();
        for (k, c) in changed.iter().enumerate() {
            assert_eq!(names(c), names(&base));
            let differ: Vec<String> = base
                .columns()
                .into_iter()
                .zip(c.columns())
                .filter(|(a, b)| a.1 != b.1)
                .map(|(a, _)| a.0)
                .collect();
            let expected: &[&str] = match k {
                0 => &[
                    "thickness_over_radius",
                    "young_modulus",
                    "protocol_fingerprint",
                ],
                1 => &["poisson_ratio", "protocol_fingerprint"],
                _ => &["coarse_facets"],
            };
            assert_eq!(differ, expected, "{k}");
        }
        assert!(base
            .columns()
            .iter()
            .any(|(n, v)| n == "protocol_version" && *v == SWEEP_PROTOCOL_VERSION));
    }
}
