//! Benchmarks: building the 10⁴-facet composite mesh, and one geometry pass per facet.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use mesh::{composite_vesicle, geometry, CompositeSpec};
use nalgebra::Vector3;
use std::hint::black_box;

fn build(c: &mut Criterion) {
    let spec = CompositeSpec::new(2.1, 0.04, 5_000);
    let m = composite_vesicle(&spec).unwrap();
    eprintln!("composite mesh: {} facets", m.surface.n_facets());
    c.bench_function("composite_vesicle_target_5e3_about_1e4_facets", |b| {
        b.iter(|| composite_vesicle(black_box(&spec)).unwrap())
    });
}

fn geometry_pass(c: &mut Criterion) {
    let m = composite_vesicle(&CompositeSpec::new(2.1, 0.04, 5_000)).unwrap();
    let s = &m.surface;
    let (p, t) = (s.positions(), s.topology());
    let mut areas = vec![0.0; s.n_facets()];
    let mut ga = vec![Vector3::zeros(); s.n_vertices()];
    let mut gv = vec![Vector3::zeros(); s.n_vertices()];
    let mut h = vec![0.0; s.n_vertices()];
    let mut g = c.benchmark_group("geometry_pass");
    g.throughput(Throughput::Elements(s.n_facets() as u64));
    g.bench_function("areas_volume_gradients", |b| {
        b.iter(|| {
            geometry::facet_areas(p, t, &mut areas);
            geometry::area_gradient(p, t, &mut ga);
            geometry::volume_gradient(p, t, &mut gv);
            black_box(geometry::enclosed_volume(p, t))
        })
    });
    g.bench_function("mean_curvature_star_perp", |b| {
        b.iter(|| geometry::mean_curvature_star_perp(p, t, black_box(&mut h)))
    });
    g.finish();
}

criterion_group!(benches, build, geometry_pass);
criterion_main!(benches);
