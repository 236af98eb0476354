//! The real-time loop: one or more joints at τ = 50 ms from one monotonic clock, with a
//! deadline policy (a late period or K overruns in a row are faults), a CSV
//! log flushed row by row (a write error ends the run), and safe shutdown:
//! on the end, on a stop request (the CLI raises it on SIGINT, SIGTERM,
//! SIGHUP, SIGQUIT and SIGTSTP), on any error of any joint and on drop (also
//! while a panic unwinds) every output is switched off and confirmed off by
//! readback; if the readback fails, the report says so loudly.

use super::guard::SafeOff;
use super::io::{AngleSensor, CurrentSource, Reading};
use smartjoint_core::direction::{DirectionCheck, DirectionFault, DirectionParams};
use smartjoint_core::{FaultReason, JointController, JointOutput, Mode, Setpoint};
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// When lateness is a fault (the joint's heaters must not run on a loop that
/// has lost its clock: a stopped process, a stalled device, an overloaded machine).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DeadlinePolicy {
    /// A period that starts later than this many periods after its deadline
    /// is a fault (default 1: after a stop or a stall, never a catch-up burst).
    pub max_lateness_periods: f64,
    /// This many overruns in a row (a period's work ending after the next
    /// deadline) are a fault (default 3).
    pub max_consecutive_overruns: u32,
}

impl DeadlinePolicy {
    /// A late start beyond `max_lateness_periods` periods, or
    /// `max_consecutive_overruns` overruns in a row, ends the run
    /// ([`LoopConfig::validate`] checks both).
    pub fn new(max_lateness_periods: f64, max_consecutive_overruns: u32) -> Self {
        Self {
            max_lateness_periods,
            max_consecutive_overruns,
        }
    }
}

impl Default for DeadlinePolicy {
    fn default() -> Self {
        Self {
            max_lateness_periods: 1.0,
            max_consecutive_overruns: 3,
        }
    }
}

/// Timing of the loop ([`LoopConfig::new`], then `with_…`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct LoopConfig {
    /// Controller period τ in simulated (or real) time, s.
    pub period_s: f64,
    /// Time runs this many times faster than the wall clock (1 on hardware).
    pub speed: f64,
    /// Length, s of loop time.
    pub duration_s: f64,
    /// Lateness that ends the run; `None` only for a lockstep virtual rig,
    /// whose physics waits for the loop.
    pub deadline: Option<DeadlinePolicy>,
}

/// The most periods one run may have (10⁷: about six days at 50 ms).
pub const MAX_PERIODS: f64 = 1e7;

/// The range of `speed` (simulated time per wall-clock time): down to
/// 1,000× slower than real time (a 10 s period then waits 2.8 h; anything
/// slower would not fit a wall-clock wait), up to 1,000× faster.
pub const SPEED_RANGE: core::ops::RangeInclusive<f64> = 1e-3..=1e3;

impl LoopConfig {
    /// `duration_s` of loop time at `period_s` (the controllers' sample
    /// period), in real time with the default deadline policy: a bench's loop.
    pub fn new(period_s: f64, duration_s: f64) -> Self {
        Self {
            period_s,
            speed: 1.0,
            duration_s,
            deadline: Some(DeadlinePolicy::default()),
        }
    }

    /// Time this many times faster than the wall clock (a virtual rig).
    pub fn with_speed(self, speed: f64) -> Self {
        Self { speed, ..self }
    }

    /// The deadline policy; `None` only for a lockstep virtual rig, whose
    /// physics waits for the loop.
    pub fn with_deadline(self, deadline: Option<DeadlinePolicy>) -> Self {
        Self { deadline, ..self }
    }

    /// Checks every field and returns the number of periods; the error
    /// names the field and the allowed range.
    pub fn validate(&self) -> Result<usize, LoopConfigError> {
        let bad = |field: &'static str, value: f64, allowed: &'static str| {
            Err(LoopConfigError::OutOfRange {
                field,
                value,
                allowed,
            })
        };
        if !(self.period_s.is_finite() && self.period_s >= 1e-4 && self.period_s <= 10.0) {
            return bad("period_s", self.period_s, "1e-4 to 10 s");
        }
        if !SPEED_RANGE.contains(&self.speed) {
            return bad("speed", self.speed, "0.001 to 1000");
        }
        let periods = self.duration_s / self.period_s;
        if !(self.duration_s.is_finite() && self.duration_s >= 0.0 && periods <= MAX_PERIODS) {
            return bad("duration_s", self.duration_s, "0 to 1e7 periods");
        }
        if let Some(d) = self.deadline {
            if !(d.max_lateness_periods.is_finite() && d.max_lateness_periods > 0.0) {
                return bad("max_lateness_periods", d.max_lateness_periods, "above 0");
            }
            if d.max_consecutive_overruns == 0 {
                return bad("max_consecutive_overruns", 0.0, "1 or more");
            }
        }
        Ok(periods.round() as usize)
    }
}

