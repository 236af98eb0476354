//! A joint controller (`JointConfig<f32>` + `JointState<f32>`) on a Cortex-M4F:
//! a 0 → 20° step on the controller's own nominal plant θ⁺ = θ + Γ u, 400
//! samples (20 s), reported over semihosting. The configuration is built once
//! and only read; the state (the joint's RAM) is what each sample writes.
//! Exit status 0 when the angle settles within 1e-3 rad and no sample had both
//! wires on.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use panic_halt as _;
use smartjoint_core::{JointConfig, JointState, Mode, Profile, ReferenceGenerator};

#[entry]
fn main() -> ! {
    let ok = run();
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {}
}

fn run() -> bool {
    let Ok(cfg) = JointConfig::<f32>::thesis_default() else {
        hprintln!("invalid preset");
        return false;
    };
    let target = 20f32 * core::f32::consts::PI / 180.0;
    let Ok(profile) = Profile::step(0.0, target, 1.0) else {
        return false;
    };
    let Ok(mut reference) = ReferenceGenerator::new(profile, cfg.sample_period_s()) else {
        return false;
    };
    let gamma = cfg.gamma_rad_per_a2();
    let mut state = JointState::new(&cfg);
    let mut angle = 0.0f32;
    let mut both_on = false;
    let mut faults = 0u32;
    for _ in 0..400 {
        let out = state.step(&cfg, reference.next_setpoint(), Some(angle));
        both_on |= out.current_b_a > 0.0 && out.current_r_a > 0.0;
        if matches!(out.mode, Mode::Fault(_)) {
            faults += 1;
        }
        angle += gamma * out.u_applied_a2;
    }
    let error = angle - target;
    hprintln!(
        "joint state: {} bytes, configuration: {} bytes",
        core::mem::size_of::<JointState<f32>>(),
        core::mem::size_of::<JointConfig<f32>>()
    );
    hprintln!("smartjoint firmware example: 400 samples, final angle {} rad, error {} rad, both wires on: {}, faults: {}", angle, error, both_on, faults);
    error.abs() < 1e-3 && !both_on && faults == 0
}
