//! The real-time loop: one joint at τ = 50 ms from a monotonic clock, with
//! overrun counting, a CSV log flushed on every exit path, and safe shutdown:
//! on the end, on Ctrl-C (a stop flag), on any error and on drop (also while
//! a panic unwinds) both outputs are switched off and confirmed off by
//! readback; if the readback fails, the report says so loudly.

use crate::aurora::Transform;
use crate::cpx::Output;
use crate::driver::{AuroraTracker, CpxSupply, DriverError};
use crate::emt::{axis, bend_angle, Vec3};
use smartjoint_core::{FaultReason, JointController, Mode, Setpoint};
use smartjoint_model::run::JointReference;
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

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
/// a calibrated joint axis (protocols/ndi-aurora.md §9).
pub struct EmtJoint<P> {
    tracker: AuroraTracker<P>,
    base: u8,
    tip: u8,
    joint_axis: Vec3,
}

impl<P: Read + Write> EmtJoint<P> {
    /// Base and tip handles and the joint axis in tracker coordinates.
    pub fn new(tracker: AuroraTracker<P>, base: u8, tip: u8, joint_axis: Vec3) -> Self {
        Self {
            tracker,
            base,
            tip,
            joint_axis,
        }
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
                (Some(b), Some(t)) => Some(bend_angle(b, t, self.joint_axis)),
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
                (Some(b), Some(t)) => Some(bend_angle(b, t, *a)),
                _ => None,
            })
            .collect())
    }
}

/// Timing of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    /// Controller period τ in simulated (or real) time, s.
    pub period_s: f64,
    /// Time runs this many times faster than the wall clock (1 on hardware).
    pub speed: f64,
    /// Length, s of loop time.
    pub duration_s: f64,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// The reference ran out.
    Completed,
    /// The stop flag was raised (Ctrl-C).
    Interrupted,
    /// A device, controller or plant error; the text says which.
    Failed(String),
}

/// What a run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopReport {
    /// Samples run.
    pub samples: usize,
    /// Periods whose work overran the wall period.
    pub overruns: usize,
    /// |actual − nominal| wall period, ms: p50, p99, max.
    pub jitter_ms: (f64, f64, f64),
    /// How it ended.
    pub ending: Ending,
    /// Whether both outputs were confirmed off at the end (false: say so loudly).
    pub outputs_confirmed_off: bool,
    /// The error of the final switch-off, if any.
    pub shutdown_error: Option<String>,
}

/// Switches the source off when dropped, including while a panic unwinds.
struct SafeOff<'a, S: CurrentSource> {
    source: &'a mut S,
    confirmed: Option<Result<(), String>>,
}

impl<S: CurrentSource> SafeOff<'_, S> {
    fn shut_down(&mut self) -> Result<(), String> {
        if self.confirmed.is_none() {
            self.confirmed = Some(self.source.all_off().map_err(|e| e.to_string()));
        }
        self.confirmed.clone().unwrap_or(Ok(()))
    }
}

impl<S: CurrentSource> Drop for SafeOff<'_, S> {
    fn drop(&mut self) {
        if let Err(e) = self.shut_down() {
            eprintln!("DANGER: could not confirm both outputs off: {e}");
        }
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Runs one joint. `after_period(t)` is called after each period's currents
/// are set (the virtual rig advances its physics there; no-op on hardware).
/// The CSV log gets one row per sample and is flushed on every exit path.
#[allow(clippy::too_many_arguments)]
pub fn run<S: CurrentSource, A: AngleSensor, W: Write>(
    controller: &mut JointController<f64>,
    reference: &JointReference,
    source: &mut S,
    sensor: &mut A,
    config: LoopConfig,
    log: &mut W,
    stop: &AtomicBool,
    mut after_period: impl FnMut(f64) -> Result<(), String>,
) -> LoopReport {
    let mut guard = SafeOff {
        source,
        confirmed: None,
    };
    let wall_period = Duration::from_secs_f64(config.period_s / config.speed.max(1e-9));
    let steps = (config.duration_s / config.period_s).round() as usize;
    let mut starts = Vec::with_capacity(steps);
    let mut overruns = 0;
    let mut ending = Ending::Completed;
    let _ = writeln!(log, "time_s,reference_rad,measured_rad,current_b_a,current_r_a,measured_b_a,measured_r_a,temp_b_c,temp_r_c,mode");
    let t0 = Instant::now();
    let mut samples = 0;
    for k in 0..steps {
        if stop.load(Ordering::Relaxed) {
            ending = Ending::Interrupted;
            break;
        }
        let deadline = t0 + wall_period * k as u32;
        let now = Instant::now();
        if now < deadline {
            std::thread::sleep(deadline - now);
        }
        starts.push(Instant::now());
        let t = k as f64 * config.period_s;
        let measured = match sensor.read_angle() {
            Ok(m) => m,
            Err(e) => {
                ending = Ending::Failed(format!("tracker: {e}"));
                break;
            }
        };
        let sp = Setpoint {
            now_rad: reference.at(t),
            next_rad: reference.at(t + config.period_s),
        };
        let out = controller.step(sp, measured);
        let applied = match guard.source.drive(out.current_b_a, out.current_r_a) {
            Ok(a) => a,
            Err(e) => {
                ending = Ending::Failed(format!("supply: {e}"));
                break;
            }
        };
        let _ = writeln!(
            log,
            "{t:.3},{:.6},{},{:.4},{:.4},{:.4},{:.4},{:.3},{:.3},{:?}",
            sp.now_rad,
            measured.map_or(String::new(), |m| format!("{m:.6}")),
            out.current_b_a,
            out.current_r_a,
            applied.0,
            applied.1,
            out.temp_b_c,
            out.temp_r_c,
            out.mode
        );
        samples += 1;
        // A supply that does not deliver what it was asked (a trip) is a fault.
        for (asked, got, n) in [
            (out.current_b_a, applied.0, 1),
            (out.current_r_a, applied.1, 2),
        ] {
            if asked > 0.05 && got < 0.5 * asked {
                ending = Ending::Failed(format!(
                    "supply output {n} delivers {got:.3} A of {asked:.3} A (tripped?)"
                ));
            }
        }
        if let Mode::Fault(reason) = out.mode {
            let why = match reason {
                FaultReason::Stall => "stall (obstacle)",
                FaultReason::SensorTimeout => "sensor timeout",
                FaultReason::NonFiniteMeasurement => "non-finite measurement",
                FaultReason::MeasurementOutOfRange => "measurement out of range",
                FaultReason::InvalidReference => "invalid reference",
                FaultReason::ControlOverflow => "control overflow",
            };
            ending = Ending::Failed(format!("controller fault: {why}"));
        }
        if ending != Ending::Completed {
            break;
        }
        if let Err(e) = after_period(t + config.period_s) {
            ending = Ending::Failed(format!("plant: {e}"));
            break;
        }
        if Instant::now() > deadline + wall_period {
            overruns += 1;
        }
    }
    let shutdown = guard.shut_down();
    let _ = log.flush();
    let mut jitter: Vec<f64> = starts
        .windows(2)
        .map(|w| ((w[1] - w[0]).as_secs_f64() - wall_period.as_secs_f64()).abs() * 1e3)
        .collect();
    jitter.sort_by(f64::total_cmp);
    LoopReport {
        samples,
        overruns,
        jitter_ms: (
            percentile(&jitter, 0.5),
            percentile(&jitter, 0.99),
            jitter.last().copied().unwrap_or(0.0),
        ),
        ending,
        outputs_confirmed_off: shutdown.is_ok(),
        shutdown_error: shutdown.err(),
    }
}