/// Why a loop cannot start: a field out of range, or controllers, references
/// and devices that do not fit together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LoopConfigError {
    /// A field of [`LoopConfig`] out of its range.
    #[error("{field} = {value:?}: allowed {allowed}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// Not one controller, reference, driven and measured joint each.
    #[error("{controllers} controllers, {references} references, a current source for {driven} joints and a sensor for {measured}")]
    JointCounts {
        /// Controllers given.
        controllers: usize,
        /// References given.
        references: usize,
        /// Joints the current source drives.
        driven: usize,
        /// Joints the sensor measures.
        measured: usize,
    },
    /// The loop's period is not the one the controllers were designed for
    /// (Φ, Γ, the thermal decay).
    #[error(
        "period_s = {period_s:?} s is not the controllers' sample period ({controller_s:?} s)"
    )]
    PeriodMismatch {
        /// The loop's period, s.
        period_s: f64,
        /// A controller's sample period, s.
        controller_s: f64,
    },
    /// The direction check could not be set up for this period.
    #[error("direction check: {0}")]
    DirectionCheck(smartjoint_core::ConfigError),
}

/// Why a run failed. Every failure ends with both outputs switched off.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Failure {
    /// The loop's configuration is out of range.
    #[error("loop configuration: {0}")]
    Config(LoopConfigError),
    /// The tracker failed (timeout, CRC, disconnect, …).
    #[error("tracker: {0}")]
    Tracker(String),
    /// The supply failed.
    #[error("supply: {0}")]
    Supply(String),
    /// An output does not deliver what it was asked (a trip).
    #[error("joint {}: the {wire} output delivers {got_a:.3} A of {asked_a:.3} A (tripped, or nothing connected to it?)", .joint + 1)]
    Trip {
        /// Joint index, from 0 (the message counts from 1).
        joint: usize,
        /// "SMA_B" or "SMA_R".
        wire: &'static str,
        /// Requested, A.
        asked_a: f64,
        /// Read back, A.
        got_a: f64,
    },
    /// A joint's controller latched a fault.
    #[error("joint {}: controller fault: {reason}", .joint + 1)]
    Controller {
        /// Joint index, from 0.
        joint: usize,
        /// The fault.
        reason: FaultReason,
    },
    /// A joint moved persistently away from the reference while the wire
    /// that should close the error was heated ([`smartjoint_core::direction`]).
    #[error("joint {}: the angle moves away from the reference while {wire} heats, against that wire's pull: a flipped or wrong joint axis (the axis file), swapped SMA_B and SMA_R wires, or a coil on another joint; check the setup (`smartjoint calibrate-axis`)", .joint + 1)]
    WrongDirection {
        /// Joint index, from 0.
        joint: usize,
        /// "SMA_B" or "SMA_R": the wire that was heated.
        wire: &'static str,
    },
    /// A joint did not move while the wire that should close a large error
    /// was heated ([`smartjoint_core::direction`]).
    #[error("joint {}: the angle does not move while {wire} heats, far from the reference: swapped SMA_B and SMA_R wires (the joint held at its stop), a wire not connected, a joint axis orthogonal to the bend (the axis file), a coil on another joint or a blocked joint; check the setup (`smartjoint calibrate-axis`)", .joint + 1)]
    NoResponse {
        /// Joint index, from 0.
        joint: usize,
        /// "SMA_B" or "SMA_R": the wire that was heated.
        wire: &'static str,
    },
    /// A period started too late.
    #[error("deadline missed: a period started {late_ms:.1} ms late (allowed {allowed_ms:.1} ms)")]
    Deadline {
        /// How late, ms of wall time.
        late_ms: f64,
        /// The policy's limit, ms of wall time.
        allowed_ms: f64,
    },
    /// Too many overruns in a row.
    #[error("{0} consecutive overruns (the period's work took longer than the period)")]
    Overruns(u32),
    /// The log could not be written.
    #[error("log: {0}")]
    Log(String),
    /// The virtual rig's physics failed.
    #[error("plant: {0}")]
    Plant(String),
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Ending {
    /// The reference ran out.
    Completed,
    /// A stop was requested (the value given to the stop flag: the CLI uses the signal number).
    Interrupted(usize),
    /// A device, controller, timing, log or plant failure.
    Failed(Failure),
}

