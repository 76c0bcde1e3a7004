//! One sweep point: the protocol at a resolution, one relaxation, and both resolutions into a [`PointResult`]: the
//! coarse mesh first ([`coarse_state`], cold or from the previous point's coarse state), then the fine mesh from
//! it ([`finish_point`], mesh continuation).

use minimize::{
    relax_composite, relax_composite_carried, CarriedState, MinimizeError, Par, Protocol,
    Relaxation,
};
use morphology::sweep::SweepPoint;
use thiserror::Error;

use super::{
    result::{PointResult, Start},
    state::CoarseState,
};

/// Solver settings of one sweep point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSettings {
    /// Reduced thickness t/R.
    pub thickness_over_radius: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
    /// Target facets of the coarse mesh.
    pub coarse_facets: usize,
}

/// Why one sweep point has no result. The text is what the failures file records.
#[derive(Debug, Error)]
pub enum PointError {
    /// The outline of the point's solid could not be built.
    #[error("outline: {0}")]
    Outline(#[from] mesh::MeshError),
    /// A relaxation failed at one resolution.
    #[error("{target_facets} target facets: {source}")]
    Relax {
        /// The target facet count of the failed relaxation.
        target_facets: usize,
        /// The minimiser's error.
        #[source]
        source: MinimizeError,
    },
    /// The minimiser's other errors (the two-level extrapolation's input checks).
    #[error(transparent)]
    Minimize(#[from] MinimizeError),
    /// The minimiser returned fewer multipliers than the three global constraints.
    #[error(
        "the minimiser returned {found} multipliers; expected solid area, fluid area, volume first"
    )]
    MultiplierCount {
        /// Multipliers returned.
        found: usize,
    },
    /// The coarse mesh of the error estimate is not coarser than the fine one.
    #[error("the fine mesh ({fine_facets} facets) is not finer than the coarse one ({coarse_facets} facets)")]
    NotCoarser {
        /// Facets of the fine mesh.
        fine_facets: usize,
        /// Facets of the coarse mesh.
        coarse_facets: usize,
    },
}

/// Runs a protocol of [`point_protocol`] at `facets` target facets, its error naming the resolution.
pub fn relax_protocol(
    protocol: &Protocol,
    facets: usize,
) -> Result<minimize::Relaxation, PointError> {
    relax_composite(protocol, &mut |_| {}).map_err(|source| PointError::Relax {
        target_facets: facets,
        source,
    })
}

/// The mesh spec of a sweep point at `facets` target facets.
///
/// The composite mesh refines its outline to `min(h_bg/2, P/96)` whatever the target (`mesh::composite_vesicle`),
/// so a smaller target alone hardly coarsens it (measured: targets 200 and 400 give 3264 and 3360 facets). Below
/// the point's own facets the outline edge is therefore scaled by the same factor as the background edge,
/// h0_c = h0_f √(N_f/N_c), so that every edge length grows by √(N_f/N_c) and h ∝ N^{-1/2} holds.
///
/// ```
/// let p = morphology::sweep::SweepPoint { alpha: 1.0, solid_area_fraction: 0.08, reduced_volume: 0.99, facets: 800 };
/// assert!(xtask::engine::point_spec(&p, 800).unwrap().outline_edge.is_none());
/// assert!(xtask::engine::point_spec(&p, 200).unwrap().outline_edge.is_some());
/// ```
pub fn point_spec(p: &SweepPoint, facets: usize) -> Result<mesh::CompositeSpec, PointError> {
    let mut spec = mesh::CompositeSpec::new(p.alpha, p.solid_area_fraction, facets);
    if facets < p.facets {
        let h_bg = |n: usize| (16.0 * std::f64::consts::PI / (3f64.sqrt() * n as f64)).sqrt();
        let perimeter =
            mesh::Outline::with_area(p.alpha, 4.0 * std::f64::consts::PI * p.solid_area_fraction)?
                .perimeter();
        let h0_fine = (0.5 * h_bg(p.facets))
            .min(perimeter / 96.0)
            .min(h_bg(p.facets));
        spec =
            spec.with_outline_edge((h0_fine * (p.facets as f64 / facets as f64).sqrt()).min(0.5));
    }
    Ok(spec)
}

