//! The virtual rig: the emulators on ptys, driven by the model's physics.
//! One CPX200DP emulator per joint (output 1 → SMA_B, output 2 → SMA_R, as two
//! real supplies drive two joints) and one Aurora emulator with a chain of
//! coils (base, then one per joint tip). The supplies' output currents heat
//! the simulated wires; each simulated angle turns the coils beyond its joint
//! about the joint axis (joints in series, thesis §4.7). The whole setup may
//! be mounted at any orientation in the tracker's volume
//! ([`VirtualRig::mounted`]); the tracker then reports real quaternions of
//! the rotated coils, as a bench on a table at an angle would. The coils are
//! exact unless [`VirtualRig::with_sensor_noise`] gives them the simulated
//! EMT's orientation noise and lost frames.

use smartjoint_hw::aurora::device::AuroraDevice;
use smartjoint_hw::aurora::geometry::{
    quat_about, quat_mul, quaternion_for_axis, rotate_by, Quat, Vec3,
};
use smartjoint_hw::cpx::device::CpxDevice;
use smartjoint_hw::pty::{lock, Emulator};
use smartjoint_model::{EmtFrames, ModelError, PlantParams, Rig, SensorParams};

/// The tracker's `Freeze Tag:` (a revision whose clients ask for BX frames).
pub const FREEZE_TAG: &str = "AURORA Rev 015";
/// The base sensor's port handle.
pub const BASE_HANDLE: u8 = 0x0A;
/// The tip sensor's port handle (of the first joint; joint j's tip is 0x0B + j).
pub const TIP_HANDLE: u8 = 0x0B;
/// The most joints the virtual rig emulates (the Aurora's 8 coils, one the base).
pub const MAX_JOINTS: usize = 7;

/// The joint axis in the setup's own frame (the tracker's, unless mounted).
pub const JOINT_AXIS: Vec3 = [1.0, 0.0, 0.0];
/// The base sensor's axis in the setup's own frame.
pub const BASE_AXIS: Vec3 = [0.0, 0.0, 1.0];
/// The coils' roll about their own axes in the setup, rad (arbitrary: a
/// 5-DOF coil does not measure it).
const COIL_ROLL_RAD: f64 = 0.7;

/// The emulated bench around simulated joints.
pub struct VirtualRig {
    /// One supply emulator per joint (output 1 → SMA_B, output 2 → SMA_R).
    pub psus: Vec<Emulator<CpxDevice>>,
    /// The tracker emulator (0x0A base, 0x0B + j the tip of joint j).
    pub tracker: Emulator<AuroraDevice>,
    /// The simulated joints, base outwards.
    pub rigs: Vec<Rig>,
    /// The setup's orientation in the tracker's frame.
    mounting: Quat,
    /// Each coil's noise and lost frames, when the tracker is not ideal.
    frames: Option<EmtFrames>,
    /// A miswired bench: output 1 drives SMA_R and output 2 SMA_B.
    swapped: bool,
}

