//! Position sensors of the rig: the encoder of the test bench (0.6°
//! resolution, thesis §2.4) and NDI Aurora 5-DOF EMT sensors at 40 Hz with
//! orientation noise and occasional missing frames (thesis §4.7). All
//! randomness comes from a seeded generator, so every run is reproducible.

use crate::error::{check, ModelError};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Sensor constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Encoder resolution, rad (thesis: 0.6°).
    pub encoder_resolution_rad: f64,
    /// EMT frame rate, Hz (Aurora: 40 Hz).
    pub emt_rate_hz: f64,
    /// Standard deviation of each sensor's axis direction, rad.
    pub emt_orientation_noise_rad: f64,
    /// Probability that a sensor's frame is missing.
    pub emt_missing_probability: f64,
}

impl SensorParams {
    /// 0.6° encoder; Aurora 5-DOF at 40 Hz with 0.3° orientation noise per
    /// sensor (NDI's published 5-DOF orientation accuracy, RMS) and 1 % missing frames.
    pub fn thesis() -> Self {
        Self {
            encoder_resolution_rad: 0.6f64.to_radians(),
            emt_rate_hz: 40.0,
            emt_orientation_noise_rad: 0.3f64.to_radians(),
            emt_missing_probability: 0.01,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ModelError> {
        check(self.encoder_resolution_rad, "encoder_resolution_rad", true)?;
        check(self.emt_rate_hz, "emt_rate_hz", true)?;
        check(
            self.emt_orientation_noise_rad,
            "emt_orientation_noise_rad",
            false,
        )?;
        let p = check(
            self.emt_missing_probability,
            "emt_missing_probability",
            false,
        )?;
        if !(0.0..1.0).contains(&p) || self.emt_orientation_noise_rad < 0.0 {
            return Err(ModelError::Parameter {
                field: if self.emt_orientation_noise_rad < 0.0 {
                    "emt_orientation_noise_rad"
                } else {
                    "emt_missing_probability"
                },
                reason: "out of range",
            });
        }
        Ok(())
    }
}

/// Rotary encoder: the angle rounded to its resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoder {
    resolution_rad: f64,
}

impl Encoder {
    /// An encoder of the given resolution (validated by [`SensorParams`]).
    pub fn new(resolution_rad: f64) -> Self {
        Self { resolution_rad }
    }

    /// The reading for a true angle, rad.
    pub fn read(&self, angle_rad: f64) -> f64 {
        (angle_rad / self.resolution_rad).round() * self.resolution_rad
    }
}

/// A chain of 5-DOF EMT sensors along a planar bending tool: sensor 0 at the
/// base, sensor i at the tip of joint i. Each sensor's axis direction in the
/// bending plane carries independent noise; joint i's angle is the difference
/// of the axes of sensors i and i−1, as with the real tracker (relative
/// orientation of a base and a tip sensor). A frame is lost with a fixed
/// probability per sensor; a joint whose two sensors are not both seen has
/// no measurement that frame.
#[derive(Debug, Clone)]
pub struct EmtChain {
    frames: EmtFrames,
    frame_period_s: f64,
    next_frame_s: f64,
    latest: Vec<Option<f64>>,
}

/// One EMT sensor frame after another: the axis angle a 5-DOF coil reports in
/// the bending plane, with its orientation noise (normal, σ =
/// `emt_orientation_noise_rad`), or nothing when the frame is lost
/// (probability `emt_missing_probability`). Seeded; the simulated chain
/// ([`EmtChain`]) and the virtual rig's tracker draw from it alike.
#[derive(Debug, Clone)]
pub struct EmtFrames {
    noise: Normal<f64>,
    missing_probability: f64,
    rng: Pcg64Mcg,
}

impl EmtFrames {
    /// Frames with `params`' noise and losses, seeded.
    pub fn new(params: &SensorParams, seed: u64) -> Result<Self, ModelError> {
        params.validate()?;
        let noise = Normal::new(0.0, params.emt_orientation_noise_rad).map_err(|_| {
            ModelError::Parameter {
                field: "emt_orientation_noise_rad",
                reason: "invalid",
            }
        })?;
        Ok(Self {
            noise,
            missing_probability: params.emt_missing_probability,
            rng: Pcg64Mcg::seed_from_u64(seed),
        })
    }

    /// The next frame of a sensor whose true axis angle is `axis_rad`: the
    /// noisy angle, rad, or `None` when the frame is lost.
    pub fn frame(&mut self, axis_rad: f64) -> Option<f64> {
        let missing = rand::RngExt::random_bool(&mut self.rng, self.missing_probability);
        let n = self.noise.sample(&mut self.rng);
        (!missing).then_some(axis_rad + n)
    }
}

impl EmtChain {
    /// A chain for `joints` joints (joints + 1 sensors), seeded.
    pub fn new(params: &SensorParams, joints: usize, seed: u64) -> Result<Self, ModelError> {
        Ok(Self {
            frames: EmtFrames::new(params, seed)?,
            frame_period_s: 1.0 / params.emt_rate_hz,
            next_frame_s: 0.0,
            latest: vec![None; joints],
        })
    }

    /// Advances the tracker to `time_s` given the true joint angles, taking
    /// every frame that falls due, and returns the latest measured angles.
    pub fn sample(&mut self, time_s: f64, true_angles_rad: &[f64]) -> &[Option<f64>] {
        while self.next_frame_s <= time_s + 1e-9 {
            let mut axis = 0.0;
            let mut previous = self.frames.frame(axis);
            for (i, angle) in true_angles_rad.iter().enumerate().take(self.latest.len()) {
                axis += angle;
                let current = self.frames.frame(axis);
                if let Some(slot) = self.latest.get_mut(i) {
                    *slot = previous.zip(current).map(|(p, c)| c - p);
                }
                previous = current;
            }
            self.next_frame_s += self.frame_period_s;
        }
        &self.latest
    }
}
