//! What the loop drives and reads: the wires of one or more joints (one
//! CPX200DP per joint, or any mapping of wires to supply outputs) and their
//! angles (a chain of Aurora 5-DOF sensors).

use crate::aurora::driver::AuroraTracker;
use crate::aurora::geometry::{bend_angle, Vec3};
use crate::aurora::Frame;
use crate::cpx::driver::CpxSupply;
use crate::cpx::Output;
use crate::transport::ErrorKind;
use std::io::{Read, Write};

/// Why a bench device call failed: the supply's or the tracker's own
/// error, a call for another number of joints than the device serves, or
/// the output guard gone.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DeviceError {
    /// A supply failed.
    #[error(transparent)]
    Supply(#[from] crate::cpx::Error),
    /// The tracker failed.
    #[error(transparent)]
    Tracker(#[from] crate::aurora::Error),
    /// Asked for another number of joints than it serves.
    #[error("{what} serves {expected} joint(s), asked for {got}")]
    JointCount {
        /// The device ("a CPX200DP", "the supply bank", "the sensor chain").
        what: &'static str,
        /// Joints it serves.
        expected: usize,
        /// Joints asked for.
        got: usize,
    },
    /// A sensor chain that is not one sensor longer than its joints.
    #[error("{sensors} sensors cannot measure {joints} joints")]
    Chain {
        /// Sensors (port handles) in the chain.
        sensors: usize,
        /// Joint axes given.
        joints: usize,
    },
    /// The output guard process (its pid) has ended: no current may be set
    /// without it.
    #[error("the output guard (pid {0}) has ended: no current is set without it")]
    GuardGone(u32),
}

impl DeviceError {
    /// What a device's error is about (`None` for the bench's own errors:
    /// a joint count, a chain, the guard).
    pub fn kind(&self) -> Option<ErrorKind> {
        match self {
            Self::Supply(e) => Some(e.kind()),
            Self::Tracker(e) => Some(e.kind()),
            _ => None,
        }
    }
}

/// Something that drives the wires of one or more joints.
pub trait CurrentSource {
    /// How many joints it drives.
    fn joints(&self) -> usize;
    /// Drives each joint's (SMA_B, SMA_R) currents (A), one pair per joint, and
    /// writes what the outputs measure into `readings`, [SMA_B, SMA_R] per
    /// joint in the same order (both slices hold one entry per joint).
    fn drive(
        &mut self,
        currents_a: &[(f64, f64)],
        readings: &mut [[Reading; 2]],
    ) -> Result<(), DeviceError>;
    /// Every output off, confirmed by readback.
    fn all_off(&mut self) -> Result<(), DeviceError>;
}

/// One output's readback: voltage and current at the output.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// Output voltage, V.
    pub volts: f64,
    /// Output current, A.
    pub amps: f64,
}

impl Reading {
    /// The electrical power into the wire, W (V · I); `None` for a reading
    /// that is not finite — no reading, not "no power", so the estimator
    /// keeps its model instead of believing a wire that may be hot is unpowered.
    pub fn power_w(&self) -> Option<f64> {
        let p = self.volts * self.amps;
        p.is_finite().then_some(p)
    }
}

impl From<(f64, f64)> for Reading {
    /// From the driver's (V, A) pair.
    fn from((volts, amps): (f64, f64)) -> Self {
        Self { volts, amps }
    }
}

/// `currents` and `readings` both one per joint of `joints`, or the error.
fn check_counts(
    what: &'static str,
    joints: usize,
    currents: usize,
    readings: usize,
) -> Result<(), DeviceError> {
    if currents != joints {
        return Err(wrong_count(what, joints, currents));
    }
    if readings != joints {
        return Err(wrong_count(what, joints, readings));
    }
    Ok(())
}

fn wrong_count(what: &'static str, expected: usize, got: usize) -> DeviceError {
    DeviceError::JointCount {
        what,
        expected,
        got,
    }
}

