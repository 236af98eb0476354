//! The wrong-direction check: a joint that moves persistently *away* from
//! the reference while the wire that should close the error is heated.
//!
//! A flipped or wrong joint axis, swapped wires or a coil on another joint
//! all look alike to the controller: the error grows, so it heats the same
//! wire harder, up to its T_max cap, for the rest of the run. A real joint
//! does not move against the wire that pulls it: SMA_B heated moves θ up or
//! not at all (below A_s, against a stop). So heating stretch by stretch,
//! counted from the angle where the stretch began, motion of more than
//! `away_rad` against the heated wire's pull, with that wire the one that
//! closes the error (pre-heating for a coming reversal is not counted), for
//! `samples` readings in a row, is a fault. So is a joint that does not
//! respond at all: a wire that has never yet moved the joint `still_rad` its
//! way and has now been given `still_heat_a2s` of I²·t in one heating
//! (several times what brings a cold wire through its transformation), with
//! the error toward it over `far_rad` (an axis orthogonal to the bend, a wire
//! not connected). That heat counts only once the antagonist has been off
//! `antagonist_cooling_s`: a wire still hot from its own heating holds the
//! joint (austenite is the stiffer phase) until it has cooled back. Once a wire has moved the joint, its standing still is the
//! controller's business (the end of the stroke, the T_max cap, a stall). A missing reading neither counts nor resets.
//!
//! The check is separate from [`crate::JointController`] (the bench loop runs
//! one per joint beside it): it adds nothing to a simulated run's figures.
//!
//! ```
//! use smartjoint_core::direction::{DirectionCheck, DirectionFault, DirectionParams};
//!
//! let mut check = DirectionCheck::new(DirectionParams::<f64>::default(), 0.05)?;
//! // Reference 10°, SMA_B heated at 1 A, the reading falls: a flipped axis.
//! let wrong = (0..20).any(|k| {
//!     let theta = -0.01 * k as f64;
//!     check.update(0.1745, Some(theta), 1.0, 0.0)
//! });
//! assert!(wrong);
//! assert_eq!(check.fault(), Some(DirectionFault::Away { sma_b: true }));
//! # Ok::<(), smartjoint_core::ConfigError>(())
//! ```

use crate::error::ConfigError;
use nalgebra::RealField;

/// When motion against (or no motion with) the heated wire is a fault.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionParams<T> {
    /// Motion against the heated wire's pull within `away_window_s` that is
    /// implausible, rad (default 2° = 0.0349 rad: the readings are
    /// low-passed over about four samples, and 2° is about five times the
    /// filtered noise of an EMT bend whose coils carry 0.4° each; no trip in
    /// 24 plants drawn at spread 0.3 per scenario).
    pub away_rad: T,
    /// Readings in a row that must show it (default 3: an outlier is no fault).
    pub samples: u8,
    /// The window the motion against the pull is counted over, s (default 1:
    /// a wrong setup moves the joint away at several °/s once the wire
    /// transforms; a holding current lets it creep back at under 1°/s).
    pub away_window_s: T,
    /// Error toward the heated wire above which a still joint counts, rad
    /// (default 3° = 0.0524 rad).
    pub far_rad: T,
    /// Motion in the heated wire's direction below which the joint counts as
    /// still, rad (default 1° = 0.0175 rad).
    pub still_rad: T,
    /// I²·t given to a still wire that is a fault, A²·s (default 6: 5 s at
    /// 1.1 A; thesis Table 1's cold wire moves the joint after about 1.5 A²·s,
    /// and a plant drawn at spread 0.3 (a colder room, later A_s, more c_p
    /// and h) with the CPX200's coarse readback needed between 4 and 4.5 (4
    /// tripped SMA_R on one sine-0.08 draw of the 24 per scenario checked;
    /// 6 leaves a third more).
    pub still_heat_a2s: T,
    /// How long the antagonist must have been off before a still wire's heat
    /// counts, s (default 3: about one thermal time constant of thesis
    /// Table 1's wire, 3.5 s). Heated right after its antagonist, a wire
    /// cannot move the joint until the antagonist has cooled out of
    /// austenite: a slowly cooling plant drawn at spread 0.3 held the joint
    /// 3.4 s while SMA_R took over 4 A²·s (sine-0.08). A wire whose antagonist
    /// has not been heated at all counts at once, so a wrong setup found on
    /// the first heating is found as soon as before. 0 counts at once always.
    pub antagonist_cooling_s: T,
}

