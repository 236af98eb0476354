//! The virtual rig: both emulators on ptys, driven by the model's physics.
//! The supply's output currents heat the simulated wires; the simulated
//! angle turns the tracker's tip sensor about the joint axis. The whole
//! setup may be mounted at any orientation in the tracker's volume
//! ([`VirtualRig::mounted`]); the tracker then reports real quaternions of
//! the rotated coils, as a bench on a table at an angle would.

use smartjoint_hw::aurora::device::AuroraDevice;
use smartjoint_hw::aurora::geometry::{
    quat_about, quat_mul, quaternion_for_axis, rotate_by, Quat, Vec3,
};
use smartjoint_hw::cpx::device::CpxDevice;
use smartjoint_hw::pty::{lock, Emulator};
use smartjoint_model::{ModelError, PlantParams, Rig};

/// The tracker's `Freeze Tag:` (a revision whose clients ask for BX frames).
pub const FREEZE_TAG: &str = "AURORA Rev 015";
/// The base sensor's port handle.
pub const BASE_HANDLE: u8 = 0x0A;
/// The tip sensor's port handle.
pub const TIP_HANDLE: u8 = 0x0B;

/// The joint axis in the setup's own frame (the tracker's, unless mounted).
pub const JOINT_AXIS: Vec3 = [1.0, 0.0, 0.0];
/// The base sensor's axis in the setup's own frame.
pub const BASE_AXIS: Vec3 = [0.0, 0.0, 1.0];
/// The coils' roll about their own axes in the setup, rad (arbitrary: a
/// 5-DOF coil does not measure it).
const COIL_ROLL_RAD: f64 = 0.7;

/// The emulated bench around a simulated joint.
pub struct VirtualRig {
    /// The supply emulator (output 1 → SMA_B, output 2 → SMA_R).
    pub psu: Emulator<CpxDevice>,
    /// The tracker emulator (0x0A base, 0x0B tip).
    pub tracker: Emulator<AuroraDevice>,
    /// The simulated joint.
    pub rig: Rig,
    /// The setup's orientation in the tracker's frame.
    mounting: Quat,
}

impl VirtualRig {
    /// Starts both emulators around a rig at rest.
    pub fn new(plant: PlantParams, freeze_tag: &str) -> Result<Self, String> {
        Self::mounted(plant, freeze_tag, [1.0, 0.0, 0.0, 0.0])
    }

    /// The same, with the whole setup turned by `mounting` (a unit
    /// quaternion) in the tracker's frame.
    pub fn mounted(plant: PlantParams, freeze_tag: &str, mounting: Quat) -> Result<Self, String> {
        let n = mounting.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !(n.is_finite() && n > 1e-9) {
            return Err("the mounting quaternion must be finite and non-zero".into());
        }
        let rig = Rig::new(plant).map_err(|e| e.to_string())?;
        let psu = Emulator::spawn(CpxDevice::new()).map_err(|e| e.to_string())?;
        let device = AuroraDevice::new(2, freeze_tag).map_err(|e| e.to_string())?;
        let tracker = Emulator::spawn(device).map_err(|e| e.to_string())?;
        let mounting = mounting.map(|c| c / n);
        let mut v = Self {
            psu,
            tracker,
            rig,
            mounting,
        };
        v.publish();
        Ok(v)
    }

    /// The true joint axis in the tracker's frame (what a calibration should find).
    pub fn joint_axis(&self) -> Vec3 {
        rotate_by(self.mounting, JOINT_AXIS)
    }

    /// Advances the physics by `dt_s` with the currents the supply delivers now.
    pub fn advance(&mut self, dt_s: f64) -> Result<(), ModelError> {
        let (ib, ir) = {
            let d = lock(self.psu.device());
            (d.outputs[0].measured().1, d.outputs[1].measured().1)
        };
        self.rig.step(ib, ir, dt_s)?;
        self.publish();
        Ok(())
    }

    /// Pushes the wires' resistance to the supply and the angle to the tracker.
    fn publish(&mut self) {
        let s = *self.rig.state();
        {
            // The supply's voltage readback is then I·R(ξ) of the wire it drives.
            let (r_b, r_r) = self.rig.resistances_ohm();
            let mut d = lock(self.psu.device());
            d.set_load(1, r_b);
            d.set_load(2, r_r);
        }
        // Each coil: rolled about its own axis, pointed along BASE_AXIS, the
        // tip then turned by θ about the joint axis, all turned by the mounting.
        let coil = quat_mul(
            quaternion_for_axis(BASE_AXIS),
            quat_about([0.0, 0.0, 1.0], COIL_ROLL_RAD),
        );
        let bend = quat_about(JOINT_AXIS, s.theta_rad);
        let mut t = lock(self.tracker.device());
        if let [base, tip, ..] = t.sensors.as_mut_slice() {
            base.orientation = quat_mul(self.mounting, coil);
            tip.orientation = quat_mul(self.mounting, quat_mul(bend, coil));
        }
    }
}
