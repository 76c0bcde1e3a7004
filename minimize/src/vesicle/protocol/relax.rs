//! The protocol's runs: [`relax_composite`], [`relax_composite_from`] (mesh continuation), the
//! exact fallback and the full-space polish of a mirror-symmetric saddle.

use std::time::Instant;

use mesh::CompositeMesh;
use nalgebra::Vector3;

use crate::error::MinimizeError;
use crate::solver::{HessianChoice, Minimizer, Outcome, Settings};
use crate::vesicle::{StepMode, VesicleProblem};

use super::stages::{full_space_check, young_of, Continuation, CONVEXIFIED_FAILED_STAGE_BUDGET};
use super::{CarriedState, Polish, Progress, Protocol, Relaxation, Stage, Start};
use crate::vesicle::MirrorSymmetry;

/// Runs [`Protocol`]: mesh, volume ramp, stiffness ramp, final converged run.
///
/// ```no_run
/// use minimize::{relax_composite, Progress, Protocol};
/// let protocol = Protocol::new(mesh::CompositeSpec::new(1.0, 0.08, 600), 1e-3, 0.4, 0.99);
/// let r = relax_composite(&protocol, &mut |p| {
///     if let Progress::Stage(s) = p {
///         println!("{s:?}");
///     }
/// })
/// .unwrap();
/// assert!(r.outcome.state.step < 1e-9);
/// ```
pub fn relax_composite(
    protocol: &Protocol,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    protocol.validate()?;
    let start = Instant::now();
    observer(Progress::Setup("meshing"));
    let mesh = mesh::composite_vesicle(&protocol.spec).map_err(MinimizeError::Mesh)?;
    relax_mesh(protocol, mesh, None, None, start, observer)
}

/// Runs [`Protocol`] on its mesh from the relaxed state of another resolution of the same
/// vesicle (mesh continuation), instead of from [`Protocol::start`].
///
/// The coarse state is carried onto the new mesh by central projection of the generated
/// (flat-top) meshes onto each other and Phong-tessellated interpolation over the coarse facets
/// ([`mesh::transfer::transfer`] with [`mesh::transfer::Interpolation::Phong`]), made exactly
/// mirror symmetric (the average over the
/// mirror images, for the mirror-reduced [`StepMode::NormalFluidMirrored`]; the coarse
/// mirror-symmetric state is used where the coarse run was polished), and the protocol runs
/// from there: a volume stage at the target v̄ at the coarse relaxation's Young modulus
/// (capped at the protocol's target; [`Protocol::initial_young_modulus`] is not used), the
/// stiffness ramp if the target is stiffer, the final run, the full-space check and polish
/// (which, where the coarse state was itself polished in the half-turn subspace, also starts
/// from that polished minimum carried over and keeps the lower full-space minimum).
/// The far-from-equilibrium first stage of a fine mesh (the shape relaxing from the two-cap
/// start at its finest resolution) and the stiffness ramp are replaced by the coarse mesh's.
/// If the continued run fails, the protocol runs again from its own start
/// ([`Relaxation::continuation_fallback`] says why).
///
/// Measured (t/R = 10⁻⁴, `CompositeSpec` target 2500 refined by s = 2): α = 1, φs = 0.08,
/// v̄ = 0.985 (27456 facets) in 52 iterations and 9 s after the 5 s coarse run, against 2345
/// iterations and 548 s from the two-cap start (a mirror-symmetric saddle whose polish crept for
/// 2000 iterations); α = 3.5, φs = 0.02, v̄ = 0.985 (48792 facets) in 60 iterations and 51 s
/// after the 28 s coarse run, against 1185 and 585 s (332 and 207 s when the continued run
/// started at Y = 10⁴ and ramped the stiffness again).
///
/// The coarse relaxation must be of the same outline and solid fraction (the two generated
/// meshes then triangulate the same flat-top sphere); an error otherwise.
///
/// ```no_run
/// use minimize::{relax_composite, relax_composite_from, Protocol};
/// let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
/// let coarse = relax_composite(&Protocol::new(spec.clone(), 1e-3, 0.4, 0.99), &mut |_| {}).unwrap();
/// let fine = Protocol::new(spec.uniformly_refined(2.0).unwrap(), 1e-3, 0.4, 0.99);
/// let r = relax_composite_from(&fine, &coarse, &mut |_| {}).unwrap();
/// assert!(r.outcome.state.step < 1e-9);
/// ```
pub fn relax_composite_from(
    protocol: &Protocol,
    coarse: &Relaxation,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    relax_composite_carried(protocol, &CarriedState::of(coarse), observer)
}

