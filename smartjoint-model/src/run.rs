//! Closed loop on the simulated rig: the core's controller at τ = 50 ms, the
//! rig's 1 ms internal step under a zero-order hold of the currents.

use crate::error::ModelError;
use crate::rig::{PlantParams, Rig};
use crate::sensors::{EmtChain, Encoder};
use smartjoint_core::{ControllerParams, JointConfig, JointController, Mode, Profile, WireParams};

/// Which position sensor closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorKind {
    /// The bench's rotary encoder (0.6°).
    Encoder,
    /// A chain of Aurora 5-DOF sensors (base + one per joint tip).
    Emt,
}

/// One joint's reference: a profile, started `delay_s` late (held at its
/// initial value before).
#[derive(Debug, Clone, PartialEq)]
pub struct JointReference {
    /// The profile, rad.
    pub profile: Profile<f64>,
    /// Delay, s.
    pub delay_s: f64,
}

impl JointReference {
    /// The reference at `t_s`, rad.
    pub fn at(&self, t_s: f64) -> f64 {
        self.profile.value_at((t_s - self.delay_s).max(0.0))
    }

    /// r_k of sample k at period `period_s`, filling `ahead[i]` with
    /// r_{k+1+i} (the preview window), rad. Sample j is always at
    /// t = j · period_s, so a window moved on by one sample
    /// ([`Self::advance_preview`]) holds exactly the same values.
    pub fn preview(&self, k: u32, period_s: f64, ahead: &mut [f64]) -> f64 {
        for (i, slot) in ahead.iter_mut().enumerate() {
            *slot = self.at((f64::from(k) + 1.0 + i as f64) * period_s);
        }
        self.at(f64::from(k) * period_s)
    }

    /// [`Self::preview`] of sample k from the window of sample k − 1: one
    /// new value instead of the whole window.
    pub fn advance_preview(&self, k: u32, period_s: f64, ahead: &mut [f64]) -> f64 {
        if let Some(last) = ahead.len().checked_sub(1) {
            ahead.rotate_left(1);
            ahead[last] = self.at((f64::from(k) + 1.0 + last as f64) * period_s);
        }
        self.at(f64::from(k) * period_s)
    }
}

/// One controller sample of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub time_s: f64,
    /// Joint index.
    pub joint: usize,
    /// Reference r_k, rad.
    pub reference_rad: f64,
    /// What the sensor reported, rad (`None`: missing frame).
    pub measured_rad: Option<f64>,
    /// True angle, rad.
    pub true_rad: f64,
    /// SMA_B current, A.
    pub current_b_a: f64,
    /// SMA_R current, A.
    pub current_r_a: f64,
    /// True SMA_B temperature, °C.
    pub temp_b_c: f64,
    /// True SMA_R temperature, °C.
    pub temp_r_c: f64,
    /// Estimated SMA_B temperature, °C.
    pub est_b_c: f64,
    /// Estimated SMA_R temperature, °C.
    pub est_r_c: f64,
    /// Controller mode.
    pub mode: Mode,
    /// Latent heat booked for SMA_B's T_max cap after the sample, °C: the
    /// cap acts on the estimate less it (0 without `latent_stroke_rad`).
    pub latent_b_c: f64,
    /// The same for SMA_R, °C.
    pub latent_r_c: f64,
}

/// The outcome of one closed-loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Samples, time-major: all joints of sample k, then k + 1.
    pub samples: Vec<Sample>,
    /// Number of joints.
    pub joints: usize,
    /// Electrical energy into all wires, J.
    pub energy_j: f64,
}

/// What a closed-loop run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSpec {
    /// One plant per joint.
    pub plants: Vec<PlantParams>,
    /// One reference per joint.
    pub references: Vec<JointReference>,
    /// The wire the controllers are designed on (their nominal model, never the plants').
    pub controller_model: WireParams<f64>,
    /// Controller parameters (every joint gets the same; each keeps its own state).
    pub controller: ControllerParams<f64>,
    /// Feedback sensor.
    pub sensor: SensorKind,
    /// Run length, s.
    pub duration_s: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
}

