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
//! A second argument `off` runs it without the latent heat booked for the cap.
use smartjoint::core::{ControllerParams, JointConfig, JointController, Setpoint};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args.next().map_or(Ok(100_000), |a| a.parse())?;
    let book = args.next().as_deref() != Some("off");
    let preset = JointConfig::<f64>::thesis_default()?;
    let cfg = if book {
        preset
    } else {
        let params = ControllerParams {
            latent_stroke_rad: None,
            ..*preset.params()
        };
        JointConfig::try_new(*preset.wire(), params)?
    };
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