/// One supply drives one joint: output 1 → SMA_B, output 2 → SMA_R.
impl<P: Read + Write> CurrentSource for CpxSupply<P> {
    fn joints(&self) -> usize {
        1
    }
    fn drive(
        &mut self,
        currents_a: &[(f64, f64)],
        readings: &mut [[Reading; 2]],
    ) -> Result<(), DeviceError> {
        let counts = (currents_a.len(), readings.len());
        let ([(b, r)], [reading]) = (currents_a, readings) else {
            // Not one of each: the error names which.
            return check_counts("a CPX200DP", 1, counts.0, counts.1);
        };
        self.set_current(Output::One, *b)?;
        self.set_current(Output::Two, *r)?;
        *reading = [
            self.measured(Output::One)?.into(),
            self.measured(Output::Two)?.into(),
        ];
        Ok(())
    }
    fn all_off(&mut self) -> Result<(), DeviceError> {
        Ok(CpxSupply::all_off(self)?)
    }
}

/// Where one wire's current comes from: a supply (index into the bank) and its output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct WireOutput {
    /// Index of the supply in the bank.
    pub supply: usize,
    /// Its output.
    pub output: Output,
}

/// Several supplies and the map of every joint's two wires onto their
/// outputs (data, e.g. a bench file: two CPX200DP give two joints).
pub struct SupplyBank<P> {
    supplies: Vec<CpxSupply<P>>,
    wires: Vec<[WireOutput; 2]>,
}

/// Why a map of wires onto supply outputs cannot be driven.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum WireMapError {
    /// No joint at all.
    #[error("a bench needs at least one joint")]
    NoJoint,
    /// A wire names a supply the bank does not have.
    #[error("joint {joint}: `{wire}.supply` {supply} does not exist ({supplies} supplies)")]
    NoSuchSupply {
        /// The joint, from 1.
        joint: usize,
        /// `sma_b` or `sma_r` (a bench file's field).
        wire: &'static str,
        /// The supply index named.
        supply: usize,
        /// How many supplies there are.
        supplies: usize,
    },
    /// Two wires on one output.
    #[error(
        "joint {joint}: `{wire}`: supply {supply} output {output} already drives another wire"
    )]
    OutputTwice {
        /// The joint, from 1.
        joint: usize,
        /// `sma_b` or `sma_r` (a bench file's field).
        wire: &'static str,
        /// The supply index.
        supply: usize,
        /// The output, 1 or 2.
        output: u8,
    },
}

/// Checks a map of joints' (SMA_B, SMA_R) wires onto `supplies` supplies:
/// at least one joint, every supply index in range, no output driving two
/// wires. [`SupplyBank::new`] applies it; a bench file can check its map
/// with it before any port is opened.
pub fn check_wire_map(wires: &[[WireOutput; 2]], supplies: usize) -> Result<(), WireMapError> {
    if wires.is_empty() {
        return Err(WireMapError::NoJoint);
    }
    for (j, pair) in wires.iter().enumerate() {
        for (k, (w, wire)) in pair.iter().zip(["sma_b", "sma_r"]).enumerate() {
            if w.supply >= supplies {
                return Err(WireMapError::NoSuchSupply {
                    joint: j + 1,
                    wire,
                    supply: w.supply,
                    supplies,
                });
            }
            if wires.iter().flatten().take(2 * j + k).any(|e| e == w) {
                return Err(WireMapError::OutputTwice {
                    joint: j + 1,
                    wire,
                    supply: w.supply,
                    output: w.output.number(),
                });
            }
        }
    }
    Ok(())
}

impl WireOutput {
    /// `output` of the bank's supply number `supply` (from 0).
    pub fn new(supply: usize, output: Output) -> Self {
        Self { supply, output }
    }
}

impl<P: Read + Write> SupplyBank<P> {
    /// `wires[j]` = (SMA_B, SMA_R) of joint j, checked by [`check_wire_map`].
    pub fn new(
        supplies: Vec<CpxSupply<P>>,
        wires: Vec<[WireOutput; 2]>,
    ) -> Result<Self, WireMapError> {
        check_wire_map(&wires, supplies.len())?;
        Ok(Self { supplies, wires })
    }