impl<T: RealField + Copy> Default for DirectionParams<T> {
    fn default() -> Self {
        Self {
            away_rad: nalgebra::convert(2.0f64.to_radians()),
            samples: 3,
            away_window_s: nalgebra::convert(1.0),
            far_rad: nalgebra::convert(3.0f64.to_radians()),
            still_rad: nalgebra::convert(1.0f64.to_radians()),
            still_heat_a2s: nalgebra::convert(4.0),
            antagonist_cooling_s: nalgebra::convert(3.0),
        }
    }
}

/// What the check found (`sma_b`: the wire heated, SMA_B or SMA_R).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DirectionFault {
    /// The joint moved against the heated wire's pull.
    Away {
        /// SMA_B (true) or SMA_R (false) was heated.
        sma_b: bool,
    },
    /// The joint did not move while the wire was heated far from the reference.
    NoResponse {
        /// SMA_B (true) or SMA_R (false) was heated.
        sma_b: bool,
    },
}

/// Readings a stretch's filter takes before the stretch counts.
const SETTLE: u8 = 4;

/// One joint's check (small and `Copy`; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionCheck<T> {
    params: DirectionParams<T>,
    /// +1 while SMA_B is heated, −1 while SMA_R is, 0 while neither.
    heating: i8,
    /// The readings low-passed (sensor noise is not motion), rad.
    filtered_rad: T,
    /// Readings of the present heating stretch.
    readings: u8,
    /// The filtered angle once the stretch's filter has settled, rad.
    start_rad: Option<T>,
    /// The reading motion against the pull is counted from, rad.
    anchor_rad: T,
    /// Time since the anchor was taken, s.
    anchor_age_s: T,
    /// The farthest motion in the wire's direction since the start, rad.
    best_rad: T,
    /// Readings in a row against the heated wire.
    away_count: u8,
    /// I²·t given since the stretch began, while still, A²·s.
    heat_a2s: T,
    /// The sample period, s.
    period_s: T,
    /// Whether SMA_B, SMA_R has ever moved the joint `still_rad` its way.
    responded: [bool; 2],
    /// Time since SMA_B, SMA_R last carried current, s (`None`: never has).
    off_s: [Option<T>; 2],
    /// Latched.
    fault: Option<DirectionFault>,
}

impl<T: RealField + Copy> DirectionCheck<T> {
    /// A check for a loop of sample period `period_s` (s). Checks the
    /// parameters (finite and positive, `samples` ≥ 1); the error names the field.
    pub fn new(params: DirectionParams<T>, period_s: T) -> Result<Self, ConfigError> {
        for (v, name) in [
            (params.away_rad, "away_rad"),
            (params.far_rad, "far_rad"),
            (params.still_rad, "still_rad"),
            (params.still_heat_a2s, "still_heat_a2s"),
            (params.away_window_s, "away_window_s"),
            (period_s, "period_s"),
        ] {
            if !v.is_finite() {
                return Err(ConfigError::NonFinite(name));
            }
            if v <= T::zero() {
                return Err(ConfigError::NotPositive(name));
            }
        }
        if params.samples == 0 {
            return Err(ConfigError::NotPositive("samples"));
        }
        if !params.antagonist_cooling_s.is_finite() {
            return Err(ConfigError::NonFinite("antagonist_cooling_s"));
        }
        if params.antagonist_cooling_s < T::zero() {
            return Err(ConfigError::OutOfRange {
                field: "antagonist_cooling_s",
                expected: ">= 0 s",
            });
        }
        Ok(Self {
            params,
            heating: 0,
            filtered_rad: T::zero(),
            readings: 0,
            start_rad: None,
            anchor_rad: T::zero(),
            anchor_age_s: T::zero(),
            best_rad: T::zero(),
            away_count: 0,
            heat_a2s: T::zero(),
            period_s,
            responded: [false; 2],
            off_s: [None; 2],
            fault: None,
        })
    }

