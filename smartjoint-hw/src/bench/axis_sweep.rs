//! The joint-axis calibration: an open-loop sweep — SMA_B heated for a
//! bounded time, then SMA_R — while the tracker records both coils, then the
//! fit of [`crate::aurora::geometry::fit_joint_axis`]. Both outputs are
//! switched off and confirmed on every way out, as in the control loop.

use super::guard::SafeOff;
use super::io::{CurrentSource, Reading};
use crate::aurora::driver::AuroraTracker;
use crate::aurora::geometry::{bend_angle, fit_joint_axis, AxisFit, AxisFitError, Vec3};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The sweep: SMA_B at `current_a` for `bend_s`, then SMA_R at `current_a`
/// for `reset_s`, one tracker frame every `period_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SweepConfig {
    /// Current of either wire, A (0.05–1.5).
    pub current_a: f64,
    /// SMA_B's heating time, s (0.5–30).
    pub bend_s: f64,
    /// SMA_R's heating time, s (0.5–30).
    pub reset_s: f64,
    /// Sample period, s (0.01–1).
    pub period_s: f64,
    /// Simulated time per wall-clock time (1 on a real bench; 0.001 to 1000).
    pub speed: f64,
}

impl SweepConfig {
    /// The thesis joint: 1.0 A, 5 s each way, 50 ms.
    pub fn thesis() -> Self {
        Self {
            current_a: 1.0,
            bend_s: 5.0,
            reset_s: 5.0,
            period_s: 0.05,
            speed: 1.0,
        }
    }

    /// Either wire heated at `current_a` (A).
    pub fn with_current_a(self, current_a: f64) -> Self {
        Self { current_a, ..self }
    }

    /// SMA_B heated for `bend_s`, then SMA_R for `reset_s` (s).
    pub fn with_heating_s(self, bend_s: f64, reset_s: f64) -> Self {
        Self {
            bend_s,
            reset_s,
            ..self
        }
    }

    /// Time this many times faster than the wall clock (a virtual rig).
    pub fn with_speed(self, speed: f64) -> Self {
        Self { speed, ..self }
    }

    /// Checks every field against its range; the error names the field.
    pub fn validate(&self) -> Result<(), SweepConfigError> {
        let check = |value: f64, lo: f64, hi: f64, field: &'static str, unit: &'static str| {
            if value.is_finite() && (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(SweepConfigError {
                    field,
                    value,
                    range: (lo, hi),
                    unit,
                })
            }
        };
        check(self.current_a, 0.05, 1.5, "current_a", "A")?;
        check(self.bend_s, 0.5, 30.0, "bend_s", "s")?;
        check(self.reset_s, 0.5, 30.0, "reset_s", "s")?;
        check(self.period_s, 0.01, 1.0, "period_s", "s")?;
        let speed = super::realtime::SPEED_RANGE;
        check(
            self.speed,
            *speed.start(),
            *speed.end(),
            "speed",
            "(simulated s per wall s)",
        )
    }
}

/// A field of [`SweepConfig`] out of its range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("`{field}` must be {} to {} {unit}, not {value:?}", .range.0, .range.1)]
pub struct SweepConfigError {
    /// The field.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The allowed range, inclusive.
    pub range: (f64, f64),
    /// The range's unit.
    pub unit: &'static str,
}

/// Why a sweep gave no axis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The configuration is out of range.
    #[error("sweep: {0}")]
    Config(SweepConfigError),
    /// The tracker failed (its error).
    #[error("tracker: {0}")]
    Tracker(String),
    /// The supply failed (its error).
    #[error("supply: {0}")]
    Supply(String),
    /// The hook after each period failed (the virtual rig's physics).
    #[error("plant: {0}")]
    Plant(String),
    /// The stop flag was raised (its value, e.g. a signal number).
    #[error("interrupted ({0})")]
    Interrupted(usize),
    /// The samples do not determine an axis.
    #[error("fit: {0}")]
    Fit(#[from] AxisFitError),
    /// The joint bent while SMA_R was heated, not while SMA_B was.
    #[error("the joint bent {bend_r_deg:.1}° while SMA_R (output 2) was heated but only {bend_b_deg:.1}° while SMA_B (output 1) was: the wires are swapped, or SMA_B is not connected")]
    WrongWires {
        /// Largest bend while SMA_B was heated, °.
        bend_b_deg: f64,
        /// Largest bend while SMA_R was heated, °.
        bend_r_deg: f64,
    },
}