    /// One supply per joint: joint j's SMA_B on supply j's output 1, SMA_R on its output 2.
    pub fn one_per_joint(supplies: Vec<CpxSupply<P>>) -> Result<Self, WireMapError> {
        let wires = (0..supplies.len())
            .map(|supply| [Output::One, Output::Two].map(|output| WireOutput { supply, output }))
            .collect();
        Self::new(supplies, wires)
    }

    /// The supplies, in the order the wire map indexes them.
    pub fn supplies(&self) -> &[CpxSupply<P>] {
        &self.supplies
    }
}

impl<P: Read + Write> CurrentSource for SupplyBank<P> {
    fn joints(&self) -> usize {
        self.wires.len()
    }
    fn drive(
        &mut self,
        currents_a: &[(f64, f64)],
        readings: &mut [[Reading; 2]],
    ) -> Result<(), DeviceError> {
        let joints = self.wires.len();
        check_counts("the supply bank", joints, currents_a.len(), readings.len())?;
        // Every current first, then every readback: the wires switch together.
        for (pair, &(b, r)) in self.wires.iter().zip(currents_a) {
            for (w, amps) in [(pair[0], b), (pair[1], r)] {
                self.supplies[w.supply].set_current(w.output, amps)?;
            }
        }
        for (pair, reading) in self.wires.iter().zip(readings.iter_mut()) {
            let mut read = |w: WireOutput| {
                self.supplies[w.supply]
                    .measured(w.output)
                    .map(Reading::from)
            };
            *reading = [read(pair[0])?, read(pair[1])?];
        }
        Ok(())
    }
    /// Every supply off and confirmed, all of them tried even if one fails
    /// (the first error is returned).
    fn all_off(&mut self) -> Result<(), DeviceError> {
        let mut first = Ok(());
        for s in &mut self.supplies {
            if let Err(e) = s.all_off() {
                if first.is_ok() {
                    first = Err(e);
                }
            }
        }
        Ok(first?)
    }
}

/// Something that measures the joints' angles.
pub trait AngleSensor {
    /// How many joints it measures.
    fn joints(&self) -> usize;
    /// Every joint's angle into `angles_rad` (one entry per joint), rad
    /// (`None`: no measurement this sample, e.g. a sensor MISSING).
    fn read_angles(&mut self, angles_rad: &mut [Option<f64>]) -> Result<(), DeviceError>;
}

/// The joint angle from two 5-DOF sensors on the tracker: base and tip, about
/// a calibrated joint axis (see [`crate::aurora::geometry`]): the one-joint
/// case of [`EmtChainReader`].
pub struct EmtJoint<P> {
    chain: EmtChainReader<P>,
}

impl<P: Read + Write> EmtJoint<P> {
    /// Base and tip handles and the joint axis (unit) in tracker coordinates.
    pub fn new(tracker: AuroraTracker<P>, base: u8, tip: u8, joint_axis: Vec3) -> Self {
        Self {
            chain: EmtChainReader::from_parts(tracker, vec![base, tip], vec![joint_axis]),
        }
    }

    /// The bend the coils show with the joint straight, rad (subtracted from
    /// every reading; [`crate::aurora::geometry::AxisFit::zero_rad`]).
    pub fn with_zero_rad(mut self, zero_rad: f64) -> Self {
        self.chain.zeros_rad = vec![zero_rad];
        self
    }

    /// The joint's angle, rad (`None` when either coil is not seen).
    pub fn read_angle(&mut self) -> Result<Option<f64>, DeviceError> {
        let mut angle = [None];
        self.chain.read_angles(&mut angle)?;
        Ok(angle[0])
    }
}