/// The protocol of one relaxation of a sweep point at `facets` target facets ([`point_spec`], t/R, ν, v̄;
/// sequential factorisations).
///
/// ```
/// use xtask::engine::{point_protocol, PointSettings};
/// let p = morphology::sweep::SweepPoint { alpha: 1.4, solid_area_fraction: 0.08, reduced_volume: 0.99, facets: 800 };
/// let s = PointSettings { thickness_over_radius: 1e-3, poisson_ratio: 0.4, coarse_facets: 200 };
/// let fine = point_protocol(&p, 800, &s).unwrap();
/// let coarse = point_protocol(&p, 200, &s).unwrap();
/// assert_eq!(fine.reduced_volume, 0.99);
/// assert!(fine.spec.outline_edge.is_none() && coarse.spec.outline_edge.is_some());
/// ```
pub fn point_protocol(
    p: &SweepPoint,
    facets: usize,
    s: &PointSettings,
) -> Result<Protocol, PointError> {
    let spec = point_spec(p, facets)?;
    let mut protocol = Protocol::new(
        spec,
        s.thickness_over_radius,
        s.poisson_ratio,
        p.reduced_volume,
    );
    protocol.settings.par = Par::Seq;
    protocol.stage_settings.par = Par::Seq;
    Ok(protocol)
}

/// Relaxes `protocol` from `from` if given (and from its own start if that fails), else from its own start; the
/// error names the resolution.
fn relax_from(
    protocol: &Protocol,
    facets: usize,
    from: Option<&CarriedState>,
) -> Result<(Relaxation, Start), PointError> {
    let Some(from) = from else {
        return Ok((relax_protocol(protocol, facets)?, Start::Cold));
    };
    let r = relax_composite_carried(protocol, from, &mut |_| {}).map_err(|source| {
        PointError::Relax {
            target_facets: facets,
            source,
        }
    })?;
    let start = if r.continuation_fallback.is_some() {
        Start::FellBack
    } else {
        Start::Carried
    };
    Ok((r, start))
}

fn multiplier(r: &Relaxation, k: usize) -> Result<f64, PointError> {
    let m = &r.outcome.state.multipliers;
    m.get(k)
        .copied()
        .ok_or(PointError::MultiplierCount { found: m.len() })
}

/// The coarse relaxation of a sweep point (the error-estimate mesh, [`PointSettings::coarse_facets`]): from the
/// coarse state `warm` of the previous point of its chain (same mesh, neighbouring v̄, full stiffness; moved on by
/// the secant predictor where `warm` was itself continued from its predecessor, [`CoarseState::start_for`]) if
/// given, else from the protocol's two-cap start.
pub fn coarse_state(
    p: &SweepPoint,
    s: &PointSettings,
    warm: Option<&CoarseState>,
) -> Result<CoarseState, PointError> {
    let protocol = point_protocol(p, s.coarse_facets, s)?;
    let from = warm.map(|w| w.start_for(p.reduced_volume));
    let (r, start) = relax_from(&protocol, s.coarse_facets, from.as_ref())?;
    Ok(CoarseState {
        reduced_volume: p.reduced_volume,
        previous: warm
            .filter(|_| start == Start::Carried)
            .map(|w| (w.reduced_volume, w.carried.clone())),
        energy_over_8pi_b: r.report.energy_over_8pi_b,
        fluid_area_multiplier: multiplier(&r, 1)?,
        iterations: r.iterations,
        seconds: r.seconds,
        mesh_facets: r.mesh.surface.n_facets(),
        start,
        carried: CarriedState::of(&r),
    })
}

/// The fine relaxation of a sweep point, continued from its relaxed coarse mesh (mesh continuation), and where
/// it started. Deterministic: from the same coarse state (`morphology::sweep::read_checkpoint` gives back the
/// sweep's) it is the sweep's fine state.
pub fn fine_relaxation(
    p: &SweepPoint,
    s: &PointSettings,
    coarse: &CoarseState,
) -> Result<(Relaxation, Start), PointError> {
    let protocol = point_protocol(p, p.facets, s)?;
    relax_from(&protocol, p.facets, Some(&coarse.carried))
}

