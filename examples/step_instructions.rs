//! Runs `JointController<f64>::step` N times on the controller's own nominal
//! plant holding 0.35 rad, for counting instructions per step, which unlike
//! wall time does not depend on the machine or the stack's placement:
//!
//! ```sh
//! cargo build --release --example step_instructions
//! for n in 100000 200000; do
//!   valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
//!     target/release/examples/step_instructions $n
//! done   # (I refs of the second − the first) / 100,000 = instructions per step
//! ```
//!
//! A second argument `off` runs it without the latent heat booked for the cap;
//! `bare` with every option off (book, T_max cap, interlock, stall and
//! unreachable rules, preview, power feedback: the DISMC, the arbiter and the
//! estimators); `pid` runs the `pid` crate's `next_control_output` instead, the
//! baseline of the criterion benchmark, with its gains.
use smartjoint::core::{ControllerParams, JointConfig, JointController, Setpoint};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args.next().map_or(Ok(100_000), |a| a.parse())?;
    let variant = args.next().unwrap_or_default();
    let preset = JointConfig::<f64>::thesis_default()?;
    let params = *preset.params();
    let params = match variant.as_str() {
        "" => params,
        "off" => ControllerParams {
            latent_stroke_rad: None,
            ..params
        },
        "bare" => ControllerParams {
            latent_stroke_rad: None,
            max_temperature_c: None,
            interlock_threshold_c: None,
            stall_detection: false,
            unreachable_time_s: None,
            preview: None,
            power_feedback: false,
            ..params
        },
        "pid" => return pid_crate(steps, preset.dismc().plant().gamma.x),
        other => return Err(format!("unknown variant {other} (off, bare or pid)").into()),
    };
    let cfg = JointConfig::try_new(*preset.wire(), params)?;
    let gamma = cfg.dismc().plant().gamma.x;
    let mut ctl = JointController::new(cfg);
    let (mut theta, mut applied) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        let out = ctl.step(
            std::hint::black_box(Setpoint::hold(0.35)),
            std::hint::black_box(Some(theta)),
        );
        // The stand-in plant of the criterion benchmark: Γ u and a 1 mrad drift.
        theta += gamma * out.u_applied_a2 - 0.001;
        applied += out.u_applied_a2;
    }
    println!("{steps} steps, Σ u applied {applied:.6} A² samples");
    Ok(())
}

/// The `pid` crate on the same stand-in plant (the benchmark's gains per 50 ms sample).
fn pid_crate(steps: u64, gamma: f64) -> Result<(), Box<dyn std::error::Error>> {
    let tau = 0.05;
    let mut pid = pid::Pid::new(0.35f64, 2.25);
    pid.p(1.9, 2.25).i(0.95 * tau, 2.25).d(0.05 / tau, 2.25);
    let (mut theta, mut applied) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        let out = pid.next_control_output(std::hint::black_box(theta));
        theta += gamma * out.output - 0.001;
        applied += out.output;
    }
    println!("{steps} steps of the pid crate, Σ output {applied:.6}");
    Ok(())
}