impl<P: Read + Write> AngleSensor for EmtJoint<P> {
    fn joints(&self) -> usize {
        1
    }
    fn read_angles(&mut self, angles_rad: &mut [Option<f64>]) -> Result<(), DeviceError> {
        self.chain.read_angles(angles_rad)
    }
}

/// Joint angles of several joints in series from a chain of sensors: base,
/// tip of joint 1, tip of joint 2, … (thesis §4.7: three sensors, two joints).
/// Joint i is the bend of sensor i + 1 relative to sensor i about its axis.
pub struct EmtChainReader<P> {
    tracker: AuroraTracker<P>,
    chain: Vec<u8>,
    joint_axes: Vec<Vec3>,
    zeros_rad: Vec<f64>,
    /// The last frame and each sensor's axis in it, kept so that a reading
    /// costs no allocation once running.
    frame: Frame,
    coil_axes: Vec<Option<Vec3>>,
}

impl<P: Read + Write> EmtChainReader<P> {
    /// `chain` lists the handles from the base outwards; one axis per joint.
    pub fn new(
        tracker: AuroraTracker<P>,
        chain: Vec<u8>,
        joint_axes: Vec<Vec3>,
    ) -> Result<Self, DeviceError> {
        if chain.len() != joint_axes.len() + 1 {
            return Err(DeviceError::Chain {
                sensors: chain.len(),
                joints: joint_axes.len(),
            });
        }
        Ok(Self::from_parts(tracker, chain, joint_axes))
    }

    /// For a chain one sensor longer than its axes.
    fn from_parts(tracker: AuroraTracker<P>, chain: Vec<u8>, joint_axes: Vec<Vec3>) -> Self {
        Self {
            tracker,
            zeros_rad: vec![0.0; joint_axes.len()],
            coil_axes: Vec::with_capacity(chain.len()),
            chain,
            joint_axes,
            frame: Frame {
                handles: Vec::new(),
                system_status: 0,
            },
        }
    }

    /// Each joint's straight-joint offset, rad (from its axis calibration).
    pub fn with_zeros_rad(mut self, zeros_rad: Vec<f64>) -> Result<Self, DeviceError> {
        if zeros_rad.len() != self.joint_axes.len() {
            return Err(wrong_count(
                "the sensor chain",
                self.joint_axes.len(),
                zeros_rad.len(),
            ));
        }
        self.zeros_rad = zeros_rad;
        Ok(self)
    }
}

impl<P: Read + Write> AngleSensor for EmtChainReader<P> {
    fn joints(&self) -> usize {
        self.joint_axes.len()
    }
    /// Every joint's angle, rad (`None` where either of its sensors is not seen).
    fn read_angles(&mut self, angles_rad: &mut [Option<f64>]) -> Result<(), DeviceError> {
        if angles_rad.len() != self.joint_axes.len() {
            return Err(wrong_count(
                "the sensor chain",
                self.joint_axes.len(),
                angles_rad.len(),
            ));
        }
        self.tracker.frame_into(&mut self.frame)?;
        let frame = &self.frame;
        self.coil_axes.clear();
        self.coil_axes
            .extend(self.chain.iter().map(|h| frame.coil_axis(*h)));
        for (angle, (pair, (a, zero))) in angles_rad.iter_mut().zip(
            self.coil_axes
                .windows(2)
                .zip(self.joint_axes.iter().zip(&self.zeros_rad)),
        ) {
            *angle = match (pair[0], pair[1]) {
                (Some(b), Some(t)) => bend_angle(b, t, *a).map(|th| th - zero),
                _ => None,
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Reading;

    #[test]
    fn a_reading_that_is_not_a_number_is_no_reading() {
        assert_eq!(Reading::from((2.0, 0.5)).power_w(), Some(1.0));
        assert_eq!(Reading::from((0.0, 0.0)).power_w(), Some(0.0));
        for (v, a) in [(f64::NAN, 1.0), (1.0, f64::INFINITY), (f64::MAX, 2.0)] {
            assert_eq!(Reading::from((v, a)).power_w(), None, "{v} V {a} A");
        }
    }
}
