//! Joints in series: one configuration shared by J joint states, stepped together.

use crate::joint::{JointOutput, JointState};
use crate::joint_config::JointConfig;
use crate::reference::Setpoint;
use nalgebra::RealField;

/// J joints with one configuration, each with its own state (thesis §4.7:
/// joints in series of the same wire). Joints with configurations of their
/// own are an array of [`crate::JointController`]s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointArray<T, const J: usize> {
    config: JointConfig<T>,
    states: [JointState<T>; J],
}

impl<T: RealField + Copy, const J: usize> JointArray<T, J> {
    /// J joints under `config`, both wires of each at ambient temperature.
    pub fn new(config: JointConfig<T>) -> Self {
        Self {
            states: [JointState::new(&config); J],
            config,
        }
    }

    /// The shared configuration.
    pub fn config(&self) -> &JointConfig<T> {
        &self.config
    }

    /// The joints' states.
    pub fn states(&self) -> &[JointState<T>; J] {
        &self.states
    }

    /// Mutable access to the states, e.g. to reset one joint.
    pub fn states_mut(&mut self) -> &mut [JointState<T>; J] {
        &mut self.states
    }

    /// Steps every joint with its own setpoint and measurement (rad).
    pub fn step(
        &mut self,
        setpoints: &[Setpoint<T>; J],
        measured_rad: &[Option<T>; J],
    ) -> [JointOutput<T>; J] {
        let mut out = [JointOutput::off(); J];
        for ((o, state), (sp, m)) in out
            .iter_mut()
            .zip(self.states.iter_mut())
            .zip(setpoints.iter().zip(measured_rad.iter()))
        {
            *o = state.step(&self.config, *sp, *m);
        }
        out
    }
}