    /// One sample: the reference r_k (rad), the angle measured at it (rad,
    /// `None` when missing) and the currents the sample applied (A). Returns
    /// whether the check has tripped (it stays tripped until [`Self::reset`]).
    /// Non-finite inputs count as no reading.
    pub fn update(
        &mut self,
        reference_rad: T,
        measured_rad: Option<T>,
        current_b_a: T,
        current_r_a: T,
    ) -> bool {
        if self.fault.is_some() {
            return true;
        }
        // The currents are known with or without a reading.
        for (off, current) in self.off_s.iter_mut().zip([current_b_a, current_r_a]) {
            *off = if current > T::zero() {
                Some(T::zero())
            } else {
                off.map(|t| t + self.period_s)
            };
        }
        // A sample without a reading neither counts nor resets (the
        // controller holds its outputs off for it).
        let theta = match measured_rad {
            Some(t) if t.is_finite() && reference_rad.is_finite() => t,
            _ => return false,
        };
        let heating = if current_b_a > T::zero() {
            1
        } else if current_r_a > T::zero() {
            -1
        } else {
            0
        };
        if heating != self.heating {
            self.heating = heating;
            self.start_rad = None;
            self.readings = 0;
            self.best_rad = T::zero();
            self.away_count = 0;
            self.heat_a2s = T::zero();
        }
        if heating == 0 {
            return false;
        }
        // A first-order low-pass (α = 1/4: about four readings) started at
        // the stretch's first reading; the stretch counts once it has settled.
        if self.readings == 0 {
            self.filtered_rad = theta;
        } else {
            self.filtered_rad += (theta - self.filtered_rad) * nalgebra::convert::<f64, T>(0.25);
        }
        self.readings = self.readings.saturating_add(1);
        let theta = self.filtered_rad;
        if self.readings == SETTLE {
            self.start_rad = Some(theta);
            self.anchor_rad = theta;
            self.anchor_age_s = T::zero();
        }
        let Some(start) = self.start_rad else {
            return false;
        };
        let sma_b = heating > 0;
        let current = if sma_b { current_b_a } else { current_r_a };
        let pull: T = if sma_b { T::one() } else { -T::one() };
        let moved = pull * (theta - start);
        self.best_rad = self.best_rad.max(moved);
        let wire = usize::from(!sma_b);
        let responded = self.best_rad >= self.params.still_rad;
        if let Some(r) = self.responded.get_mut(wire) {
            *r |= responded;
        }
        let ever_responded = self.responded.get(wire).copied().unwrap_or(true);
        let toward_reference = pull * (reference_rad - theta);
        let p = &self.params;
        self.anchor_age_s += self.period_s;
        if self.anchor_age_s >= p.away_window_s && self.away_count == 0 {
            self.anchor_rad = theta;
            self.anchor_age_s = T::zero();
        }
        let away = pull * (self.anchor_rad - theta);
        if away > p.away_rad && toward_reference > T::zero() {
            self.away_count = self.away_count.saturating_add(1);
        } else {
            self.away_count = 0;
        }
        let antagonist_cool = self
            .off_s
            .get(1 - wire)
            .copied()
            .flatten()
            .is_none_or(|t| t >= p.antagonist_cooling_s);
        if !ever_responded && antagonist_cool && current.is_finite() {
            self.heat_a2s += current * current * self.period_s;
        }
        if self.away_count >= p.samples {
            self.fault = Some(DirectionFault::Away { sma_b });
        } else if !ever_responded
            && self.heat_a2s >= p.still_heat_a2s
            && toward_reference > p.far_rad
        {
            self.fault = Some(DirectionFault::NoResponse { sma_b });
        }
        self.fault.is_some()
    }

    /// What it found, if it has tripped.
    pub fn fault(&self) -> Option<DirectionFault> {
        self.fault
    }

    /// Forgets everything (after the setup was fixed).
    pub fn reset(&mut self) {
        if let Ok(fresh) = Self::new(self.params, self.period_s) {
            *self = fresh;
        }
    }
}
