//! One 1 ms internal step of the simulated plant: a Liang-Rogers wire (stress
//! solve + heat) and the whole joint (both wires and the moment balance); one
//! transforming balance with the rig's solver and with the nested reference.

use criterion::{criterion_group, criterion_main, Criterion};
use smartjoint::model::{PlantParams, Rig};
use std::hint::black_box;

fn plant(c: &mut Criterion) {
    let p = PlantParams::thesis_joint();
    let mut group = c.benchmark_group("plant_step");
    let rig = Rig::new(p).expect("valid");
    let wire = rig.joint().wire;
    // Mid-transformation, so the kinetics do real work.
    let mut state = rig.state().wire_b;
    state.temp_c = 55.0;
    group.bench_function("wire_step", |b| {
        let mut s = state;
        let mut t = 55.0;
        b.iter(|| {
            t = wire.heat(&s, black_box(0.8), 1e-3, 0.0, 20.0);
            s = wire.solve(&s, black_box(0.02), t).expect("converges");
            s.stress_pa
        })
    });
    group.bench_function("joint_step", |b| {
        let mut rig = Rig::new(p).expect("valid");
        rig.step(1.0, 0.0, 2.5).expect("runs"); // mid-bend
        b.iter(|| {
            rig.step(black_box(0.7), 0.0, 1e-3).expect("runs");
            rig.angle_rad()
        })
    });
    // A whole Fig. 11-like cycle (SMA_B at 1 A for 5 s, idle 5 s, SMA_R at
    // 1 A for 5 s, idle 5 s): 20,000 steps, half of them transforming, so
    // the time per element is a fair mean joint step.
    group.throughput(criterion::Throughput::Elements(20_000));
    group.bench_function("joint_cycle_20s", |b| {
        b.iter(|| {
            let mut rig = Rig::new(p).expect("valid");
            for (i_b, i_r) in [(1.0, 0.0), (0.0, 0.0), (0.0, 1.0), (0.0, 0.0)] {
                rig.step(black_box(i_b), i_r, 5.0).expect("runs");
            }
            rig.angle_rad()
        })
    });
    group.throughput(criterion::Throughput::Elements(1));
    // One transforming balance (SMA_B heating mid-bend), from the same
    // committed state each time: the fast solver against the nested reference.
    let mut rig = Rig::new(p).expect("valid");
    rig.step(1.0, 0.0, 2.5).expect("runs");
    let joint = *rig.joint();
    let prev = *rig.state();
    let (t_b, t_r) = (prev.wire_b.temp_c + 0.05, prev.wire_r.temp_c);
    assert!(
        joint.balance(&prev, t_b, t_r).expect("balances").wire_b.xi < prev.wire_b.xi,
        "the benchmarked step must transform"
    );
    group.bench_function("balance_transforming", |b| {
        b.iter(|| {
            joint
                .balance(black_box(&prev), black_box(t_b), t_r)
                .expect("balances")
        })
    });
    group.bench_function("balance_nested_transforming", |b| {
        b.iter(|| {
            joint
                .balance_nested(black_box(&prev), black_box(t_b), t_r)
                .expect("balances")
        })
    });
    group.finish();
}

criterion_group!(benches, plant);
criterion_main!(benches);
