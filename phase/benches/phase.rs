//! Benchmarks: φs(T) evaluation (nanoseconds per call) and the liquidus fits.

use criterion::{criterion_group, criterion_main, Criterion};
use phase::{
    liquidus::{MonotoneCubic, PaperPolynomial},
    LiquidusTable, Membrane, SolidFraction,
};
use std::hint::black_box;

fn solid_area_fraction(c: &mut Criterion) {
    let m = Membrane::from_wt_percent(50.0).unwrap();
    c.bench_function("solid_area_fraction/monotone/50wt/34C", |b| {
        b.iter(|| m.solid_area_fraction(black_box(34.0)).unwrap())
    });
    c.bench_function("d_solid_area_fraction_dt/monotone/50wt/34C", |b| {
        b.iter(|| m.d_solid_area_fraction_dt(black_box(34.0)).unwrap())
    });
    let p = std::sync::Arc::new(PaperPolynomial::fit(&LiquidusTable::embedded()).unwrap());
    let mp = Membrane::try_new(m.dppc_mole_fraction(), p, Default::default()).unwrap();
    c.bench_function("solid_area_fraction/paper-polynomial/50wt/34C", |b| {
        b.iter(|| mp.solid_area_fraction(black_box(34.0)).unwrap())
    });
}

fn fits(c: &mut Criterion) {
    let table = LiquidusTable::embedded();
    c.bench_function("fit/monotone", |b| {
        b.iter(|| MonotoneCubic::fit(black_box(&table)).unwrap())
    });
    c.bench_function("fit/paper-polynomial (SVD + validity scan)", |b| {
        b.iter(|| PaperPolynomial::fit(black_box(&table)).unwrap())
    });
}

criterion_group!(benches, solid_area_fraction, fits);
criterion_main!(benches);
