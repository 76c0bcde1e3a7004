//! Energy + gradient and Hessian assembly on a ~10⁴-facet composite mesh (issue 5, benches).
//! Peer figure: Surface Evolver ~5 ms for one star_perp energy, ~17 ms energy + gradient on a
//! 9,680-facet sphere (one core).

use criterion::{criterion_group, criterion_main, Criterion};
use elastic::{flatten, Functional, Model, Parameters};
use mesh::{Region, Surface};
use nalgebra::Vector3;
use std::hint::black_box;

/// Geodesic sphere of frequency 22 (9,680 facets, as the peer figure) with a solid cap.
fn composite() -> (Model, Vec<f64>) {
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
    let (m, x) = composite();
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
