//! Energy + gradient and Hessian assembly on a ~10⁴-facet composite mesh.
//! Peer figure: Surface Evolver ~5 ms for one star_perp energy, ~17 ms energy + gradient on a
//! 9,680-facet sphere (one core).

use criterion::{criterion_group, criterion_main, Criterion};
use elastic::{flatten, BendingEnergy, Functional, Model, Parameters, StarKind, Total};
use mesh::{Region, Surface};
use nalgebra::Vector3;
use std::hint::black_box;
use std::sync::Arc;

/// mesh's composite vesicle (α = 2.1, φs = 0.04) with ~10⁴ facets, its solid strained by
/// a small perturbation.
fn composite() -> (Model, Vec<f64>, usize) {
    let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(2.1, 0.04, 4500)).unwrap();
    let m = Model::from_composite(
        &c,
        &Parameters {
            line_tension: 1.0,
            ..Parameters::default()
        },
    )
    .unwrap();
    let mut x = flatten(c.surface.positions());
    for (i, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * c.outline_edge * ((i as f64) * 0.618).sin();
    }
    (m, x, c.surface.n_facets())
}

/// Geodesic sphere of frequency 22 (9,680 facets, as the peer figure) with a solid cap.
fn capped_sphere() -> (Model, Vec<f64>) {
    let s = mesh::geodesic_sphere(22).unwrap();
    let p = s.positions().to_vec();
    let regions = s
        .triangles()
        .iter()
        .map(|t| {
            if t.iter().map(|&v| p[v as usize].z).sum::<f64>() / 3.0 > 0.7 {
                Region::Solid
            } else {
                Region::Fluid
            }
        })
        .collect();
    let s = Surface::new(p.clone(), s.triangles().to_vec(), regions).unwrap();
    let reference: Vec<Vector3<f64>> = p.iter().map(|q| Vector3::new(q.x, q.y, 0.7)).collect();
    let m = Model::new(
        &s,
        &reference,
        &Parameters {
            line_tension: 1.0,
            ..Parameters::default()
        },
    )
    .unwrap();
    (m, flatten(s.positions()))
}

fn benches(c: &mut Criterion) {
    let (m, x, nf) = composite();
    println!("composite mesh: {nf} facets");
    let mut g = vec![0.0; x.len()];
    c.bench_function("composite_10k_bending_value", |b| {
        b.iter(|| black_box(m.bending.value(black_box(&x)).unwrap()))
    });
    c.bench_function("composite_10k_total_energy_gradient", |b| {
        b.iter(|| {
            g.iter_mut().for_each(|v| *v = 0.0);
            black_box(m.energy.add_gradient(black_box(&x), 1.0, &mut g).unwrap())
        })
    });
    // one core: the bending sweeps on the calling thread (strain and line are sequential anyway)
    let n = m.energy.n_vertices();
    let seq = Arc::new(
        BendingEnergy::new(StarKind::StarPerp, 1.0, n, m.bending.facets())
            .unwrap()
            .with_parallel(false),
    );
    let one_core = Total::new(vec![seq, m.strain.clone(), m.line.clone()]).unwrap();
    c.bench_function("composite_10k_total_energy_gradient_one_core", |b| {
        b.iter(|| {
            g.iter_mut().for_each(|v| *v = 0.0);
            black_box(one_core.add_gradient(black_box(&x), 1.0, &mut g).unwrap())
        })
    });
    let pattern = m.pattern().unwrap();
    let mut values = pattern.zeros();
    c.bench_function("composite_10k_hessian_assembly", |b| {
        b.iter(|| {
            values.iter_mut().for_each(|v| *v = 0.0);
            m.energy
                .add_hessian(&x, &mut pattern.sink(0, 1.0, &mut values).unwrap())
                .unwrap();
            for (k, f) in m.constraints().iter().enumerate() {
                f.add_hessian(&x, &mut pattern.sink(k + 1, 0.5, &mut values).unwrap())
                    .unwrap();
            }
            black_box(values[0])
        })
    });
    sphere_benches(c);
}

fn sphere_benches(c: &mut Criterion) {
    let (m, x) = capped_sphere();
    let mut g = vec![0.0; x.len()];
    c.bench_function("bending_value_9680_facets", |b| {
        b.iter(|| black_box(m.bending.value(black_box(&x)).unwrap()))
    });
    c.bench_function("total_energy_gradient_9680_facets", |b| {
        b.iter(|| {
            g.iter_mut().for_each(|v| *v = 0.0);
            black_box(m.energy.add_gradient(black_box(&x), 1.0, &mut g).unwrap())
        })
    });
    c.bench_function("hessian_pattern_build_9680_facets", |b| {
        b.iter(|| black_box(m.pattern().unwrap().nnz()))
    });
    let pattern = m.pattern().unwrap();
    let mut values = pattern.zeros();
    c.bench_function("hessian_assembly_energy_and_constraints_9680_facets", |b| {
        b.iter(|| {
            values.iter_mut().for_each(|v| *v = 0.0);
            m.energy
                .add_hessian(&x, &mut pattern.sink(0, 1.0, &mut values).unwrap())
                .unwrap();
            for (k, f) in m.constraints().iter().enumerate() {
                f.add_hessian(&x, &mut pattern.sink(k + 1, 0.5, &mut values).unwrap())
                    .unwrap();
            }
            black_box(values[0])
        })
    });
}

criterion_group!(energy, benches);
criterion_main!(energy);
