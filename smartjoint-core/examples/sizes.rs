//! Memory of one joint, for firmware authors: one line per type, `NAME: N
//! bytes` (`cargo run -p smartjoint-core --example sizes`). A
//! `JointController` holds its `JointConfig`; the rest is its own state.

use smartjoint_core::direction::DirectionCheck;
use smartjoint_core::{JointConfig, JointController, ReferenceGenerator};

fn main() {
    let lines = [
        ("JointConfig<f32>", size_of::<JointConfig<f32>>()),
        ("JointController<f32>", size_of::<JointController<f32>>()),
        (
            "JointController<f32> less its JointConfig",
            size_of::<JointController<f32>>() - size_of::<JointConfig<f32>>(),
        ),
        ("DirectionCheck<f32>", size_of::<DirectionCheck<f32>>()),
        (
            "ReferenceGenerator<f32>",
            size_of::<ReferenceGenerator<f32>>(),
        ),
        ("JointConfig<f64>", size_of::<JointConfig<f64>>()),
        ("JointController<f64>", size_of::<JointController<f64>>()),
        ("DirectionCheck<f64>", size_of::<DirectionCheck<f64>>()),
    ];
    for (name, bytes) in lines {
        println!("{name}: {bytes} bytes");
    }
}