/// [`relax_composite_from`] a [`CarriedState`]: the relaxed state of another resolution of the
/// same vesicle, or of the same mesh at a neighbouring reduced volume (a warm start along a
/// sweep), kept in memory or read back from a file.
///
/// On the state's own mesh (`carried.spec` equal to the protocol's) the coordinates are taken
/// as they are; on another mesh they are carried over as [`relax_composite_from`] says. The
/// protocol then runs from there at the state's Young modulus (capped at the target), and from
/// its own start if that fails ([`Relaxation::continuation_fallback`]).
///
/// ```no_run
/// use minimize::{relax_composite, relax_composite_carried, CarriedState, Protocol};
/// let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
/// let near = relax_composite(&Protocol::new(spec.clone(), 1e-3, 0.4, 0.985), &mut |_| {}).unwrap();
/// let next = Protocol::new(spec, 1e-3, 0.4, 0.99);
/// let r = relax_composite_carried(&next, &CarriedState::of(&near), &mut |_| {}).unwrap();
/// assert!(r.outcome.state.step < 1e-9);
/// ```
pub fn relax_composite_carried(
    protocol: &Protocol,
    carried: &CarriedState,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    protocol.validate()?;
    let (a, b) = (&protocol.spec, &carried.spec);
    if a.alpha != b.alpha || a.phi_s != b.phi_s {
        return Err(MinimizeError::InvalidInput {
            field: "coarse relaxation",
            value: format!(
                "alpha = {}, phi_s = {} (the protocol's: alpha = {}, phi_s = {})",
                b.alpha, b.phi_s, a.alpha, a.phi_s
            ),
            expected: "a relaxation of the same outline and solid fraction",
        });
    }
    let start = Instant::now();
    observer(Progress::Setup("meshing"));
    let mesh = mesh::composite_vesicle(&protocol.spec).map_err(MinimizeError::Mesh)?;
    let same_mesh = a == b;
    let source = if same_mesh {
        None
    } else {
        Some(mesh::composite_vesicle(&carried.spec).map_err(MinimizeError::Mesh)?)
    };
    let n = 3 * mesh.surface.n_vertices();
    let source_n = source.as_ref().map_or(n, |m| 3 * m.surface.n_vertices());
    let lengths_ok = carried.state.len() == source_n
        && carried
            .mirrored_state
            .as_ref()
            .is_none_or(|m| m.len() == source_n);
    if !lengths_ok {
        return Err(MinimizeError::InvalidInput {
            field: "carried state",
            value: format!("{} coordinates", carried.state.len()),
            expected: "three per vertex of the mesh of its spec",
        });
    }
    observer(Progress::Setup("carrying the coarse state onto the mesh"));
    // The mirror-symmetric state where the fine run is mirror-reduced: a polished coarse state
    // breaks the symmetry, and its average over the mirror images is no relaxed shape (measured:
    // α = 1.4, φs = 0.08, v̄ = 0.99, 3648 → 7464 facets, t/R = 1e-3: first iterate at E/8πB 1.34
    // from the polished state's average, against a minimum of 1.043).
    let mirrored = protocol.step_mode == StepMode::NormalFluidMirrored;
    let coarse_x = match &carried.mirrored_state {
        Some(m) if mirrored => m,
        _ => &carried.state,
    };
    // A coarse state (flat coordinates) carried onto this mesh's generated positions, or taken
    // as it is on its own mesh.
    let carry = |x: &[f64]| {
        let state: Vec<Vector3<f64>> = x
            .chunks_exact(3)
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect();
        match &source {
            None => Ok(state),
            Some(source) => mesh::transfer::transfer(
                &source.surface,
                &state,
                mesh.surface.positions(),
                mesh::transfer::Interpolation::Phong,
            )
            .map_err(MinimizeError::Mesh),
        }
    };
    let mut positions = carry(coarse_x)?;
    // Where the coarse mirror-symmetric state was polished to a lower full-space minimum, the
    // fine run's polish also starts from that minimum carried over (half-turn symmetric, like
    // the polished state) and keeps the lower of the two ([`polish_saddle`]).
    let mut carried_polish = None;
    if mirrored {
        let symmetry = MirrorSymmetry::of_mesh(&mesh)?;
        symmetry.symmetrize(&mut positions);
        if carried.polished_half_turn {
            let mut state = carry(&carried.state)?;
            symmetry.symmetrize_half_turn(&mut state);
            carried_polish = Some(
                state
                    .iter()
                    .flat_map(|v| [v.x, v.y, v.z])
                    .collect::<Vec<f64>>(),
            );
        }
    }
    // The coarse state is relaxed at its Young modulus: start there (capped at the target), not
    // at the soft start of a fresh run, whose volume stage would first unbend the solid.
    let continued = Protocol {
        initial_young_modulus: carried.young_modulus,
        ..protocol.clone()
    };
    // The inputs are checked above, so an error from here on is the carried state's (a degenerate
    // state fails already in building the problem, as an `InvalidInput` of its metric): every
    // one is recoverable, and the protocol's own start reproduces an error that is not.
    // A state off the mirror space on a half-turn-symmetric branch (a kept half-turn polish, or a
    // relaxation that ran in that space) continues in the half-turn space, which holds the
    // mirror-symmetric states too: the mirror-reduced run from its symmetric twin would end at the
    // saddle again and polish it again (measured: α = 1.4, φs = 0.04, 1500 target facets, t/R =
    // 1e-4, v̄ 0.980 → 0.983 → 0.985: 334 and 427 iterations, 158 and 287 of them polishing).
    if mirrored && carried.polished_half_turn {
        let mut state = carry(&carried.state)?;
        MirrorSymmetry::of_mesh(&mesh)?.symmetrize_half_turn(&mut state);
        let half_turn = Protocol {
            step_mode: StepMode::NormalFluidHalfTurn,
            ..continued.clone()
        };
        match relax_mesh(
            &half_turn,
            mesh.clone(),
            Some(&state),
            None,
            start,
            observer,
        ) {
            Err(_) => {}
            result => return result,
        }
    }
    match relax_mesh(
        &continued,
        mesh.clone(),
        Some(&positions),
        carried_polish.as_deref(),
        start,
        observer,
    ) {
        Err(e) => {
            let mut fresh = relax_mesh(protocol, mesh, None, None, start, observer)?;
            fresh.continuation_fallback = Some(Box::new(e));
            Ok(fresh)
        }
        result => result,
    }
}