/// Why the emulated bench could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VirtualRigError {
    /// Not 1 to [`MAX_JOINTS`] joints.
    #[error("the virtual rig emulates 1 to {MAX_JOINTS} joints, not {0}")]
    JointCount(usize),
    /// A mounting quaternion that is zero or not finite.
    #[error("the mounting quaternion must be finite and non-zero")]
    Mounting,
    /// A plant's parameters, or the sensors' noise, rejected by the rig.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// An emulator's pseudo-terminal could not be opened.
    #[error("emulator: {0}")]
    Pty(#[from] std::io::Error),
    /// The tracker emulator refused its configuration.
    #[error("tracker emulator: {0}")]
    Tracker(#[from] smartjoint_hw::aurora::device::DeviceConfigError),
}

impl VirtualRig {
    /// One joint at rest, the setup as the tracker's axes.
    pub fn new(plant: PlantParams, freeze_tag: &str) -> Result<Self, VirtualRigError> {
        Self::mounted(plant, freeze_tag, [1.0, 0.0, 0.0, 0.0])
    }

    /// One joint, the whole setup turned by `mounting` (a unit quaternion) in
    /// the tracker's frame.
    pub fn mounted(
        plant: PlantParams,
        freeze_tag: &str,
        mounting: Quat,
    ) -> Result<Self, VirtualRigError> {
        Self::chain(&[plant], freeze_tag, mounting)
    }

    /// Joints in series, one plant each (1 to [`MAX_JOINTS`]), mounted by `mounting`.
    pub fn chain(
        plants: &[PlantParams],
        freeze_tag: &str,
        mounting: Quat,
    ) -> Result<Self, VirtualRigError> {
        if !(1..=MAX_JOINTS).contains(&plants.len()) {
            return Err(VirtualRigError::JointCount(plants.len()));
        }
        let n = mounting.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !(n.is_finite() && n > 1e-9) {
            return Err(VirtualRigError::Mounting);
        }
        let rigs = plants
            .iter()
            .map(|p| Rig::new(*p))
            .collect::<Result<Vec<_>, _>>()?;
        let psus = plants
            .iter()
            .map(|_| Emulator::spawn(CpxDevice::new()))
            .collect::<Result<Vec<_>, _>>()?;
        let device = AuroraDevice::new(plants.len() + 1, freeze_tag)?;
        let tracker = Emulator::spawn(device)?;
        let mut v = Self {
            psus,
            tracker,
            rigs,
            mounting: mounting.map(|c| c / n),
            frames: None,
            swapped: false,
        };
        v.publish();
        Ok(v)
    }

    /// The tracker's coils with `sensors`' EMT orientation noise (each coil's
    /// bend, normal, σ = `emt_orientation_noise_rad`) and lost frames (each
    /// coil reported MISSING with `emt_missing_probability`), drawn anew at
    /// every [`Self::advance`] from `seed`, as `simulate --sensor emt` draws
    /// them. The rig then owns every coil's `missing` flag (fault injection
    /// through it is for the exact tracker).
    pub fn with_sensor_noise(
        mut self,
        sensors: &SensorParams,
        seed: u64,
    ) -> Result<Self, VirtualRigError> {
        self.frames = Some(EmtFrames::new(sensors, seed)?);
        self.publish();
        Ok(self)
    }

    /// A miswired bench (fault injection): every supply's output 1 drives
    /// the joint's SMA_R and output 2 its SMA_B.
    pub fn with_swapped_wires(mut self) -> Self {
        self.swap_wires();
        self
    }

    /// Swaps every joint's two wires on its supply's outputs (see
    /// [`Self::with_swapped_wires`]; a second call restores them).
    pub fn swap_wires(&mut self) {
        self.swapped = !self.swapped;
        self.publish();
    }

    /// The first joint's supply emulator.
    pub fn psu(&self) -> &Emulator<CpxDevice> {
        &self.psus[0]
    }

    /// The true joint axis in the tracker's frame (what a calibration should find).
    pub fn joint_axis(&self) -> Vec3 {
        rotate_by(self.mounting, JOINT_AXIS)
    }

    /// The tracker's handles from the base outwards.
    pub fn chain_handles(&self) -> Vec<u8> {
        (0..=self.rigs.len())
            .map(|i| BASE_HANDLE + i as u8)
            .collect()
    }

    /// Every supply output's state as the emulators hold it (joint 1's SMA_B, SMA_R, joint 2's, …).
    pub fn outputs_on(&self) -> Vec<bool> {
        self.psus
            .iter()
            .flat_map(|p| {
                let d = lock(p.device());
                [d.outputs[0].on, d.outputs[1].on]
            })
            .collect()
    }

    /// Whether any supply output is on, as the emulators hold it.
    pub fn any_output_on(&self) -> bool {
        self.outputs_on().contains(&true)
    }

    /// Advances the physics by `dt_s` with the currents the supplies deliver now.
    pub fn advance(&mut self, dt_s: f64) -> Result<(), ModelError> {
        for (rig, psu) in self.rigs.iter_mut().zip(&self.psus) {
            let (i1, i2) = {
                let d = lock(psu.device());
                (d.outputs[0].measured().1, d.outputs[1].measured().1)
            };
            let (ib, ir) = if self.swapped { (i2, i1) } else { (i1, i2) };
            rig.step(ib, ir, dt_s)?;
        }
        self.publish();
        Ok(())
    }

    /// Pushes the wires' resistances to the supplies and the angles to the tracker.
    fn publish(&mut self) {
        for (rig, psu) in self.rigs.iter().zip(&self.psus) {
            // The supply's voltage readback is then I·R(ξ) of the wire it drives.
            let (r_b, r_r) = rig.resistances_ohm();
            // The single-wire bench has nothing on output 2: an open circuit
            // (the supply then reads back its set voltage and no current).
            let r_r = if rig.params().joint.resetting_wire {
                r_r
            } else {
                f64::INFINITY
            };
            let (r_1, r_2) = if self.swapped { (r_r, r_b) } else { (r_b, r_r) };
            let mut d = lock(psu.device());
            d.set_load(1, r_1);
            d.set_load(2, r_2);
        }
        // Each coil: rolled about its own axis, pointed along BASE_AXIS; the
        // coil beyond joint j turned by θ_1 + … + θ_j about the joint axis
        // (joints in series, all bending in one plane); all turned by the mounting.
        let coil = quat_mul(
            quaternion_for_axis(BASE_AXIS),
            quat_about([0.0, 0.0, 1.0], COIL_ROLL_RAD),
        );
        let mut t = lock(self.tracker.device());
        let mut bend = 0.0;
        let angles = std::iter::once(0.0).chain(self.rigs.iter().map(Rig::angle_rad));
        for (sensor, theta) in t.sensors.iter_mut().zip(angles) {
            bend += theta;
            let reported = match &mut self.frames {
                None => bend,
                Some(frames) => {
                    let frame = frames.frame(bend);
                    sensor.missing = frame.is_none();
                    frame.unwrap_or(bend)
                }
            };
            sensor.orientation = quat_mul(
                self.mounting,
                quat_mul(quat_about(JOINT_AXIS, reported), coil),
            );
        }
    }
}