/// What a run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopReport {
    /// Samples run (= rows in the log after its header).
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
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Where the loop takes one joint's reference from, sample by sample.
pub trait ReferenceSource {
    /// r_k of the next sample (rad), with `ahead` refilled with r_{k+1}, …
    /// as far as this source sees, at most `window` values; `None` when the
    /// reference has ended (the run completes).
    fn next_reference(&mut self, window: usize, ahead: &mut Vec<f64>) -> Option<f64>;
}

/// Any iterator of setpoints (a core [`smartjoint_core::ReferenceGenerator`]):
/// r_k and r_{k+1} only, so a controller's preview does not act.
impl<I: Iterator<Item = Setpoint<f64>>> ReferenceSource for I {
    fn next_reference(&mut self, _window: usize, ahead: &mut Vec<f64>) -> Option<f64> {
        let sp = self.next()?;
        ahead.clear();
        ahead.push(sp.next_rad);
        Some(sp.now_rad)
    }
}

/// A reference known as a function of time (rad at t s), sampled every
/// `period_s`: it previews as far as the controller asks, so the
/// controller's preview ([`smartjoint_core::preview`]) acts on the bench as
/// in simulation. It never ends: the run's duration does.
#[derive(Debug, Clone)]
pub struct Previewed<F> {
    reference: F,
    period_s: f64,
    k: u64,
}

impl<F: FnMut(f64) -> f64> Previewed<F> {
    /// `reference(t_s)` sampled every `period_s` from t = 0.
    pub fn new(reference: F, period_s: f64) -> Self {
        Self {
            reference,
            period_s,
            k: 0,
        }
    }
}

impl<F: FnMut(f64) -> f64> ReferenceSource for Previewed<F> {
    fn next_reference(&mut self, window: usize, ahead: &mut Vec<f64>) -> Option<f64> {
        let t = self.k as f64 * self.period_s;
        self.k += 1;
        ahead.clear();
        ahead.extend((1..=window.max(1)).map(|i| (self.reference)(t + i as f64 * self.period_s)));
        Some((self.reference)(t))
    }
}

/// The log's header; one row per joint and sample follows. `temp_*_c` are
/// the controller's estimates (°C); `latent_*_c` the latent heat booked for
/// each wire's T_max cap after the sample (°C, the cap acts on the estimate
/// less it; the simulation CSV has the same two last columns).
pub const LOG_HEADER: &str = "time_s,wall_s,joint,reference_rad,measured_rad,current_b_a,current_r_a,measured_b_a,measured_r_a,temp_b_c,temp_r_c,mode,latent_b_c,latent_r_c,cooling_factor";

