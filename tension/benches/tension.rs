//! Criterion benches: one Figure 5 curve and the nine-curve set (D = 10/30/50 µm × 30/50/70 wt%)
//! at rtol 1e-8, for each solver (the convolution solver against the general integrators).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tension::products::{figure_5_curve, FIGURE5_DIAMETERS_UM, PAPER_COMPOSITIONS_WT};
use tension::{Method, SolverOptions};

fn bench_figure5(c: &mut Criterion) {
    let opts = SolverOptions::with_rtol(1e-8);
    let mut g = c.benchmark_group("figure5_curve_70wt_30um");
    for method in Method::ALL {
        g.bench_function(method.name(), |b| {
            b.iter(|| figure_5_curve(Some(70.0), black_box(30.0), method, &opts).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("figure5_nine_curves");
    for method in Method::ALL {
        g.bench_function(method.name(), |b| {
            b.iter(|| {
                for &d in &FIGURE5_DIAMETERS_UM {
                    for &wt in &PAPER_COMPOSITIONS_WT {
                        black_box(figure_5_curve(Some(wt), d, method, &opts).unwrap());
                    }
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_figure5);
criterion_main!(benches);
