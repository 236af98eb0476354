//! Reference trajectories with one-step look-ahead (the law needs r_{k+1}).
//!
//! A [`Profile`] is a function of time; a [`ReferenceGenerator`] samples it
//! every τ and yields [`Setpoint`]s (r_k, r_{k+1}). All angles in rad.

use crate::c;
use crate::error::{check, ConfigError};
use heapless::Vec;
use nalgebra::RealField;

/// Most levels a [`Profile::Levels`] can hold (fixed capacity, no allocation).
pub const MAX_LEVELS: usize = 32;

/// Bounds of the validating constructors, so that every value a profile
/// gives stays finite: angles within ±1000 rad, rates within ±1000 rad/s,
/// frequencies up to 1000 Hz, times up to 1e9 s.
const ANGLE_BOUND_RAD: f64 = 1e3;
const RATE_BOUND_RAD_S: f64 = 1e3;
const FREQUENCY_BOUND_HZ: f64 = 1e3;
const TIME_BOUND_S: f64 = 1e9;

fn angle<T: RealField + Copy>(v: T, field: &'static str) -> Result<T, ConfigError> {
    let b: T = c(ANGLE_BOUND_RAD);
    check::within(v, -b, b, false, field, "-1000 to 1000 rad")
}

fn time<T: RealField + Copy>(v: T, field: &'static str) -> Result<T, ConfigError> {
    check::within(v, T::zero(), c(TIME_BOUND_S), false, field, "0 to 1e9 s")
}

/// The reference now and one sample ahead, rad.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint<T> {
    /// r_k, rad.
    pub now_rad: T,
    /// r_{k+1}, rad.
    pub next_rad: T,
}

impl<T: Copy> Setpoint<T> {
    /// A constant reference (r_{k+1} = r_k).
    pub fn hold(angle_rad: T) -> Self {
        Self {
            now_rad: angle_rad,
            next_rad: angle_rad,
        }
    }
}

/// A reference angle as a function of time. Build with the validating
/// constructors: a variant built by hand with absurd values may give a
/// non-finite angle, which the controller treats as an invalid reference
/// (a latched fault, outputs off).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Profile<T> {
    /// `before_rad` until `at_s`, then `after_rad`.
    Step {
        /// Angle before the step, rad.
        before_rad: T,
        /// Angle from `at_s` on, rad.
        after_rad: T,
        /// Step time, s.
        at_s: T,
    },
    /// Piecewise constant: each level held `dwell_s`, the last one forever.
    Levels {
        /// The levels in order, rad.
        levels: Vec<T, MAX_LEVELS>,
        /// Time per level, s.
        dwell_s: T,
    },
    /// offset + amplitude · sin(2π f t + phase).
    Sine {
        /// Offset, rad.
        offset_rad: T,
        /// Amplitude, rad.
        amplitude_rad: T,
        /// Frequency f, Hz.
        frequency_hz: T,
        /// Phase, rad.
        phase_rad: T,
    },
    /// `start_rad` until `start_s`, then rising at `rate_rad_s` until `end_s`, then held.
    Ramp {
        /// Initial angle, rad.
        start_rad: T,
        /// Slope, rad/s.
        rate_rad_s: T,
        /// Ramp start, s.
        start_s: T,
        /// Ramp end, s.
        end_s: T,
    },
}

impl<T: RealField + Copy> Profile<T> {
    /// A single step at `at_s` (s ≥ 0).
    pub fn step(before_rad: T, after_rad: T, at_s: T) -> Result<Self, ConfigError> {
        angle(before_rad, "before_rad")?;
        angle(after_rad, "after_rad")?;
        time(at_s, "at_s")?;
        Ok(Self::Step {
            before_rad,
            after_rad,
            at_s,
        })
    }

    /// Arbitrary levels, each held `dwell_s` (> 0), at most [`MAX_LEVELS`].
    pub fn levels(levels: &[T], dwell_s: T) -> Result<Self, ConfigError> {
        check::positive(dwell_s, "dwell_s")?;
        time(dwell_s, "dwell_s")?;
        if levels.is_empty() {
            return Err(ConfigError::OutOfRange {
                field: "levels",
                expected: "at least one level",
            });
        }
        let mut v = Vec::new();
        for &l in levels {
            angle(l, "levels")?;
            v.push(l).map_err(|_| ConfigError::TooMany {
                field: "levels",
                capacity: MAX_LEVELS,
            })?;
        }
        Ok(Self::Levels { levels: v, dwell_s })
    }

    /// Incremental then decremental staircase: start, start+step, …,
    /// start+n·step, …, back to start; each level held `dwell_s`.
    pub fn staircase(
        start_rad: T,
        step_rad: T,
        steps: usize,
        dwell_s: T,
    ) -> Result<Self, ConfigError> {
        angle(start_rad, "start_rad")?;
        angle(step_rad, "step_rad")?;
        if steps > (MAX_LEVELS - 1) / 2 {
            return Err(ConfigError::TooMany {
                field: "steps",
                capacity: (MAX_LEVELS - 1) / 2,
            });
        }
        let mut v: Vec<T, MAX_LEVELS> = Vec::new();
        for i in (0..=steps).chain((0..steps).rev()) {
            let level = start_rad + step_rad * c(i as f64);
            v.push(level).map_err(|_| ConfigError::TooMany {
                field: "steps",
                capacity: (MAX_LEVELS - 1) / 2,
            })?;
        }
        Self::levels(&v, dwell_s)
    }