/// Runs one or more joints for `config.duration_s`, or until a joint's
/// `setpoints` run out (a [`ReferenceSource`]: an iterator of r_k, r_{k+1},
/// e.g. a core [`smartjoint_core::ReferenceGenerator`], or a [`Previewed`]
/// reference that also gives the controller's preview window): `controllers[j]` drives
/// joint j from `setpoints[j]` and the sensor's angle j, all in one period
/// with one deadline. `after_period(t)` is called after each period's
/// currents are set (the virtual rig advances its physics there; no-op on
/// hardware). The CSV log gets one row per joint and sample, flushed as it is
/// written: a log that cannot be written ends the run. `stop` is polled every
/// period: any non-zero value ends the run as [`Ending::Interrupted`] with
/// that value. Any fault of any joint ends the run for all; on every exit
/// every output is switched off and confirmed by readback before this returns.
#[allow(clippy::too_many_arguments)]
pub fn run<S: CurrentSource, A: AngleSensor, W: Write, I: ReferenceSource, E: std::fmt::Display>(
    controllers: &mut [JointController<f64>],
    setpoints: &mut [I],
    source: &mut S,
    sensor: &mut A,
    config: LoopConfig,
    log: &mut W,
    stop: &AtomicUsize,
    mut after_period: impl FnMut(f64) -> Result<(), E>,
) -> LoopReport {
    let mut guard = SafeOff {
        source,
        confirmed: None,
    };
    let mut starts = Vec::new();
    let mut overruns = 0;
    let mut samples = 0;
    let counts = JointCounts {
        controllers: controllers.len(),
        references: setpoints.len(),
        driven: guard.source.joints(),
        measured: sensor.joints(),
    };
    let ending = match check_setup(&config, controllers, counts) {
        Err(e) => Ending::Failed(Failure::Config(e)),
        Ok(steps) => {
            // Enough for an ordinary run; a days-long one grows as it goes.
            starts.reserve(steps.min(100_000));
            run_periods(
                (controllers, setpoints),
                guard.source,
                sensor,
                config,
                steps,
                log,
                stop,
                &mut after_period,
                (&mut starts, &mut overruns, &mut samples),
            )
        }
    };
    let shutdown = guard.shut_down();
    let wall_period_s = config.period_s / config.speed;
    let mut jitter: Vec<f64> = starts
        .windows(2)
        .map(|w| ((w[1] - w[0]).as_secs_f64() - wall_period_s).abs() * 1e3)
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

/// How many joints each part of a run serves.
#[derive(Clone, Copy)]
struct JointCounts {
    controllers: usize,
    references: usize,
    driven: usize,
    measured: usize,
}

/// The number of periods, once the configuration is in range, every part
/// serves the same joints, and the loop runs at the controllers' period.
fn check_setup(
    config: &LoopConfig,
    controllers: &[JointController<f64>],
    n: JointCounts,
) -> Result<usize, LoopConfigError> {
    let steps = config.validate()?;
    let j = n.controllers;
    if j == 0 || n.references != j || n.driven != j || n.measured != j {
        return Err(LoopConfigError::JointCounts {
            controllers: j,
            references: n.references,
            driven: n.driven,
            measured: n.measured,
        });
    }
    // The controllers were designed for their sample period (Φ, Γ, the
    // thermal decay): a loop at another period would run them wrong.
    let mismatch = controllers
        .iter()
        .map(|c| c.config().sample_period_s())
        .find(|tau| (tau - config.period_s).abs() > 1e-9 * tau.abs());
    if let Some(controller_s) = mismatch {
        return Err(LoopConfigError::PeriodMismatch {
            period_s: config.period_s,
            controller_s,
        });
    }
    Ok(steps)
}

fn log_row<W: Write>(log: &mut W, row: std::fmt::Arguments<'_>) -> Result<(), Failure> {
    log.write_fmt(row)
        .and_then(|()| log.write_all(b"\n"))
        .and_then(|()| log.flush())
        .map_err(|e| Failure::Log(e.to_string()))
}

/// The periods of one run; returns how it ended (outputs still as last set).
#[allow(clippy::too_many_arguments)]
fn run_periods<
    S: CurrentSource,
    A: AngleSensor,
    W: Write,
    I: ReferenceSource,
    E: std::fmt::Display,
>(
    (controllers, setpoints): (&mut [JointController<f64>], &mut [I]),
    source: &mut S,
    sensor: &mut A,
    config: LoopConfig,
    steps: usize,
    log: &mut W,
    stop: &AtomicUsize,
    after_period: &mut impl FnMut(f64) -> Result<(), E>,
    (starts, overruns, samples): (&mut Vec<Instant>, &mut usize, &mut usize),
) -> Ending {
    let wall_period = Duration::from_secs_f64(config.period_s / config.speed);
    let mut joints = match Joints::new(controllers, config.period_s) {
        Ok(j) => j,
        Err(f) => return Ending::Failed(f),
    };
    if let Err(f) = log_row(log, format_args!("{LOG_HEADER}")) {
        return Ending::Failed(f);
    }
    let mut consecutive_overruns = 0;
    let t0 = Instant::now();
    for k in 0..steps {
        let deadline = t0 + wall_period.mul_f64(k as f64);
        let start = match begin_period(deadline, wall_period, config.deadline, stop) {
            Ok(start) => start,
            Err(ending) => return ending,
        };
        starts.push(start);
        let t = k as f64 * config.period_s;
        if !joints.next_references(setpoints) {
            return Ending::Completed;
        }
        let period = Period {
            t,
            wall_s: start.duration_since(t0).as_secs_f64(),
        };
        if let Err(f) = joints.sample(controllers, source, sensor, log, period) {
            return Ending::Failed(f);
        }
        *samples += 1;
        if let Err(f) = joints.check_delivery(controllers) {
            return Ending::Failed(f);
        }
        if let Err(e) = after_period(t + config.period_s) {
            return Ending::Failed(Failure::Plant(e.to_string()));
        }
        let overran = Instant::now() > deadline + wall_period;
        *overruns += usize::from(overran);
        consecutive_overruns = if overran { consecutive_overruns + 1 } else { 0 };
        match config.deadline {
            Some(policy) if consecutive_overruns >= policy.max_consecutive_overruns => {
                return Ending::Failed(Failure::Overruns(consecutive_overruns));
            }
            _ => {}
        }
    }
    Ending::Completed
}

/// Sleeps until `deadline`, then: a stop requested meanwhile ends the run
/// before another current is set, and so does a period that starts later
/// than the policy allows. The period's start otherwise.
fn begin_period(
    deadline: Instant,
    wall_period: Duration,
    policy: Option<DeadlinePolicy>,
    stop: &AtomicUsize,
) -> Result<Instant, Ending> {
    let now = Instant::now();
    if now < deadline {
        std::thread::sleep(deadline - now);
    }
    match stop.load(Ordering::Relaxed) {
        0 => {}
        cause => return Err(Ending::Interrupted(cause)),
    }
    let start = Instant::now();
    if let Some(policy) = policy {
        let late = start.saturating_duration_since(deadline);
        let allowed = wall_period.mul_f64(policy.max_lateness_periods);
        if late > allowed {
            return Err(Ending::Failed(Failure::Deadline {
                late_ms: late.as_secs_f64() * 1e3,
                allowed_ms: allowed.as_secs_f64() * 1e3,
            }));
        }
    }
    Ok(start)
}

/// The times of one period: loop time and wall time since the start, s.
#[derive(Clone, Copy)]
struct Period {
    t: f64,
    wall_s: f64,
}

/// A measurement in the log: rad to 6 places, or an empty field for none
/// (formatted in place: a log row allocates nothing).
struct Blank(Option<f64>);

impl std::fmt::Display for Blank {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(m) => write!(f, "{m:.6}"),
            None => Ok(()),
        }
    }
}