/// The fine relaxation of a sweep point, continued from its relaxed coarse mesh (so that both levels of the
/// error estimate are one branch), and both levels into its [`PointResult`].
pub fn finish_point(
    p: &SweepPoint,
    s: &PointSettings,
    coarse: &CoarseState,
) -> Result<PointResult, PointError> {
    let (fine, fine_start) = fine_relaxation(p, s, coarse)?;
    let (ef, ec) = (fine.report.energy_over_8pi_b, coarse.energy_over_8pi_b);
    let (nf, nc) = (fine.mesh.surface.n_facets(), coarse.mesh_facets);
    let ratio = nf as f64 / nc as f64;
    if ratio.is_nan() || ratio <= 1.0 {
        return Err(PointError::NotCoarser {
            fine_facets: nf,
            coarse_facets: nc,
        });
    }
    let extrapolation = minimize::richardson_two_level(ec, ef, ratio)?;
    let r = &fine.report;
    let o = &fine.outcome;
    Ok(PointResult {
        energy_over_8pi_b: ef,
        energy_error_estimate: extrapolation.error_estimate,
        energy_richardson_over_8pi_b: extrapolation.extrapolated,
        coarse_energy_over_8pi_b: ec,
        bending_fluid_over_8pi_b: r.bending_fluid_over_8pi_b,
        bending_solid_over_8pi_b: r.bending_solid_over_8pi_b,
        strain_over_8pi_b: r.strain_over_8pi_b,
        reduced_volume_reached: r.reduced_volume,
        solid_area_fraction_reached: r.solid_area_fraction,
        solid_gaussian_curvature: r.solid_gaussian_curvature,
        lowest_eigenvalue: o.lowest_eigenvalue,
        step: o.state.step,
        gradient: o.state.gradient,
        constraint_residual: o.state.constraint_residual,
        iterations: fine.iterations,
        seconds: fine.seconds,
        solid_area_multiplier: multiplier(&fine, 0)?,
        fluid_area_multiplier: multiplier(&fine, 1)?,
        volume_multiplier: multiplier(&fine, 2)?,
        coarse_fluid_area_multiplier: coarse.fluid_area_multiplier,
        mesh_facets: nf,
        coarse_mesh_facets: nc,
        coarse_iterations: coarse.iterations,
        coarse_seconds: coarse.seconds,
        coarse_start: coarse.start,
        fine_start,
    })
}

/// Minimises one sweep point on its own: the coarse mesh from the two-cap start, then the fine mesh from it.
pub fn solve_point(p: &SweepPoint, s: &PointSettings) -> Result<PointResult, PointError> {
    finish_point(p, s, &coarse_state(p, s, None)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A coarse level at the fine target is no coarser: the point fails with the typed error naming both facet
    /// counts (the same relaxation twice), not with a division by zero in the extrapolation.
    #[test]
    fn a_coarse_level_that_is_not_coarser_is_a_typed_error() {
        let p = SweepPoint {
            alpha: 1.0,
            solid_area_fraction: 0.08,
            reduced_volume: 0.98,
            facets: 200,
        };
        let s = PointSettings {
            thickness_over_radius: 1e-3,
            poisson_ratio: 0.4,
            coarse_facets: 200,
        };
        let e = solve_point(&p, &s).unwrap_err();
        let PointError::NotCoarser {
            fine_facets,
            coarse_facets,
        } = e
        else {
            panic!("{e:?}")
        };
        assert_eq!(fine_facets, coarse_facets);
        assert!(
            e.to_string().contains("is not finer than the coarse one"),
            "{e}"
        );
    }

    /// A relaxation's failure keeps the minimiser's error as its source and names the resolution.
    #[test]
    fn a_failed_relaxation_names_its_resolution_and_keeps_the_source() {
        let p = SweepPoint {
            alpha: 1.0,
            solid_area_fraction: 0.08,
            reduced_volume: 0.98,
            facets: 200,
        };
        let mut protocol = point_protocol(
            &p,
            200,
            &PointSettings {
                thickness_over_radius: 1e-3,
                poisson_ratio: 0.4,
                coarse_facets: 200,
            },
        )
        .unwrap();
        protocol.reduced_volume = 1.5;
        let e = relax_protocol(&protocol, 200).unwrap_err();
        assert!(
            matches!(
                e,
                PointError::Relax {
                    target_facets: 200,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().starts_with("200 target facets: "), "{e}");
        let source = std::error::Error::source(&e).expect("the minimiser's error");
        assert!(source.downcast_ref::<MinimizeError>().is_some());
    }
}
