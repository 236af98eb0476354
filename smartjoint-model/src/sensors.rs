//! Position sensors of the rig: the encoder of the test bench (0.6°
//! resolution, thesis §2.4) and NDI Aurora 5-DOF EMT sensors at 40 Hz with
//! orientation noise and occasional missing frames (thesis §4.7), and the
//! supply's V and I readback as the CPX200 reports it (10 mV, 1 mA, meter
//! noise). All randomness comes from a seeded generator, so every run is
//! reproducible.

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
    /// Probability that an encoder reading is one count off (either way,
    /// equally likely), in [0, 1): count noise of a real quadrature encoder
    /// at a code edge. Default 0 (the exact encoder; a file without it gets 0).
    #[serde(default)]
    pub encoder_noise_probability: f64,
    /// The supply's voltage readback resolution, V (CPX200 `V<n>O?`: 10 mV;
    /// 0 = exact). A file without it gets the CPX200's.
    #[serde(default = "cpx_volts_resolution")]
    pub readback_voltage_resolution_v: f64,
    /// The supply's current readback resolution, A (CPX200 `I<n>O?`: 1 mA;
    /// 0 = exact). A file without it gets the CPX200's.
    #[serde(default = "cpx_amps_resolution")]
    pub readback_current_resolution_a: f64,
    /// Meter noise of both readbacks, standard deviation in counts of their
    /// resolution, before the rounding (default 0.5: the last digit
    /// flickers; the CPX200's own meter spec is not published in the
    /// protocol notes, so this is our assumption).
    #[serde(default = "half")]
    pub readback_noise_counts: f64,
}

/// CPX200 voltage readback resolution, V.
pub const CPX_READBACK_VOLTS_RESOLUTION_V: f64 = 0.01;
/// CPX200 current readback resolution, A.
pub const CPX_READBACK_AMPS_RESOLUTION_A: f64 = 0.001;

fn cpx_volts_resolution() -> f64 {
    CPX_READBACK_VOLTS_RESOLUTION_V
}

fn cpx_amps_resolution() -> f64 {
    CPX_READBACK_AMPS_RESOLUTION_A
}

fn half() -> f64 {
    0.5
}

impl SensorParams {
    /// 0.6° encoder; Aurora 5-DOF at 40 Hz with 0.3° orientation noise per
    /// sensor (NDI's published 5-DOF orientation accuracy, RMS) and 1 % missing
    /// frames; the CPX200's readback (10 mV, 1 mA, ½ count of meter noise).
    pub fn thesis() -> Self {
        Self {
            encoder_resolution_rad: 0.6f64.to_radians(),
            emt_rate_hz: 40.0,
            emt_orientation_noise_rad: 0.3f64.to_radians(),
            emt_missing_probability: 0.01,
            encoder_noise_probability: 0.0,
            readback_voltage_resolution_v: CPX_READBACK_VOLTS_RESOLUTION_V,
            readback_current_resolution_a: CPX_READBACK_AMPS_RESOLUTION_A,
            readback_noise_counts: 0.5,
        }
    }

