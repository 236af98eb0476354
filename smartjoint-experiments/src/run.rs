//! Closed loop on the simulated rig: the core's controller at τ = 50 ms, the
//! rig's 1 ms internal step under a zero-order hold of the currents.

use smartjoint_core::{ControllerParams, JointConfig, JointController, Mode, Profile, WireParams};
use smartjoint_model::error::ModelError;
use smartjoint_model::rig::{PlantParams, Rig, RigSnapshot};
use smartjoint_model::sensors::{EmtChain, NoisyEncoder, SupplyReadback};

/// Which position sensor closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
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
    /// The factor on the model's h the controller's estimates run with after
    /// the sample (1 unless `cooling_tracking` found the wire cooled better).
    pub cooling_factor: f64,
    /// The supply's power readback (V·I) of this sample's SMA_B current, W:
    /// what the controller was given after the step.
    pub power_b_w: f64,
    /// The same for SMA_R, W.
    pub power_r_w: f64,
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
    /// Changes of the room during the run (a fan switched on or off), in
    /// time order; the controllers are not told.
    pub room_changes: Vec<RoomChange>,
}

/// The room changing under a running rig at `at_s` (loop time, s): every
/// plant's convection coefficient h scaled by `convection_factor` and its
/// ambient moved by `ambient_offset_c` (°C), both from the plant's own values
/// at the start, so a drawn plant's fan scales its drawn h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoomChange {
    /// When, s of loop time.
    pub at_s: f64,
    /// h after the change, × the plant's own.
    pub convection_factor: f64,
    /// The ambient after the change, °C more than the plant's own.
    pub ambient_offset_c: f64,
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

/// The plant side of a finished run, sample by sample: the currents each
/// joint's controller set and the rig's state after them. A run of the same
/// loop with other controller parameters ([`run_loop_reusing`]) takes the
/// rig's next state from here for as long as its controller sets the same
/// currents, instead of simulating the same 50 ms again.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The loop it was recorded from.
    spec: LoopSpec,
    /// Time-major like [`Trace::samples`]: (I_B, I_R) in A, the rig after them.
    steps: Vec<((f64, f64), RigSnapshot)>,
    /// How many of `steps` the run took from its base instead of stepping the rig.
    reused: usize,
}

impl Recording {
    /// Rig steps of the run (one per joint and sample) and how many of them
    /// it took from its base's recording instead of simulating them.
    pub fn steps_reused(&self) -> (usize, usize) {
        (self.steps.len(), self.reused)
    }

    /// Whether a run of `spec` sees the same plant side (everything but the
    /// controller parameters is the same).
    fn fits(&self, spec: &LoopSpec) -> bool {
        let same_but_controller = LoopSpec {
            controller: self.spec.controller,
            ..spec.clone()
        };
        same_but_controller == self.spec
    }
}

/// Runs the closed loop and records every sample.
pub fn run_loop(spec: &LoopSpec) -> Result<Trace, ModelError> {
    Ok(run_recorded(spec, None, false)?.0)
}

/// [`run_loop`], also returning its [`Recording`], and reusing `base` (a
/// recording of the same loop with other controller parameters, ignored if
/// the loop differs otherwise): while a joint's controller sets exactly the
/// currents it set in `base` (bit for bit), its rig is put in the state
/// `base` recorded after them instead of being stepped. The rig is
/// deterministic, so the trace is identical to [`run_loop`]'s; from the first
/// sample a joint's currents differ on, its rig is simulated.
pub fn run_loop_reusing(
    spec: &LoopSpec,
    base: Option<&Recording>,
) -> Result<(Trace, Recording), ModelError> {
    let (trace, recording) = run_recorded(spec, base.filter(|b| b.fits(spec)), true)?;
    let recording = recording.ok_or(ModelError::Io("a recorded run kept no recording".into()))?;
    Ok((trace, recording))
}

