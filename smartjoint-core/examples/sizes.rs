//! Memory of one joint, for firmware authors (and the configuration/state
//! split question): `cargo run -p smartjoint-core --example sizes`.

use smartjoint_core::{JointConfig, JointController};

fn main() {
    for (name, config, controller) in [
        (
            "f32",
            size_of::<JointConfig<f32>>(),
            size_of::<JointController<f32>>(),
        ),
        (
            "f64",
            size_of::<JointConfig<f64>>(),
            size_of::<JointController<f64>>(),
        ),
    ] {
        println!(
            "{name}: JointConfig {config} B, JointController {controller} B (its own state: {} B)",
            controller - config
        );
    }
}