    /// These sensors with an exact, noiseless supply readback (what the
    /// simulated loop used before the readback was modelled).
    pub fn with_exact_readback(self) -> Self {
        Self {
            readback_voltage_resolution_v: 0.0,
            readback_current_resolution_a: 0.0,
            readback_noise_counts: 0.0,
            ..self
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ModelError> {
        // Finite and within [lo, hi) (`open`) or [lo, hi]; the error names the field.
        let within = |v: f64, field: &'static str, lo: f64, hi: f64, open: bool, reason| {
            check(v, field, false)?;
            let inside = v >= lo && if open { v < hi } else { v <= hi };
            if inside {
                Ok(())
            } else {
                Err(ModelError::Parameter { field, reason })
            }
        };
        check(self.encoder_resolution_rad, "encoder_resolution_rad", true)?;
        check(self.emt_rate_hz, "emt_rate_hz", true)?;
        let unbounded = f64::INFINITY;
        let fields = [
            (
                self.emt_orientation_noise_rad,
                "emt_orientation_noise_rad",
                0.0,
                unbounded,
                false,
                "out of range",
            ),
            (
                self.emt_missing_probability,
                "emt_missing_probability",
                0.0,
                1.0,
                true,
                "out of range",
            ),
            (
                self.encoder_noise_probability,
                "encoder_noise_probability",
                0.0,
                1.0,
                true,
                "must be in [0, 1)",
            ),
            (
                self.readback_voltage_resolution_v,
                "readback_voltage_resolution_v",
                0.0,
                6.0,
                false,
                "must be 0 to 6 V (a tenth of the full scale)",
            ),
            (
                self.readback_current_resolution_a,
                "readback_current_resolution_a",
                0.0,
                1.0,
                false,
                "must be 0 to 1 A (a tenth of the full scale)",
            ),
            (
                self.readback_noise_counts,
                "readback_noise_counts",
                0.0,
                10.0,
                false,
                "must be 0 to 10 counts",
            ),
        ];
        for (v, field, lo, hi, open, reason) in fields {
            within(v, field, lo, hi, open, reason)?;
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

/// [`Encoder`] with count noise: each reading is one count off with
/// `encoder_noise_probability` (up or down alike). Seeded.
#[derive(Debug, Clone)]
pub struct NoisyEncoder {
    encoder: Encoder,
    noise_probability: f64,
    rng: Pcg64Mcg,
}

impl NoisyEncoder {
    /// The encoder of `params` (validated), seeded.
    pub fn new(params: &SensorParams, seed: u64) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Self {
            encoder: Encoder::new(params.encoder_resolution_rad),
            noise_probability: params.encoder_noise_probability,
            rng: Pcg64Mcg::seed_from_u64(seed ^ ENCODER_STREAM),
        })
    }

    /// The reading for a true angle, rad.
    pub fn read(&mut self, angle_rad: f64) -> f64 {
        let exact = self.encoder.read(angle_rad);
        // No draw without noise: the exact encoder's runs stay as they were.
        if self.noise_probability == 0.0
            || !rand::RngExt::random_bool(&mut self.rng, self.noise_probability)
        {
            return exact;
        }
        let step = self.encoder.resolution_rad;
        if rand::RngExt::random_bool(&mut self.rng, 0.5) {
            exact + step
        } else {
            exact - step
        }
    }
}

/// Stream constants: each noise source draws from its own generator, so
/// turning one on does not change the others' draws.
const ENCODER_STREAM: u64 = 0x656E_636F_6465_7200;
const READBACK_STREAM: u64 = 0x7265_6164_6261_636B;

/// The supply's measured-output readback of one output (`V<n>O?` and
/// `I<n>O?`): the true voltage I·R and current, each with meter noise
/// (normal, `readback_noise_counts` counts) and rounded to its resolution,
/// never negative. An output at 0 A reads 0 V and 0 A exactly (the meters
/// of an output at zero show zero). The query's delay over the line is not
/// modelled here: the reading is taken right after the current is set, as
/// the bench's loop reads it, and the wire's resistance changes over
/// seconds, not within a query.
#[derive(Debug, Clone)]
pub struct SupplyReadback {
    volts_resolution_v: f64,
    amps_resolution_a: f64,
    noise: Normal<f64>,
    rng: Pcg64Mcg,
}

impl SupplyReadback {
    /// The readback of `params` (validated), seeded; `output` (0, 1, …)
    /// gives each output its own noise.
    pub fn new(params: &SensorParams, seed: u64, output: u64) -> Result<Self, ModelError> {
        params.validate()?;
        let noise =
            Normal::new(0.0, params.readback_noise_counts).map_err(|_| ModelError::Parameter {
                field: "readback_noise_counts",
                reason: "invalid",
            })?;
        Ok(Self {
            volts_resolution_v: params.readback_voltage_resolution_v,
            amps_resolution_a: params.readback_current_resolution_a,
            noise,
            rng: Pcg64Mcg::seed_from_u64(
                seed ^ READBACK_STREAM ^ output.wrapping_mul(0x9E37_79B9_7F4A_7C15),
            ),
        })
    }

    /// (volts, amps) read for `current_a` (A) through `resistance_ohm` (Ω).
    pub fn read(&mut self, current_a: f64, resistance_ohm: f64) -> (f64, f64) {
        // No current (or NaN): the meters show zero.
        if current_a.is_nan() || current_a <= 0.0 {
            return (0.0, 0.0);
        }
        let volts = self.meter(current_a * resistance_ohm, self.volts_resolution_v);
        let amps = self.meter(current_a, self.amps_resolution_a);
        (volts, amps)
    }

    /// The electrical power the readback gives, W (V · I).
    pub fn power_w(&mut self, current_a: f64, resistance_ohm: f64) -> f64 {
        let (v, i) = self.read(current_a, resistance_ohm);
        v * i
    }

    fn meter(&mut self, value: f64, resolution: f64) -> f64 {
        if resolution == 0.0 {
            return value;
        }
        let noisy = value + resolution * self.noise.sample(&mut self.rng);
        ((noisy / resolution).round() * resolution).max(0.0)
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