/// [`relax_composite`] on a generated mesh, from `positions` if given (else
/// [`Protocol::start`]); `start` is when the caller began (the reported wall time).
fn relax_mesh(
    protocol: &Protocol,
    mesh: CompositeMesh,
    positions: Option<&[Vector3<f64>]>,
    carried_polish: Option<&[f64]>,
    start: Instant,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    let mut best = match relax_on(protocol, mesh.clone(), positions, observer) {
        // The convexified volume stage ends in a slightly different state than the exact one
        // (a nearby minimum of the stage); where the stiffness ramp cannot advance from it
        // (measured: one point of the acceptance grid, α = 3.5, φs = 0.02, v̄ = 0.995, whose ramp then
        // sticks at Y ≈ 4.5·10⁷), the first attempt gives up at its second stiffness stage that
        // does not converge and the protocol runs again with the exact volume stage, which halves
        // its stiffness increments on failure as before.
        Err(e)
            if protocol.volume_hessian != HessianChoice::Exact
                && !matches!(
                    e,
                    MinimizeError::InvalidInput { .. } | MinimizeError::Mesh { .. }
                ) =>
        {
            let exact = Protocol {
                volume_hessian: HessianChoice::Exact,
                ..protocol.clone()
            };
            let mut second = relax_on(&exact, mesh, positions, observer)?;
            second.exact_fallback = Some(Box::new(e));
            second
        }
        result => result?,
    };
    // A mirror-reduced minimum is a critical point of the full problem. When the
    // full-space check finds a negative direction (the minimum breaks the mirror
    // symmetry), the state is polished in the full space with saddle escapes and
    // kept if that converges lower.
    if let Some(saddle) = best.full_space_lowest_eigenvalue.filter(|l| *l < 0.0) {
        let t0 = Instant::now();
        let mut polish = Polish {
            mirrored_energy_over_8pi_b: best.report.energy_over_8pi_b,
            mirrored_state: best.outcome.state.x.clone(),
            mirrored_lowest_eigenvalues: (best.outcome.lowest_eigenvalue, saddle),
            polished_energy_over_8pi_b: None,
            iterations: 0,
            seconds: 0.0,
            half_turn: false,
            rejected: None,
        };
        let mut iterations = 0;
        let result = polish_saddle(protocol, &best, carried_polish, observer, &mut iterations);
        polish.iterations = iterations;
        best.iterations += iterations;
        match result {
            Ok((problem, outcome, lowest, half_turn)) => {
                let report = problem.report(&outcome.state.x)?;
                polish.polished_energy_over_8pi_b = Some(report.energy_over_8pi_b);
                polish.half_turn = half_turn;
                if outcome.state.energy <= best.outcome.state.energy {
                    best.full_space_lowest_eigenvalue = lowest;
                    best.report = report;
                    best.problem = problem;
                    best.outcome = outcome;
                } else {
                    polish.rejected = Some(format!(
                        "ended higher, at E/8πB = {}",
                        report.energy_over_8pi_b
                    ));
                }
            }
            Err(e) => polish.rejected = Some(e.to_string()),
        }
        polish.seconds = t0.elapsed().as_secs_f64();
        best.polish = Some(polish);
    }
    best.seconds = start.elapsed().as_secs_f64();
    Ok(best)
}

