//! The general N-state DISMC law (step + applied) for N = 1, 2, 4 states
//! (M = 1, 1, 2 inputs).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{SMatrix, SVector};
use smartjoint::core::{zoh, AntiWindup, Dismc, DismcConfig};
use std::hint::black_box;

fn law<const N: usize, const M: usize>(
    a: SMatrix<f64, N, N>,
    b: SMatrix<f64, N, M>,
    c: SMatrix<f64, M, N>,
) -> Dismc<f64, N, M> {
    let plant = zoh(&a, &b, 0.05).expect("valid");
    let g = SMatrix::<f64, M, M>::identity() * 0.1;
    Dismc::new(
        DismcConfig::try_new(plant, c, g, true, 0.0, AntiWindup::BackCalculation).expect("valid"),
    )
}

fn general(c: &mut Criterion) {
    let mut group = c.benchmark_group("general_dismc");
    let mut one = law(
        SMatrix::<f64, 1, 1>::new(-0.3),
        SMatrix::<f64, 1, 1>::new(3.2),
        SMatrix::<f64, 1, 1>::new(1.0),
    );
    group.bench_function("n1_m1", |bch| {
        let x = SVector::<f64, 1>::new(0.2);
        let r = SVector::<f64, 1>::new(0.35);
        bch.iter(|| {
            let s = one.step(black_box(&x), &r, &r).expect("finite");
            one.applied(&s.u, &s.u);
            s.u
        })
    });
    #[rustfmt::skip]
    let mut two = law(
        SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 1.0, -3.0),
        SMatrix::<f64, 2, 1>::new(1.0, 0.0),
        SMatrix::<f64, 1, 2>::new(1.0, 0.0),
    );
    group.bench_function("n2_m1", |bch| {
        let x = SVector::<f64, 2>::new(0.2, 0.1);
        let r = SVector::<f64, 1>::new(0.35);
        bch.iter(|| {
            let s = two.step(black_box(&x), &r, &r).expect("finite");
            two.applied(&s.u, &s.u);
            s.u
        })
    });
    #[rustfmt::skip]
    let mut four = law(
        SMatrix::<f64, 4, 4>::new(-1.0, 0.0, 0.0, 0.0, 1.0, -3.0, 0.0, 0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, 2.0, -1.0),
        SMatrix::<f64, 4, 2>::new(1.0, 0.2, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
        SMatrix::<f64, 2, 4>::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
    );
    group.bench_function("n4_m2", |bch| {
        let x = SVector::<f64, 4>::new(0.2, 0.1, -0.1, 0.0);
        let r = SVector::<f64, 2>::new(0.35, -0.2);
        bch.iter(|| {
            let s = four.step(black_box(&x), &r, &r).expect("finite");
            four.applied(&s.u, &s.u);
            s.u
        })
    });
    group.finish();
}

criterion_group!(benches, general);
criterion_main!(benches);
