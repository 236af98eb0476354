//! One controller sample: our `JointController::step` (DISMC + DOB + arbiter +
//! two thermal estimators) in f64 and f32, with its preview window and the
//! power reading (`step_preview` + `record_power`), without the latent heat
//! booked for the T_max cap (`latent_stroke_rad` off), the same joint controller with the
//! PID law, the `pid` crate's bare PID step, and a hand-written P law — in the
//! same run, so the ratios show what the robustness costs. One run is one
//! stack placement: `scripts/bench-placements.sh` runs several (BENCHMARKS-HISTORY.md).

use criterion::{criterion_group, criterion_main, Criterion};
use smartjoint::core::{
    ControllerParams, JointConfig, JointController, PidGains, Setpoint, WireParams,
};
use std::hint::black_box;

/// A plant stand-in cheap enough not to dominate: the nominal model with a drift.
fn closed<
    T: Copy + std::ops::Mul<Output = T> + std::ops::Add<Output = T> + std::ops::Sub<Output = T>,
>(
    theta: T,
    gamma: T,
    u: T,
    drift: T,
) -> T {
    theta + gamma * u - drift
}

/// Times one `step` of a controller on `cfg` holding 0.35 rad against the
/// stand-in plant (Γ = `gamma`, a drift of 1 mrad per sample).
fn bench_step<T: nalgebra::RealField + Copy>(
    b: &mut criterion::Bencher,
    cfg: JointConfig<T>,
    gamma: T,
) {
    let (hold, drift): (T, T) = (nalgebra::convert(0.35), nalgebra::convert(0.001));
    let mut ctl = JointController::new(cfg);
    let mut theta = T::zero();
    b.iter(|| {
        let out = ctl.step(black_box(Setpoint::hold(hold)), black_box(Some(theta)));
        theta = closed(theta, gamma, out.u_applied_a2, drift);
        out
    })
}

fn controller_step(c: &mut Criterion) {
    let wire = WireParams::<f64>::thesis_table1();
    let cfg64 = JointConfig::<f64>::thesis_default().expect("valid preset");
    let cfg32 = JointConfig::<f32>::thesis_default().expect("valid preset");
    let cfg_pid = JointConfig::try_new(
        wire,
        ControllerParams::for_wire(&wire).pid(PidGains::baseline()),
    )
    .expect("valid");
    let gamma64 = cfg64.dismc().plant().gamma.x;
    let gamma32 = cfg32.dismc().plant().gamma.x;
    let mut group = c.benchmark_group("controller_step");
    group.bench_function("dismc_f64", |b| bench_step(b, cfg64, gamma64));
    group.bench_function("dismc_preview_power_f64", |b| {
        // The full sample the simulated rig and the bench run: a 200-sample
        // preview window (a held reference: the preview reads it and finds
        // no reversal) and the supply's power reading afterwards.
        let window = cfg64.params().preview.map_or(1, |p| p.window_samples) as usize;
        let ahead = vec![0.35f64; window];
        let mut ctl = JointController::new(cfg64);
        let mut theta = 0.0f64;
        b.iter(|| {
            let out = ctl.step_preview(black_box(0.35), black_box(&ahead), black_box(Some(theta)));
            ctl.record_power(
                Some(out.current_b_a * out.current_b_a * 0.85),
                Some(out.current_r_a * out.current_r_a * 0.85),
            );
            theta = closed(theta, gamma64, out.u_applied_a2, 0.001);
            out
        })
    });
    group.bench_function("dismc_no_latent_book_f64", |b| {
        let cfg = JointConfig::try_new(
            wire,
            ControllerParams {
                latent_stroke_rad: None,
                ..*cfg64.params()
            },
        )
        .expect("valid");
        bench_step(b, cfg, gamma64)
    });
    group.bench_function("dismc_f32", |b| bench_step(b, cfg32, gamma32));
    group.bench_function("joint_pid_law_f64", |b| bench_step(b, cfg_pid, gamma64));
    group.bench_function("pid_crate_f64", |b| {
        // The baseline's gains per sample of τ = 50 ms: K_i τ and K_d / τ.
        let tau = 0.05;
        let mut pid = pid::Pid::new(0.35f64, 2.25);
        pid.p(1.9, 2.25).i(0.95 * tau, 2.25).d(0.05 / tau, 2.25);
        let mut theta = 0.0f64;
        b.iter(|| {
            let out = pid.next_control_output(black_box(theta));
            theta = closed(theta, gamma64, out.output, 0.001);
            out.output
        })
    });
    group.bench_function("bare_p_law_f64", |b| {
        let mut theta = 0.0f64;
        b.iter(|| {
            let u = (1.9 * (black_box(0.35) - theta)).clamp(-2.25, 2.25);
            theta = closed(theta, gamma64, u, 0.001);
            u
        })
    });
    group.finish();
}

criterion_group!(benches, controller_step);
criterion_main!(benches);