/// The final run again from a mirror-reduced state that is a full-space saddle, with the
/// caller's settings (saddle escapes included) and the polish budget: first in the half-turn
/// subspace ([`StepMode::NormalFluidHalfTurn`], half the unknowns of the full space); if that
/// ends at a full-space saddle too, or fails, in the full space (normal-only fluid steps, no
/// symmetry). Returns the problem, the outcome, its full-space lowest eigenvalue and whether
/// the half-turn run sufficed; `iterations` counts every polish iteration, of failed runs
/// too. The workspaces are dropped on return (peak memory; `Relaxation::stiffen` rebuilds
/// one).
fn polish_saddle(
    protocol: &Protocol,
    relaxed: &Relaxation,
    carried: Option<&[f64]>,
    observer: &mut dyn FnMut(Progress),
    iterations: &mut usize,
) -> Result<(VesicleProblem, Outcome, Option<f64>, bool), MinimizeError> {
    let mut run = |problem: &VesicleProblem, x: &[f64], iterations: &mut usize| {
        let settings = Settings {
            max_iterations: protocol.polish_iterations,
            ..protocol.settings.clone()
        };
        let mut solver = Minimizer::new(&problem.problem, settings)?;
        let result = solver.minimize_with(&problem.problem, x, &mut |r| {
            observer(Progress::Iteration(Stage::Final, r))
        });
        *iterations += match &result {
            Ok(o) => o.iterations,
            Err(e) => e.last_state().map_or(0, |s| s.iteration),
        };
        result
    };
    // One problem besides the mirror-reduced one at a time (peak memory): the half-turn problem
    // is dropped before the full-space check, and rebuilt (cheap) if its state is kept.
    let full_space_lowest = |s: &crate::State| {
        if protocol.settings.saddle_check {
            relaxed
                .problem
                .full_space_lowest_eigenvalue(&s.x, &s.multipliers)
        } else {
            Ok(None)
        }
    };
    // A polished coarse minimum carried to this mesh (mesh continuation): the half-turn run from
    // it, if it ends at a full-space minimum below the symmetric state, is a candidate beside
    // the polish of the symmetric state below; the lower full-space minimum is kept (measured:
    // on a rugged landscape, α = 1, φs = 0.08, v̄ = 0.995, either can be the lower one).
    let mut candidate = None;
    if let Some(c) = carried {
        let result = relaxed
            .problem
            .half_turn_space(c)
            .and_then(|half| run(&half, c, iterations));
        if let Ok(outcome) = result {
            if outcome.state.energy <= relaxed.outcome.state.energy {
                let lowest = full_space_lowest(&outcome.state)?;
                if !lowest.is_some_and(|l| l < 0.0) {
                    candidate = Some((outcome, lowest));
                }
            }
        }
    }
    let standard = (|| {
        let x = &relaxed.outcome.state.x;
        // A mesh without the half turn goes to the full space directly.
        let result = relaxed
            .problem
            .half_turn_space(x)
            .and_then(|half| run(&half, x, iterations));
        let mut start = None;
        if let Ok(outcome) = result {
            if outcome.state.energy <= relaxed.outcome.state.energy {
                let s = &outcome.state;
                let lowest = full_space_lowest(s)?;
                if !lowest.is_some_and(|l| l < 0.0) {
                    let half = relaxed.problem.half_turn_space(&s.x)?;
                    return Ok((half, outcome, lowest, true));
                }
                start = Some(outcome.state.x);
            }
        }
        let x = start.unwrap_or_else(|| x.clone());
        let full = relaxed.problem.full_space(&x)?;
        let outcome = run(&full, &x, iterations)?;
        let lowest = outcome.lowest_eigenvalue;
        Ok((full, outcome, lowest, false))
    })();
    match (candidate, standard) {
        (Some((outcome, lowest)), standard) => {
            let better = standard.as_ref().is_ok_and(|(_, o, l, _)| {
                o.state.energy < outcome.state.energy && !l.is_some_and(|l| l < 0.0)
            });
            if better {
                standard
            } else {
                let half = relaxed.problem.half_turn_space(&outcome.state.x)?;
                Ok((half, outcome, lowest, true))
            }
        }
        (None, standard) => standard,
    }
}