/// What the loop keeps for its joints from period to period: each joint's
/// preview window and direction check, and what the last sample asked,
/// measured and got (one entry per joint, allocated once).
struct Joints {
    window_len: Vec<usize>,
    windows: Vec<Vec<f64>>,
    directions: Vec<DirectionCheck<f64>>,
    now_rad: Vec<f64>,
    outs: Vec<JointOutput<f64>>,
    asked_a: Vec<(f64, f64)>,
    measured: Vec<Option<f64>>,
    applied: Vec<[Reading; 2]>,
}

impl Joints {
    fn new(controllers: &[JointController<f64>], period_s: f64) -> Result<Self, Failure> {
        let n = controllers.len();
        // Each joint's window: as far as its controller's preview reads.
        let window_len: Vec<usize> = controllers
            .iter()
            .map(|c| {
                c.config()
                    .params()
                    .preview
                    .map_or(1, |p| p.window_samples as usize)
            })
            .collect();
        let check = DirectionCheck::new(DirectionParams::default(), period_s)
            .map_err(|e| Failure::Config(LoopConfigError::DirectionCheck(e)))?;
        Ok(Self {
            windows: window_len.iter().map(|&w| Vec::with_capacity(w)).collect(),
            window_len,
            directions: vec![check; n],
            now_rad: Vec::with_capacity(n),
            outs: Vec::with_capacity(n),
            asked_a: Vec::with_capacity(n),
            measured: vec![None; n],
            applied: vec![[Reading::default(); 2]; n],
        })
    }

    /// Each joint's r_k and window; false when a reference has ended.
    fn next_references<I: ReferenceSource>(&mut self, setpoints: &mut [I]) -> bool {
        self.now_rad.clear();
        for ((g, ahead), window) in setpoints
            .iter_mut()
            .zip(self.windows.iter_mut())
            .zip(&self.window_len)
        {
            let Some(now) = g.next_reference(*window, ahead) else {
                return false;
            };
            self.now_rad.push(now);
        }
        true
    }

