//! Time of whole minimisations: a fluid vesicle relaxed from a stretched icosphere to
//! v̄ = 0.9 (prolate) with normal-only fluid steps, to the paper's 1e-9 Newton step,
//! on 1,280 and 5,120 facets (star_perp bending, bordered Newton, saddle check); and
//! the whole composite-vesicle protocol ([`minimize::relax_composite`]: mesh, two-cap
//! start, √10 stiffness ramp, final 1e-9 run, full-space saddle check) on a small
//! composite mesh at t/R = 1e-3. The 10⁴-facet, t/R = 1e-4 points take 15-90 s each
//! and are timed by the `acceptance_grid` example instead (one run per point, with
//! the peak memory).

use criterion::{criterion_group, criterion_main, Criterion};
use minimize::{Minimizer, Settings, StepMode, VesicleProblem};
use std::hint::black_box;

fn fluid_prolate(c: &mut Criterion) {
    let mut group = c.benchmark_group("fluid_vesicle_v0.9");
    group.sample_size(10);
    for subdivisions in [3u32, 4] {
        let mut surface = mesh::icosphere(subdivisions).expect("icosphere");
        for p in surface.positions_mut() {
            p.z *= 1.25;
            p.x *= 0.95;
        }
        let params = elastic::Parameters::default();
        let v = VesicleProblem::with_step_mode(
            &surface,
            surface.positions(),
            &params,
            0.9,
            StepMode::NormalFluid,
        )
        .expect("problem");
        let x0 = v.initial_coordinates();
        let mut solver = Minimizer::new(&v.problem, Settings::default()).expect("minimizer");
        group.bench_function(format!("{}_facets", surface.n_facets()), |b| {
            b.iter(|| {
                let out = solver
                    .minimize(&v.problem, black_box(&x0))
                    .expect("converges");
                black_box(out.state.energy)
            })
        });
    }
    group.finish();
}

fn composite_protocol(c: &mut Criterion) {
    let mut group = c.benchmark_group("composite_protocol");
    group.sample_size(10);
    let protocol =
        minimize::Protocol::new(mesh::CompositeSpec::new(1.4, 0.04, 600), 1e-3, 0.4, 0.99);
    let facets = mesh::composite_vesicle(&protocol.spec)
        .expect("mesh")
        .surface
        .n_facets();
    group.bench_function(
        format!("alpha1.4_phi0.04_v0.99_t1e-3_{facets}_facets"),
        |b| {
            b.iter(|| {
                let r = minimize::relax_composite(black_box(&protocol), &mut |_| {})
                    .expect("converges");
                black_box(r.report.energy_over_8pi_b)
            })
        },
    );
    group.finish();
}

criterion_group!(benches, fluid_prolate, composite_protocol);
criterion_main!(benches);
