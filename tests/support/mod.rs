//! One emulated joint for the facade's bench tests: the rig's physics behind
//! the supply and tracker emulators on pseudo-terminals, the drivers
//! connected to them as a client would, and the thesis controller with a
//! 20° step from the core's own reference generator.

use smartjoint::virtual_rig::{VirtualRig, JOINT_AXIS};
use smartjoint_core::{ControllerParams, JointConfig, JointController};
use smartjoint_core::{Profile, ReferenceGenerator};
use smartjoint_hw::aurora::AuroraTracker;
use smartjoint_hw::bench::EmtJoint;
use smartjoint_hw::cpx::CpxSupply;
use smartjoint_model::PlantParams;
use std::time::Duration;

/// A pseudo-terminal opened as the drivers' line.
pub fn open(path: &str) -> serialport::TTYPort {
    serialport::new(path, 9600)
        .timeout(Duration::from_millis(20))
        .open_native()
        .expect("pty opens")
}

/// The emulated bench of one thesis joint and everything the loop needs on it.
pub struct VirtualJoint {
    pub world: VirtualRig,
    pub psu: CpxSupply<serialport::TTYPort>,
    pub sensor: EmtJoint<serialport::TTYPort>,
    pub controller: JointController<f64>,
    /// 0 → 20° at 0.5 s, every 50 ms.
    pub reference: ReferenceGenerator<f64>,
}

/// The thesis joint at rest with its devices connected.
pub fn virtual_joint() -> VirtualJoint {
    let plant = PlantParams::thesis_joint();
    let world = VirtualRig::new(plant, "AURORA Rev 015").expect("emulators start");
    // Generous, so a loaded CI machine never times out a healthy reply.
    let timeout = Duration::from_millis(500);
    let psu = CpxSupply::connect(open(world.psus[0].path()), 12.0, timeout).expect("supply");
    let tracker =
        AuroraTracker::connect(open(world.tracker.path()), true, timeout).expect("tracker");
    let sensor = EmtJoint::new(tracker, 0x0A, 0x0B, JOINT_AXIS);
    let cfg =
        JointConfig::try_new(plant.wire, ControllerParams::for_wire(&plant.wire)).expect("valid");
    let reference = ReferenceGenerator::new(
        Profile::step(0.0, 20f64.to_radians(), 0.5).expect("valid"),
        0.05,
    )
    .expect("valid");
    VirtualJoint {
        world,
        psu,
        sensor,
        controller: JointController::new(cfg),
        reference,
    }
}
