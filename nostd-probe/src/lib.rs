//! Links smartjoint-core into a `#![no_std]` staticlib with its own panic
//! handler. If anything in the core's dependency graph pulls in std, this
//! fails to build with E0152 (duplicate lang item `panic_impl`).
#![no_std]

extern crate smartjoint_core;

use smartjoint_core::{JointConfig, JointOutput, JointState, Setpoint};

/// One control sample, kept out of line so its code size can be read with `nm`.
#[inline(never)]
#[no_mangle]
pub fn smartjoint_probe_step(
    cfg: &JointConfig<f32>,
    state: &mut JointState<f32>,
    setpoint: Setpoint<f32>,
    measured: Option<f32>,
) -> JointOutput<f32> {
    state.step(cfg, setpoint, measured)
}

/// Runs 100 samples of the thesis-default controller on its nominal plant
/// and returns the final angle in rad (NaN if the preset were invalid).
#[no_mangle]
pub extern "C" fn smartjoint_probe_run(target_rad: f32) -> f32 {
    let Ok(cfg) = JointConfig::<f32>::thesis_default() else {
        return f32::NAN;
    };
    let gamma = cfg.gamma_rad_per_a2();
    let mut state = JointState::new(&cfg);
    let mut angle = 0.0f32;
    for _ in 0..100 {
        let out = smartjoint_probe_step(&cfg, &mut state, Setpoint::hold(target_rad), Some(angle));
        angle += gamma * out.u_applied_a2;
    }
    angle
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
