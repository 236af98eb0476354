//! What the loop drives and reads: a current source (the CPX200DP) and an
//! angle sensor (two or more Aurora 5-DOF sensors).

use crate::aurora::driver::AuroraTracker;
use crate::aurora::geometry::{axis, bend_angle, Vec3};
use crate::aurora::Transform;
use crate::cpx::driver::CpxSupply;
use crate::cpx::Output;
use crate::transport::DriverError;
use std::io::{Read, Write};

/// Something that drives the two wires' currents.
pub trait CurrentSource {
    /// Drives SMA_B and SMA_R (A) and returns the currents measured at the outputs (A).
    fn drive(&mut self, current_b_a: f64, current_r_a: f64) -> Result<(f64, f64), DriverError>;
    /// Both outputs off, confirmed by readback.
    fn all_off(&mut self) -> Result<(), DriverError>;
}

impl<P: Read + Write> CurrentSource for CpxSupply<P> {
    fn drive(&mut self, current_b_a: f64, current_r_a: f64) -> Result<(f64, f64), DriverError> {
        self.set_current(Output::One, current_b_a)?;
        self.set_current(Output::Two, current_r_a)?;
        Ok((self.measured(Output::One)?.1, self.measured(Output::Two)?.1))
    }
    fn all_off(&mut self) -> Result<(), DriverError> {
        CpxSupply::all_off(self)
    }
}

/// Something that measures the joint angle.
pub trait AngleSensor {
    /// The angle, rad (`None`: no measurement this sample, e.g. a sensor MISSING).
    fn read_angle(&mut self) -> Result<Option<f64>, DriverError>;
}

/// The joint angle from two 5-DOF sensors on the tracker: base and tip, about
/// a calibrated joint axis (see [`crate::aurora::geometry`]).
pub struct EmtJoint<P> {
    tracker: AuroraTracker<P>,
    base: u8,
    tip: u8,
    joint_axis: Vec3,
    zero_rad: f64,
}

impl<P: Read + Write> EmtJoint<P> {
    /// Base and tip handles and the joint axis (unit) in tracker coordinates.
    pub fn new(tracker: AuroraTracker<P>, base: u8, tip: u8, joint_axis: Vec3) -> Self {
        Self {
            tracker,
            base,
            tip,
            joint_axis,
            zero_rad: 0.0,
        }
    }

    /// The bend the coils show with the joint straight, rad (subtracted from
    /// every reading; [`crate::aurora::geometry::AxisFit::zero_rad`]).
    pub fn with_zero_rad(mut self, zero_rad: f64) -> Self {
        self.zero_rad = zero_rad;
        self
    }
}

impl<P: Read + Write> AngleSensor for EmtJoint<P> {
    fn read_angle(&mut self) -> Result<Option<f64>, DriverError> {
        let f = self.tracker.frame()?;
        let axis_of = |t: Transform| match t {
            Transform::Valid { q, .. } => axis(q),
            _ => None,
        };
        Ok(
            match (axis_of(f.get(self.base)), axis_of(f.get(self.tip))) {
                (Some(b), Some(t)) => {
                    bend_angle(b, t, self.joint_axis).map(|th| th - self.zero_rad)
                }
                _ => None,
            },
        )
    }
}

/// Joint angles of several joints in series from a chain of sensors: base,
/// tip of joint 1, tip of joint 2, … (thesis §4.7: three sensors, two joints).
/// Joint i is the bend of sensor i + 1 relative to sensor i about its axis.
pub struct EmtChainReader<P> {
    tracker: AuroraTracker<P>,
    chain: Vec<u8>,
    joint_axes: Vec<Vec3>,
}

impl<P: Read + Write> EmtChainReader<P> {
    /// `chain` lists the handles from the base outwards; one axis per joint.
    pub fn new(
        tracker: AuroraTracker<P>,
        chain: Vec<u8>,
        joint_axes: Vec<Vec3>,
    ) -> Result<Self, DriverError> {
        if chain.len() != joint_axes.len() + 1 {
            return Err(DriverError::WrongDevice(format!(
                "{} sensors cannot measure {} joints",
                chain.len(),
                joint_axes.len()
            )));
        }
        Ok(Self {
            tracker,
            chain,
            joint_axes,
        })
    }

    /// Every joint's angle, rad (`None` where either of its sensors is not seen).
    pub fn read_angles(&mut self) -> Result<Vec<Option<f64>>, DriverError> {
        let f = self.tracker.frame()?;
        let axes: Vec<Option<Vec3>> = self
            .chain
            .iter()
            .map(|h| match f.get(*h) {
                Transform::Valid { q, .. } => axis(q),
                _ => None,
            })
            .collect();
        Ok(axes
            .windows(2)
            .zip(&self.joint_axes)
            .map(|(pair, a)| match (pair[0], pair[1]) {
                (Some(b), Some(t)) => bend_angle(b, t, *a),
                _ => None,
            })
            .collect())
    }
}