/// How a sweep ended.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// The fitted axis, or why there is none.
    pub result: Result<AxisFit, SweepError>,
    /// Both outputs read back off at the end.
    pub outputs_confirmed_off: bool,
    /// Why they could not be confirmed off.
    pub shutdown_error: Option<String>,
}

/// Runs the sweep and fits the axis. `after_period(t)` is called after each
/// period's currents are set (the virtual rig advances its physics there).
pub fn sweep_axis<S: CurrentSource, P: Read + Write, E: std::fmt::Display>(
    source: &mut S,
    tracker: &mut AuroraTracker<P>,
    (base, tip): (u8, u8),
    config: SweepConfig,
    stop: &AtomicUsize,
    mut after_period: impl FnMut(f64) -> Result<(), E>,
) -> SweepReport {
    let mut guard = SafeOff {
        source,
        confirmed: None,
    };
    let result = match config.validate() {
        Err(e) => Err(SweepError::Config(e)),
        Ok(()) => record(
            guard.source,
            tracker,
            (base, tip),
            config,
            stop,
            &mut after_period,
        )
        .and_then(|(samples, bend_samples)| {
            let fit = fit_joint_axis(&samples)?;
            check_wires(&samples, bend_samples, &fit)?;
            Ok(fit)
        }),
    };
    let shutdown = guard.shut_down();
    SweepReport {
        result,
        outputs_confirmed_off: shutdown.is_ok(),
        shutdown_error: shutdown.err(),
    }
}

/// SMA_B must be the wire that bends the joint: the largest bend of its
/// phase (the first `bend_samples`) at least half the sweep's, which the
/// fit's sign makes positive. Swapped wires bend it only in SMA_R's phase.
fn check_wires(
    samples: &[(Vec3, Vec3)],
    bend_samples: usize,
    fit: &AxisFit,
) -> Result<(), SweepError> {
    let bend_deg = |s: &[(Vec3, Vec3)]| {
        s.iter()
            .filter_map(|&(b, t)| bend_angle(b, t, fit.axis))
            .map(|a| (a - fit.zero_rad).to_degrees())
            .fold(0.0f64, f64::max)
    };
    let (b_phase, r_phase) = samples.split_at(bend_samples.min(samples.len()));
    let (bend_b_deg, bend_r_deg) = (bend_deg(b_phase), bend_deg(r_phase));
    if bend_b_deg < 0.5 * bend_r_deg {
        return Err(SweepError::WrongWires {
            bend_b_deg,
            bend_r_deg,
        });
    }
    Ok(())
}

/// The periods of the sweep: (base, tip) coil axes of every frame that saw
/// both, and how many of them came while SMA_B was heated.
fn record<S: CurrentSource, P: Read + Write, E: std::fmt::Display>(
    source: &mut S,
    tracker: &mut AuroraTracker<P>,
    (base, tip): (u8, u8),
    config: SweepConfig,
    stop: &AtomicUsize,
    after_period: &mut impl FnMut(f64) -> Result<(), E>,
) -> Result<(Vec<(Vec3, Vec3)>, usize), SweepError> {
    let periods = ((config.bend_s + config.reset_s) / config.period_s).round() as usize;
    let bend_periods = (config.bend_s / config.period_s).round() as usize;
    let wall = Duration::from_secs_f64(config.period_s / config.speed);
    let mut samples = Vec::with_capacity(periods + 1);
    let mut bend_samples = 0;
    let t0 = Instant::now();
    for k in 0..=periods {
        let deadline = t0 + wall.mul_f64(k as f64);
        if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        match stop.load(Ordering::Relaxed) {
            0 => {}
            cause => return Err(SweepError::Interrupted(cause)),
        }
        let frame = tracker
            .frame()
            .map_err(|e| SweepError::Tracker(e.to_string()))?;
        if let (Some(b), Some(t)) = (frame.coil_axis(base), frame.coil_axis(tip)) {
            samples.push((b, t));
        }
        if k <= bend_periods {
            // This frame shows the motion of SMA_B's heating so far.
            bend_samples = samples.len();
        }
        if k == periods {
            break;
        }
        let (i_b, i_r) = if k < bend_periods {
            (config.current_a, 0.0)
        } else {
            (0.0, config.current_a)
        };
        source
            .drive(&[(i_b, i_r)], &mut [[Reading::default(); 2]])
            .map_err(|e| SweepError::Supply(e.to_string()))?;
        after_period((k + 1) as f64 * config.period_s)
            .map_err(|e| SweepError::Plant(e.to_string()))?;
    }
    Ok((samples, bend_samples))
}
