//! Memory of one joint, for firmware authors: one line per type, `NAME: N
//! bytes` (`cargo run -p smartjoint-core --example sizes`). A joint's RAM is
//! its `JointState`; a `JointConfig` may sit in flash or be shared by
//! every joint of the same wire (`JointArray`); a `JointController` holds one of each.

use smartjoint_core::direction::DirectionCheck;
use smartjoint_core::{JointArray, JointConfig, JointController, JointState, ReferenceGenerator};

fn main() {
    let lines = [
        ("JointState<f32>", size_of::<JointState<f32>>()),
        ("JointConfig<f32>", size_of::<JointConfig<f32>>()),
        ("JointController<f32>", size_of::<JointController<f32>>()),
        ("JointArray<f32, 2>", size_of::<JointArray<f32, 2>>()),
        ("DirectionCheck<f32>", size_of::<DirectionCheck<f32>>()),
        (
            "ReferenceGenerator<f32>",
            size_of::<ReferenceGenerator<f32>>(),
        ),
        ("JointState<f64>", size_of::<JointState<f64>>()),
        ("JointConfig<f64>", size_of::<JointConfig<f64>>()),
        ("JointController<f64>", size_of::<JointController<f64>>()),
        ("DirectionCheck<f64>", size_of::<DirectionCheck<f64>>()),
    ];
    for (name, bytes) in lines {
        println!("{name}: {bytes} bytes");
    }
}