    /// One sample of every joint: angles, controllers, the direction check
    /// (a setup driving a joint the wrong way is stopped before this
    /// sample's currents are set), the currents and their readback, the log.
    fn sample<S: CurrentSource, A: AngleSensor, W: Write>(
        &mut self,
        controllers: &mut [JointController<f64>],
        source: &mut S,
        sensor: &mut A,
        log: &mut W,
        period: Period,
    ) -> Result<(), Failure> {
        sensor
            .read_angles(&mut self.measured)
            .map_err(|e| Failure::Tracker(e.to_string()))?;
        self.outs.clear();
        for ((c, (now, ahead)), m) in controllers
            .iter_mut()
            .zip(self.now_rad.iter().zip(&self.windows))
            .zip(&self.measured)
        {
            self.outs.push(c.step_preview(*now, ahead, *m));
        }
        self.check_directions()?;
        self.asked_a.clear();
        self.asked_a
            .extend(self.outs.iter().map(|o| (o.current_b_a, o.current_r_a)));
        source
            .drive(&self.asked_a, &mut self.applied)
            .map_err(|e| Failure::Supply(e.to_string()))?;
        self.log(controllers, log, period)
    }

    fn check_directions(&mut self) -> Result<(), Failure> {
        for (j, ((check, out), (sp, m))) in self
            .directions
            .iter_mut()
            .zip(&self.outs)
            .zip(self.now_rad.iter().zip(&self.measured))
            .enumerate()
        {
            if !check.update(*sp, *m, out.current_b_a, out.current_r_a) {
                continue;
            }
            let (sma_b, moving) = match check.fault() {
                Some(DirectionFault::NoResponse { sma_b }) => (sma_b, false),
                Some(DirectionFault::Away { sma_b }) => (sma_b, true),
                _ => (true, true),
            };
            let wire = if sma_b { "SMA_B" } else { "SMA_R" };
            return Err(if moving {
                Failure::WrongDirection { joint: j, wire }
            } else {
                Failure::NoResponse { joint: j, wire }
            });
        }
        Ok(())
    }

    /// One log row per joint, flushed.
    fn log<W: Write>(
        &self,
        controllers: &[JointController<f64>],
        log: &mut W,
        Period { t, wall_s }: Period,
    ) -> Result<(), Failure> {
        for (j, (((out, sp), (m, got)), controller)) in self
            .outs
            .iter()
            .zip(&self.now_rad)
            .zip(self.measured.iter().zip(&self.applied))
            .zip(controllers)
            .enumerate()
        {
            let (latent_b_c, latent_r_c) = controller.latent_deficits_c();
            let cooling = controller.cooling_factor();
            log_row(
                log,
                format_args!(
                    "{t:.3},{wall_s:.3},{j},{sp:.6},{},{:.4},{:.4},{:.4},{:.4},{:.3},{:.3},{},{latent_b_c:.3},{latent_r_c:.3},{cooling:.4}",
                    Blank(*m),
                    out.current_b_a,
                    out.current_r_a,
                    got[0].amps,
                    got[1].amps,
                    out.temp_b_c,
                    out.temp_r_c,
                    out.mode.as_str(),
                ),
            )?;
        }
        Ok(())
    }

    /// After the sample is logged: a supply that does not deliver what it
    /// was asked (a trip) or a latched controller fault ends the run;
    /// otherwise each readback is the power of the period just started (the
    /// estimator's resistance feedback, ignored if implausible).
    fn check_delivery(&self, controllers: &mut [JointController<f64>]) -> Result<(), Failure> {
        for (j, ((out, got), controller)) in self
            .outs
            .iter()
            .zip(&self.applied)
            .zip(controllers.iter_mut())
            .enumerate()
        {
            for (asked_a, got_a, wire) in [
                (out.current_b_a, got[0].amps, "SMA_B"),
                (out.current_r_a, got[1].amps, "SMA_R"),
            ] {
                // A readback that is not a number counts as not delivered.
                if asked_a > 0.05 && (got_a.is_nan() || got_a < 0.5 * asked_a) {
                    return Err(Failure::Trip {
                        joint: j,
                        wire,
                        asked_a,
                        got_a,
                    });
                }
            }
            if let Mode::Fault(reason) = out.mode {
                return Err(Failure::Controller { joint: j, reason });
            }
            controller.record_power(got[0].power_w(), got[1].power_w());
        }
        Ok(())
    }
}