/// One run of the protocol on `mesh` (mirror planes of the symmetric step mode: x = 0
/// and y = 0, the mesh's own from its construction).
fn relax_on(
    protocol: &Protocol,
    mesh: CompositeMesh,
    positions: Option<&[Vector3<f64>]>,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    let start = Instant::now();
    let young = young_of(protocol.thickness_over_radius)?;
    let y0 = protocol.initial_young_modulus.min(young);
    let params = elastic::Parameters {
        young_modulus: y0,
        poisson_ratio: protocol.poisson_ratio,
        ..elastic::Parameters::default()
    };
    observer(Progress::Setup("start shape"));
    let positions = match (positions, protocol.start) {
        (Some(p), _) => p.to_vec(),
        (None, Start::FlatTop) => mesh.surface.positions().to_vec(),
        (None, Start::TwoCaps) => {
            crate::vesicle::embedding::two_cap_embedding(&mesh, protocol.reduced_volume)
        }
    };
    let mut surface = mesh.surface.clone();
    surface
        .set_positions(&positions)
        .map_err(MinimizeError::Mesh)?;
    let v0 = surface.reduced_volume();
    observer(Progress::Setup("energy terms and constraints"));
    // The mirror symmetry from the mesh's construction, whatever the start's positions.
    let mut problem = VesicleProblem::with_symmetry(
        &surface,
        &mesh.reference_positions,
        &params,
        v0.min(1.0),
        protocol.step_mode,
        MirrorSymmetry::of_mesh(&mesh)?,
    )?;
    // The areas of the generated mesh define the problem (φs exact, A = 4π).
    let fluid_area = mesh.surface.region_area(mesh::Region::Fluid);
    problem.set_fluid_area(fluid_area, v0.min(1.0))?;
    observer(Progress::Setup(
        "Hessian pattern and symbolic factorisation",
    ));
    let mut solver = Minimizer::new(&problem.problem, protocol.stage_settings.clone())?;
    let x = problem.initial_coordinates();
    let mut c = Continuation {
        protocol,
        problem: &mut problem,
        solver: &mut solver,
        x,
        stages: Vec::new(),
        iterations: 0,
        converged_once: false,
        failed_stage_budget: (protocol.volume_hessian != HessianChoice::Exact)
            .then_some(CONVEXIFIED_FAILED_STAGE_BUDGET),
    };
    c.ramp_volume(v0, observer)?;
    c.ramp_young(y0, young, observer)?;
    let outcome = c.finish(observer)?;
    let (stages, iterations) = (c.stages, c.iterations);
    let report = problem.report(&outcome.state.x)?;
    // Free the mirror-reduced factorisation before the full-space one is built.
    drop(solver);
    let full_space_lowest_eigenvalue = full_space_check(&problem, &protocol.settings, &outcome)?;
    Ok(Relaxation {
        mesh,
        problem,
        outcome,
        full_space_lowest_eigenvalue,
        polish: None,
        report,
        young_modulus: young,
        stages,
        iterations,
        seconds: start.elapsed().as_secs_f64(),
        exact_fallback: None,
        continuation_fallback: None,
        solver: None,
    })
}