    /// A sine; angles within ±1000 rad, 0 ≤ `frequency_hz` ≤ 1000.
    pub fn sine(
        offset_rad: T,
        amplitude_rad: T,
        frequency_hz: T,
        phase_rad: T,
    ) -> Result<Self, ConfigError> {
        angle(offset_rad, "offset_rad")?;
        angle(amplitude_rad, "amplitude_rad")?;
        check::within(
            frequency_hz,
            T::zero(),
            c(FREQUENCY_BOUND_HZ),
            false,
            "frequency_hz",
            "0 to 1000 Hz",
        )?;
        angle(phase_rad, "phase_rad")?;
        Ok(Self::Sine {
            offset_rad,
            amplitude_rad,
            frequency_hz,
            phase_rad,
        })
    }

    /// A ramp from `start_s` to `end_s` (0 ≤ start < end).
    pub fn ramp(start_rad: T, rate_rad_s: T, start_s: T, end_s: T) -> Result<Self, ConfigError> {
        angle(start_rad, "start_rad")?;
        let r: T = c(RATE_BOUND_RAD_S);
        check::within(
            rate_rad_s,
            -r,
            r,
            false,
            "rate_rad_s",
            "-1000 to 1000 rad/s",
        )?;
        time(start_s, "start_s")?;
        time(end_s, "end_s")?;
        check::order(start_s, end_s, "start_s", "end_s")?;
        Ok(Self::Ramp {
            start_rad,
            rate_rad_s,
            start_s,
            end_s,
        })
    }

    /// The angle at time `t_s` (s), rad.
    pub fn value_at(&self, t_s: T) -> T {
        match self {
            Self::Step {
                before_rad,
                after_rad,
                at_s,
            } => {
                if t_s < *at_s {
                    *before_rad
                } else {
                    *after_rad
                }
            }
            Self::Levels { levels, dwell_s } => {
                let mut index = 0usize;
                let mut edge = *dwell_s;
                // Count whole dwells passed; bounded by the number of levels.
                while index + 1 < levels.len() && t_s >= edge {
                    index += 1;
                    edge += *dwell_s;
                }
                levels.get(index).copied().unwrap_or_else(T::zero)
            }
            Self::Sine {
                offset_rad,
                amplitude_rad,
                frequency_hz,
                phase_rad,
            } => {
                *offset_rad
                    + *amplitude_rad * (T::two_pi() * *frequency_hz * t_s + *phase_rad).sin()
            }
            Self::Ramp {
                start_rad,
                rate_rad_s,
                start_s,
                end_s,
            } => {
                let t = t_s.max(*start_s).min(*end_s);
                *start_rad + *rate_rad_s * (t - *start_s)
            }
        }
    }

    /// When the profile stops changing, s (`None` for a sine).
    pub fn settles_at_s(&self) -> Option<T> {
        match self {
            Self::Step { at_s, .. } => Some(*at_s),
            Self::Levels { levels, dwell_s } => {
                Some(*dwell_s * c((levels.len().max(1) - 1) as f64))
            }
            Self::Sine { .. } => None,
            Self::Ramp { end_s, .. } => Some(*end_s),
        }
    }
}

/// Samples a [`Profile`] every τ, yielding (r_k, r_{k+1}).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceGenerator<T> {
    profile: Profile<T>,
    period_s: T,
    k: u32,
}

impl<T: RealField + Copy> ReferenceGenerator<T> {
    /// Sampling `profile` every `period_s` (> 0) seconds from t = 0.
    pub fn new(profile: Profile<T>, period_s: T) -> Result<Self, ConfigError> {
        check::positive(period_s, "period_s")?;
        Ok(Self {
            profile,
            period_s,
            k: 0,
        })
    }

    /// Time of the next setpoint, s.
    pub fn time_s(&self) -> T {
        self.period_s * c(f64::from(self.k))
    }

    /// The profile.
    pub fn profile(&self) -> &Profile<T> {
        &self.profile
    }

    /// The preview of sample k without advancing: returns r_k and fills
    /// `ahead[i]` with r_{k+1+i}, rad (the window's length is the caller's:
    /// a `heapless::Vec` or an array on a small target). Pair with
    /// [`crate::JointController::step_preview`], then [`Self::advance`].
    pub fn preview(&self, ahead: &mut [T]) -> T {
        let now = self.time_s();
        let mut t = now;
        for slot in ahead.iter_mut() {
            t += self.period_s;
            *slot = self.profile.value_at(t);
        }
        self.profile.value_at(now)
    }

    /// Moves on to the next sample (what [`Self::next_setpoint`] does after sampling).
    pub fn advance(&mut self) {
        self.k = self.k.saturating_add(1);
    }

    /// The setpoint of sample k, then advances to k + 1.
    pub fn next_setpoint(&mut self) -> Setpoint<T> {
        let mut next = [T::zero()];
        let now_rad = self.preview(&mut next);
        self.advance();
        let [next_rad] = next;
        Setpoint { now_rad, next_rad }
    }
}

impl<T: RealField + Copy> Iterator for ReferenceGenerator<T> {
    type Item = Setpoint<T>;
    fn next(&mut self) -> Option<Setpoint<T>> {
        Some(self.next_setpoint())
    }
}
