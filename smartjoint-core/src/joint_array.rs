//! Joints in series: one independent controller per joint, stepped together.

use crate::joint::{JointController, JointOutput};
use crate::reference::Setpoint;
use nalgebra::RealField;

/// N independent joint controllers stepped together (thesis §4.7: joints in series).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointArray<T, const J: usize> {
    joints: [JointController<T>; J],
}

impl<T: RealField + Copy, const J: usize> JointArray<T, J> {
    /// One controller per joint, each with its own configuration.
    pub fn new(joints: [JointController<T>; J]) -> Self {
        Self { joints }
    }

    /// The controllers.
    pub fn joints(&self) -> &[JointController<T>; J] {
        &self.joints
    }

    /// Mutable access, e.g. to reset one joint.
    pub fn joints_mut(&mut self) -> &mut [JointController<T>; J] {
        &mut self.joints
    }

    /// Steps every joint with its own setpoint and measurement.
    pub fn step(
        &mut self,
        setpoints: &[Setpoint<T>; J],
        measured_rad: &[Option<T>; J],
    ) -> [JointOutput<T>; J] {
        let mut out = [JointOutput::off(); J];
        for ((o, joint), (sp, m)) in out
            .iter_mut()
            .zip(self.joints.iter_mut())
            .zip(setpoints.iter().zip(measured_rad.iter()))
        {
            *o = joint.step(*sp, *m);
        }
        out
    }
}