fn run_recorded(
    spec: &LoopSpec,
    base: Option<&Recording>,
    record: bool,
) -> Result<(Trace, Option<Recording>), ModelError> {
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
    let mut encoder = NoisyEncoder::new(&sensors, spec.seed)?;
    // Per joint, the supply's readback of both outputs (SMA_B, SMA_R).
    let mut readbacks = (0..joints as u64)
        .map(|j| {
            Ok((
                SupplyReadback::new(&sensors, spec.seed, 2 * j)?,
                SupplyReadback::new(&sensors, spec.seed, 2 * j + 1)?,
            ))
        })
        .collect::<Result<Vec<_>, ModelError>>()?;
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
    let mut recorded = Vec::with_capacity(if record { steps * joints } else { 0 });
    // Per joint: every current so far was base's (so its rig is base's).
    let mut in_lockstep = vec![base.is_some(); joints];
    let mut reused = 0;
    let mut changes = spec.room_changes.iter().peekable();
    for k in 0..steps {
        let k_u32 = u32::try_from(k).map_err(|_| ModelError::Parameter {
            field: "duration_s",
            reason: "more than 2^32 samples",
        })?;
        let t = f64::from(k_u32) * tau;
        while let Some(change) = changes.next_if(|c| c.at_s <= t) {
            for (rig, plant) in rigs.iter_mut().zip(&spec.plants) {
                rig.set_environment(
                    plant.wire.convection_w_m2_c * change.convection_factor,
                    plant.wire.ambient_c + change.ambient_offset_c,
                )?;
            }
        }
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
            let cooling_factor = ctl.cooling_factor();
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
                cooling_factor,
                power_b_w: 0.0,
                power_r_w: 0.0,
            });
            // The supply's V·I readback, taken right after the currents are set (as on the bench).
            let (delivered_b_a, delivered_r_a) =
                rig.delivered_currents_a(out.current_b_a, out.current_r_a);
            let (r_b, r_r) = rig.resistances_ohm();
            let (readback_b, readback_r) = &mut readbacks[j];
            let power_b_w = readback_b.power_w(delivered_b_a, r_b);
            let power_r_w = readback_r.power_w(delivered_r_a, r_r);
            if let Some(last) = samples.last_mut() {
                last.power_b_w = power_b_w;
                last.power_r_w = power_r_w;
            }
            let currents = (out.current_b_a, out.current_r_a);
            let same = |(b, r): (f64, f64)| {
                b.to_bits() == currents.0.to_bits() && r.to_bits() == currents.1.to_bits()
            };
            let from_base = base
                .and_then(|b| b.steps.get(k * joints + j))
                .filter(|(c, _)| in_lockstep[j] && same(*c));
            match from_base {
                Some((_, after)) => {
                    rig.restore(after);
                    reused += 1;
                }
                None => {
                    in_lockstep[j] = false;
                    rig.step(currents.0, currents.1, tau)?;
                }
            }
            if record {
                recorded.push((currents, rig.snapshot()));
            }
            ctl.record_power(Some(power_b_w), Some(power_r_w));
        }
    }
    let trace = Trace {
        samples,
        joints,
        energy_j: rigs.iter().map(Rig::energy_j).sum(),
    };
    let recording = record.then(|| Recording {
        spec: spec.clone(),
        steps: recorded,
        reused,
    });
    Ok((trace, recording))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{self, ControllerKind};

    /// Segment 0 of `name` as a loop, with `controller`.
    fn spec(name: &str, controller: ControllerParams<f64>) -> LoopSpec {
        let sc = scenario::by_name(name)
            .expect("the scenarios build")
            .expect("a scenario of the suite");
        LoopSpec {
            plants: vec![sc.plant; sc.joints],
            references: sc.segments[0].references.clone(),
            controller_model: sc.controller_model,
            controller: sc.with_settings(controller),
            sensor: sc.sensor,
            duration_s: sc.segments[0].duration_s,
            seed: 1,
            room_changes: sc.segments[0].room_changes.clone(),
        }
    }

    fn dismc() -> ControllerParams<f64> {
        ControllerKind::Dismc.params(ControllerParams::for_wire(&WireParams::thesis_table1()))
    }

    /// The controller's power readings come through the supply's readback
    /// model: with the CPX200's 10 mV / 1 mA and meter noise the currents
    /// differ from a run with an exact readback, and the tracking stays
    /// close (the estimator averages the readings).
    #[test]
    fn the_loop_reads_power_through_the_supply_readback() {
        let realistic = spec("sine-0.04", dismc());
        let mut exact = realistic.clone();
        for plant in &mut exact.plants {
            plant.sensors = plant.sensors.with_exact_readback();
        }
        assert_ne!(realistic.plants[0].sensors, exact.plants[0].sensors);
        let a = run_loop(&realistic).expect("runs");
        let b = run_loop(&exact).expect("runs");
        // What the readings feed: the temperature estimate.
        let differing = a
            .samples
            .iter()
            .zip(&b.samples)
            .filter(|(x, y)| x.est_b_c != y.est_b_c)
            .count();
        let largest = a
            .samples
            .iter()
            .zip(&b.samples)
            .map(|(x, y)| (x.est_b_c - y.est_b_c).abs())
            .fold(0.0, f64::max);
        assert!(
            differing > a.samples.len() / 2,
            "{differing} samples differ"
        );
        println!("{differing} estimates differ, by at most {largest} °C");
        assert!(largest < 2.0, "{largest} °C");
        let rms = |t: &Trace| {
            let n = t.samples.len() as f64;
            (t.samples
                .iter()
                .map(|s| (s.true_rad - s.reference_rad).powi(2))
                .sum::<f64>()
                / n)
                .sqrt()
        };
        let (ra, rb) = (rms(&a), rms(&b));
        assert!((ra / rb - 1.0).abs() < 0.15, "{ra} vs {rb} rad");
    }

    #[test]
    fn a_run_reusing_a_recording_is_the_run_without_it() {
        let base_spec = spec("large-steps", dismc());
        let (base_trace, recording) = run_loop_reusing(&base_spec, None).expect("runs");
        assert_eq!(base_trace, run_loop(&base_spec).expect("runs"));
        // A cap 10 °C lower: the same currents until it first binds, then others.
        let lower_cap = ControllerParams {
            max_temperature_c: Some(80.0),
            ..dismc()
        };
        let variant = spec("large-steps", lower_cap);
        let (reused, kept) = run_loop_reusing(&variant, Some(&recording)).expect("runs");
        let fresh = run_loop(&variant).expect("runs");
        assert_eq!(reused, fresh);
        let first_difference = fresh
            .samples
            .iter()
            .zip(&base_trace.samples)
            .position(|(a, b)| a.current_b_a != b.current_b_a || a.current_r_a != b.current_r_a);
        // The case is one that reuses part of the run, then simulates the rest.
        assert!(
            matches!(first_difference, Some(k) if k > 10),
            "first differing sample {first_difference:?}"
        );
        // Exactly the samples before it were taken from the recording.
        assert_eq!(
            kept.steps_reused(),
            (fresh.samples.len(), first_difference.unwrap_or(0))
        );
        assert_eq!(recording.steps_reused(), (base_trace.samples.len(), 0));
    }

    #[test]
    fn the_recording_is_what_a_reusing_run_steps_to() {
        // Proof that the recording is used, not re-simulated: a recording whose
        // state is moved at one sample moves the reusing run from there on.
        let s = spec("sine-0.04", dismc());
        let (trace, mut recording) = run_loop_reusing(&s, None).expect("runs");
        let k = 100;
        recording.steps[k].1 = recording.steps[k].1.with_angle_moved_rad(0.05);
        let (moved, kept) = run_loop_reusing(&s, Some(&recording)).expect("runs");
        assert_eq!(moved.samples[..=k], trace.samples[..=k]);
        let after = (moved.samples[k + 1].true_rad - trace.samples[k + 1].true_rad).abs();
        assert!((after - 0.05).abs() < 1e-12, "moved by {after} rad");
        assert!(
            kept.steps_reused().1 > k,
            "reused {:?}",
            kept.steps_reused()
        );
        // A recording of another loop (another seed) is not used at all.
        let other = LoopSpec {
            seed: 2,
            ..s.clone()
        };
        let (unused, kept) = run_loop_reusing(&other, Some(&recording)).expect("runs");
        assert_eq!(unused, run_loop(&other).expect("runs"));
        assert_eq!(kept.steps_reused().1, 0);
    }
}
