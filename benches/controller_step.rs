//! One `JointController::step` (DISMC + DOB + arbiter + two thermal estimators).

use criterion::{criterion_group, criterion_main, Criterion};
use smartjoint::core::{JointConfig, JointController, Setpoint};
use std::hint::black_box;

fn controller_step(c: &mut Criterion) {
    let cfg64 = JointConfig::<f64>::thesis_default().expect("valid preset");
    let cfg32 = JointConfig::<f32>::thesis_default().expect("valid preset");
    let gamma64 = cfg64.dismc().plant().gamma.x;
    let gamma32 = cfg32.dismc().plant().gamma.x;
    let mut group = c.benchmark_group("controller_step");
    group.bench_function("f64", |b| {
        let mut ctl = JointController::new(cfg64);
        let mut theta = 0.0f64;
        b.iter(|| {
            let out = ctl.step(black_box(Setpoint::hold(0.35)), black_box(Some(theta)));
            theta += gamma64 * out.u_applied_a2 - 0.001;
            out
        })
    });
    group.bench_function("f32", |b| {
        let mut ctl = JointController::new(cfg32);
        let mut theta = 0.0f32;
        b.iter(|| {
            let out = ctl.step(black_box(Setpoint::hold(0.35)), black_box(Some(theta)));
            theta += gamma32 * out.u_applied_a2 - 0.001;
            out
        })
    });
    group.finish();
}

criterion_group!(benches, controller_step);
criterion_main!(benches);
