//! Whole runs: sine-0.04 with the DISMC (100 s simulated) and its CSV, and the whole
//! `smartjoint thesis` suite (all its runs, ablations included: ≈ 2.5 s on a quiet machine;
//! opt-in, `SMARTJOINT_BENCH_SUITE=1`).

use criterion::{criterion_group, criterion_main, Criterion};
use smartjoint::core::ControllerParams;
use smartjoint::experiments::{report, scenario, suite};
use std::time::Duration;

fn scenarios(c: &mut Criterion) {
    let sc = scenario::by_name("sine-0.04")
        .expect("builds")
        .expect("exists");
    let p = ControllerParams::for_wire(&sc.controller_model);
    let mut group = c.benchmark_group("scenario");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    group.bench_function("sine_0.04_dismc", |b| {
        b.iter(|| scenario::run(&sc, p, 1).expect("runs"))
    });
    group.finish();
    // The CSV of that run (2,000 samples, 14 columns), as `smartjoint simulate` and the suite write it.
    let run = scenario::run(&sc, p, 1).expect("runs");
    c.bench_function("report/csv_sine_0.04", |b| b.iter(|| report::csv(&run)));
    if std::env::var_os("SMARTJOINT_BENCH_SUITE").is_some() {
        let out = std::env::temp_dir().join("smartjoint-bench-suite");
        let mut group = c.benchmark_group("scenario");
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(300));
        group.bench_function("thesis_suite", |b| {
            b.iter(|| suite::run_suite(&out, 1, &|_, _| {}, &|| false).expect("runs"))
        });
        group.finish();
    }
}

criterion_group!(benches, scenarios);
criterion_main!(benches);
