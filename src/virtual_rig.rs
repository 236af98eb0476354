//! The virtual rig: both emulators on ptys, driven by the model's physics.
//! The supply's output currents heat the simulated wires; the simulated
//! angle turns the tracker's tip sensor (base fixed, joint axis = x).

use smartjoint_hw::aurora::device::AuroraDevice;
use smartjoint_hw::aurora::geometry::{rotate, Vec3};
use smartjoint_hw::cpx::device::CpxDevice;
use smartjoint_hw::pty::{lock, Emulator};
use smartjoint_model::{ModelError, PlantParams, Rig};

/// The tracker's `Freeze Tag:` (a revision whose clients ask for BX frames).
pub const FREEZE_TAG: &str = "AURORA Rev 015";
/// The base sensor's port handle.
pub const BASE_HANDLE: u8 = 0x0A;
/// The tip sensor's port handle.
pub const TIP_HANDLE: u8 = 0x0B;

/// The joint axis the virtual tracker uses.
pub const JOINT_AXIS: Vec3 = [1.0, 0.0, 0.0];
/// The base sensor's axis.
pub const BASE_AXIS: Vec3 = [0.0, 0.0, 1.0];

/// The emulated bench around a simulated joint.
pub struct VirtualRig {
    /// The supply emulator (output 1 → SMA_B, output 2 → SMA_R).
    pub psu: Emulator<CpxDevice>,
    /// The tracker emulator (0x0A base, 0x0B tip).
    pub tracker: Emulator<AuroraDevice>,
    /// The simulated joint.
    pub rig: Rig,
}

impl VirtualRig {
    /// Starts both emulators around a rig at rest.
    pub fn new(plant: PlantParams, freeze_tag: &str) -> Result<Self, String> {
        let rig = Rig::new(plant).map_err(|e| e.to_string())?;
        let psu = Emulator::spawn(CpxDevice::new()).map_err(|e| e.to_string())?;
        let device = AuroraDevice::new(2, freeze_tag).map_err(|e| e.to_string())?;
        let tracker = Emulator::spawn(device).map_err(|e| e.to_string())?;
        let mut v = Self { psu, tracker, rig };
        v.publish();
        Ok(v)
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
        let mut t = lock(self.tracker.device());
        if let [base, tip, ..] = t.sensors.as_mut_slice() {
            base.axis = BASE_AXIS;
            tip.axis = rotate(BASE_AXIS, JOINT_AXIS, s.theta_rad);
        }
    }
}
