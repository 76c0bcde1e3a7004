//! Benchmarks: building the 10⁴-facet composite mesh, one geometry pass per facet, and carrying a
//! state from a composite mesh to its uniformly refined mesh (`mesh::transfer`, mesh continuation).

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

fn build_boundary_layer_1e5(c: &mut Criterion) {
    // The thinnest boundary layer of the acceptance range, t/R = 1e-5, on a petaled flower:
    // the graded band dominates the facet count.
    let spec = CompositeSpec::new(3.5, 0.02, 5_000).with_boundary_layer(1e-5);
    let m = composite_vesicle(&spec).unwrap();
    eprintln!(
        "composite mesh alpha 3.5, phi_s 0.02, t/R 1e-5: {} facets, min angle at outline {:.2} deg",
        m.surface.n_facets(),
        m.surface
            .min_angle_of((0..m.surface.n_facets()).filter(|&f| {
                m.surface.triangles()[f]
                    .iter()
                    .any(|&v| m.surface.vertex_classes()[v as usize] == mesh::VertexClass::Boundary)
            }))
            .to_degrees()
    );
    let mut g = c.benchmark_group("composite_boundary_layer");
    g.sample_size(10);
    g.bench_function("alpha_3p5_phi_0p02_t_1e-5", |b| {
        b.iter(|| composite_vesicle(black_box(&spec)).unwrap())
    });
    g.finish();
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

fn transfer_to_refined(c: &mut Criterion) {
    // The mesh-continuation step of a refinement ladder: the grid mesh of α = 3.5,
    // φs = 0.02 (target 2500) carried onto its s = 2 refinement, per target vertex.
    let spec = CompositeSpec::new(3.5, 0.02, 2_500);
    let coarse = composite_vesicle(&spec).unwrap();
    let fine = composite_vesicle(&spec.uniformly_refined(2.0).unwrap()).unwrap();
    eprintln!(
        "transfer: {} facets onto {} vertices ({} facets)",
        coarse.surface.n_facets(),
        fine.surface.n_vertices(),
        fine.surface.n_facets()
    );
    let mut g = c.benchmark_group("transfer_to_refined");
    g.sample_size(10);
    g.throughput(Throughput::Elements(fine.surface.n_vertices() as u64));
    for how in [
        mesh::transfer::Interpolation::Linear,
        mesh::transfer::Interpolation::Phong,
    ] {
        g.bench_function(format!("{how:?}"), |b| {
            b.iter(|| {
                mesh::transfer::transfer(
                    &coarse.surface,
                    coarse.surface.positions(),
                    black_box(fine.surface.positions()),
                    how,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    build,
    build_boundary_layer_1e5,
    geometry_pass,
    transfer_to_refined
);
criterion_main!(benches);
