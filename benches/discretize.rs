//! Exact ZOH discretization of 1-, 2- and 4-state plants.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::SMatrix;
use smartjoint::core::zoh;
use std::hint::black_box;

fn discretize(c: &mut Criterion) {
    let mut group = c.benchmark_group("discretize");
    let a1 = SMatrix::<f64, 1, 1>::new(-0.3);
    let b1 = SMatrix::<f64, 1, 1>::new(3.2);
    group.bench_function("n1", |b| b.iter(|| zoh(black_box(&a1), &b1, 0.05)));
    let a2 = SMatrix::<f64, 2, 2>::new(-1.0, 0.5, 1.0, -3.0);
    let b2 = SMatrix::<f64, 2, 1>::new(1.0, 0.2);
    group.bench_function("n2", |b| b.iter(|| zoh(black_box(&a2), &b2, 0.05)));
    let a4 = SMatrix::<f64, 4, 4>::from_fn(|i, j| {
        if i == j {
            -1.0 - i as f64
        } else {
            0.1 * (i + 2 * j) as f64
        }
    });
    let b4 = SMatrix::<f64, 4, 2>::from_fn(|i, j| (i + j) as f64 * 0.5);
    group.bench_function("n4", |b| b.iter(|| zoh(black_box(&a4), &b4, 0.05)));
    group.finish();
}

criterion_group!(benches, discretize);
criterion_main!(benches);