impl LoopSpec {
    /// The controllers' configuration: built from `controller_model` and
    /// `controller` alone, whatever the plants are.
    pub fn controller_config(&self) -> Result<JointConfig<f64>, ModelError> {
        Ok(JointConfig::try_new(
            self.controller_model,
            self.controller,
        )?)
    }
}

/// Runs the closed loop and records every sample.
pub fn run_loop(spec: &LoopSpec) -> Result<Trace, ModelError> {
    let joints = spec.plants.len();
    if joints == 0 || spec.references.len() != joints {
        return Err(ModelError::Parameter {
            field: "references",
            reason: "one reference per plant",
        });
    }
    let tau = spec.controller.sample_period_s;
    let mut rigs = spec
        .plants
        .iter()
        .map(|p| Rig::new(*p))
        .collect::<Result<Vec<_>, _>>()?;
    let mut controllers = vec![JointController::new(spec.controller_config()?); joints];
    let sensors = spec.plants[0].sensors;
    let encoder = Encoder::new(sensors.encoder_resolution_rad);
    let mut emt = EmtChain::new(&sensors, joints, spec.seed)?;
    let steps = (spec.duration_s / tau).round() as usize;
    let mut samples = Vec::with_capacity(steps * joints);
    let mut truth = vec![0.0; joints];
    // The window the controllers read: the preview's lead, or r_{k+1} alone.
    let window = spec
        .controller
        .preview
        .map_or(1, |p| p.window_samples as usize);
    let mut windows = vec![vec![0.0; window]; joints];
    for k in 0..steps {
        let k_u32 = u32::try_from(k).map_err(|_| ModelError::Parameter {
            field: "duration_s",
            reason: "more than 2^32 samples",
        })?;
        let t = f64::from(k_u32) * tau;
        for (slot, rig) in truth.iter_mut().zip(&rigs) {
            *slot = rig.angle_rad();
        }
        let measured: Vec<Option<f64>> = match spec.sensor {
            SensorKind::Encoder => truth.iter().map(|&a| Some(encoder.read(a))).collect(),
            SensorKind::Emt => emt.sample(t, &truth).to_vec(),
        };
        for (j, ((rig, ctl), reference)) in rigs
            .iter_mut()
            .zip(controllers.iter_mut())
            .zip(&spec.references)
            .enumerate()
        {
            let ahead = &mut windows[j];
            let now_rad = if k == 0 {
                reference.preview(k_u32, tau, ahead)
            } else {
                reference.advance_preview(k_u32, tau, ahead)
            };
            let (est_b_c, est_r_c) = ctl.temperatures_c();
            let out = ctl.step_preview(now_rad, ahead, measured[j]);
            let (temp_b_c, temp_r_c) = rig.temperatures_c();
            let (latent_b_c, latent_r_c) = ctl.latent_deficits_c();
            samples.push(Sample {
                time_s: t,
                joint: j,
                reference_rad: now_rad,
                measured_rad: measured[j],
                true_rad: truth[j],
                current_b_a: out.current_b_a,
                current_r_a: out.current_r_a,
                temp_b_c,
                temp_r_c,
                est_b_c,
                est_r_c,
                mode: out.mode,
                latent_b_c,
                latent_r_c,
            });
            // The supply's V·I readback, taken right after the currents are set (as on the bench).
            let (power_b_w, power_r_w) = rig.output_power_w(out.current_b_a, out.current_r_a);
            rig.step(out.current_b_a, out.current_r_a, tau)?;
            ctl.record_power(Some(power_b_w), Some(power_r_w));
        }
    }
    Ok(Trace {
        samples,
        joints,
        energy_j: rigs.iter().map(Rig::energy_j).sum(),
    })
}
