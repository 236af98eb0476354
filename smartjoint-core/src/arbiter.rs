//! The antagonistic arbiter: one signed request u (A²) → at most one wire's current.
//!
//! u > 0 heats SMA_B (bending), u < 0 heats SMA_R (resetting) with |u|
//! (thesis §4.4.1). In order, per sample:
//! 1. a non-finite request → idle (both off);
//! 2. limits: |u| ≤ I_max², at most what keeps the wire's estimated
//!    temperature ≤ T_max, and 0 while the antagonist's estimate is above the
//!    interlock threshold (thesis §4.6, 26 °C);
//! 3. gates: |u| ≤ deadband is idle, and selecting a wire other than the
//!    one last used (either wire, at first) needs |u| > switch threshold
//!    (hysteresis: no flip-flopping between wires at saturation, which
//!    co-contracts the joint, and no wire woken by sensor noise);
//! 4. an interlocked wire waits (both off);
//! 5. I = √|u| on the chosen wire, the other wire 0. Never both.

use crate::error::{check, ConfigError};
use crate::thermal::ThermalModel;
use nalgebra::RealField;

/// One of the two antagonistic wires (exhaustive on purpose: an
/// antagonistic joint has exactly two).
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wire {
    /// SMA_B, trained bent: heating it increases the angle.
    Bending,
    /// SMA_R, trained straight: heating it decreases the angle.
    Resetting,
}

impl Wire {
    /// The antagonist.
    pub fn other(self) -> Self {
        match self {
            Self::Bending => Self::Resetting,
            Self::Resetting => Self::Bending,
        }
    }
}

/// Validated limits of the arbiter (see [`crate::ControllerParams`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArbiterLimits<T> {
    /// I_max, A.
    pub max_current_a: T,
    /// Idle band |u| ≤ deadband, A².
    pub deadband_a2: T,
    /// Request needed to select the idle wire, A².
    pub switch_threshold_a2: T,
    /// Interlock threshold on the antagonist's estimate, °C (`None`: off).
    pub interlock_threshold_c: Option<T>,
    /// Cap on the energized wire's estimate, °C (`None`: off).
    pub max_temperature_c: Option<T>,
}

/// What the arbiter did with one request (exhaustive on purpose: idle,
/// energized or waiting is every state one wire pair can be in).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selection {
    /// Both wires off: request in the deadband, below the switch threshold, or not finite.
    Idle,
    /// This wire carries the current.
    Energized(Wire),
    /// This wire was asked for but its antagonist is too hot: both off.
    Waiting(Wire),
}

/// The arbiter's output for one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision<T> {
    /// What was selected.
    pub selection: Selection,
    /// Signed applied input, A² (+ bending, − resetting).
    pub u_applied_a2: T,
    /// Signed request after the hard limits (I_max², T_max cap, interlock
    /// wait) but before the deadband and switch hysteresis, A². Anti-windup
    /// anchors to this: the gates only delay a persistent request, the limits
    /// truly deny it.
    pub u_limited_a2: T,
    /// Current in SMA_B, A.
    pub current_b_a: T,
    /// Current in SMA_R, A.
    pub current_r_a: T,
    /// A hard limit (I_max² or the T_max cap) cut the request: the wire is
    /// pushing as hard as it may. With the wire energized and the angle still,
    /// this is what the stall detector counts.
    pub limited: bool,
}

impl<T: RealField + Copy> Decision<T> {
    /// Both wires off.
    pub fn off(selection: Selection) -> Self {
        Self {
            selection,
            u_applied_a2: T::zero(),
            u_limited_a2: T::zero(),
            current_b_a: T::zero(),
            current_r_a: T::zero(),
            limited: false,
        }
    }
}

/// The arbiter: its limits and which wire it last selected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arbiter<T> {
    limits: ArbiterLimits<T>,
    last: Option<Wire>,
}

impl<T: RealField + Copy> ArbiterLimits<T> {
    /// Checks every limit; the error names the first bad one. Ranges as in
    /// [`crate::ControllerParams::validate`]: 0 < I_max ≤ 20 A, 0 ≤ deadband <
    /// I_max², switch threshold ≥ deadband, temperatures finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check::within(
            self.max_current_a,
            T::zero(),
            crate::c(20.0),
            true,
            "max_current_a",
            "0 < I_max <= 20 A",
        )?;
        check::non_negative(self.deadband_a2, "deadband_a2")?;
        check::non_negative(self.switch_threshold_a2, "switch_threshold_a2")?;
        if self.switch_threshold_a2 < self.deadband_a2 {
            return Err(ConfigError::OutOfRange {
                field: "switch_threshold_a2",
                expected: "at least deadband_a2",
            });
        }
        if self.deadband_a2 >= self.max_current_a * self.max_current_a {
            return Err(ConfigError::OutOfRange {
                field: "deadband_a2",
                expected: "below max_current_a²",
            });
        }
        if let Some(t) = self.interlock_threshold_c {
            check::finite(t, "interlock_threshold_c")?;
        }
        if let Some(t) = self.max_temperature_c {
            check::finite(t, "max_temperature_c")?;
        }
        Ok(())
    }
}

impl<T: RealField + Copy> Arbiter<T> {
    /// An arbiter that has selected no wire yet; the limits are validated.
    pub fn new(limits: ArbiterLimits<T>) -> Result<Self, ConfigError> {
        limits.validate()?;
        Ok(Self::from_valid(limits))
    }

    /// For limits already validated (a [`crate::JointConfig`]'s).
    pub(crate) fn from_valid(limits: ArbiterLimits<T>) -> Self {
        Self { limits, last: None }
    }

    /// The limits.
    pub fn limits(&self) -> &ArbiterLimits<T> {
        &self.limits
    }

    /// Forgets the last selected wire.
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// Turns the request `u_a2` into currents, given both estimated
    /// temperatures (°C) at the start of the sample.
    pub fn decide(
        &mut self,
        u_a2: T,
        temp_b_c: T,
        temp_r_c: T,
        thermal: &ThermalModel<T>,
    ) -> Decision<T> {
        self.decide_per_wire(u_a2, temp_b_c, temp_r_c, [thermal, thermal])
    }

    /// [`Self::decide`] with each wire's own thermal model (SMA_B, SMA_R),
    /// e.g. with its measured resistance ([`ThermalModel::with_resistance`]).
    pub fn decide_per_wire(
        &mut self,
        u_a2: T,
        temp_b_c: T,
        temp_r_c: T,
        [thermal_b, thermal_r]: [&ThermalModel<T>; 2],
    ) -> Decision<T> {
        self.decide_with_cap(u_a2, temp_b_c, temp_r_c, |wire, t_max| {
            let (own_c, thermal) = match wire {
                Wire::Bending => (temp_b_c, thermal_b),
                Wire::Resetting => (temp_r_c, thermal_r),
            };
            thermal.max_current_sq_a2(own_c, t_max)
        })
    }

    /// [`Self::decide`] with the T_max cap given by `cap(wire, T_max)`: the
    /// largest I² (A²) that keeps that wire at or below T_max (°C), e.g. on
    /// an upper bound of its temperature ([`crate::ThermalBound`]).
    #[inline]
    pub fn decide_with_cap(
        &mut self,
        u_a2: T,
        temp_b_c: T,
        temp_r_c: T,
        cap: impl Fn(Wire, T) -> T,
    ) -> Decision<T> {
        self.limits
            .decide_with_cap(&mut self.last, u_a2, temp_b_c, temp_r_c, cap)
    }
}

impl<T: RealField + Copy> ArbiterLimits<T> {
    /// The arbiter's decision on the request `u_a2` (A²) with these limits,
    /// given both estimated temperatures (°C), the wire selected last
    /// (updated) and the T_max cap `cap(wire, T_max)` in A²
    /// ([`Arbiter::decide_with_cap`]): for a state that keeps `last` itself.
    #[inline]
    pub fn decide_with_cap(
        &self,
        last: &mut Option<Wire>,
        u_a2: T,
        temp_b_c: T,
        temp_r_c: T,
        cap: impl Fn(Wire, T) -> T,
    ) -> Decision<T> {
        if !u_a2.is_finite() {
            return Decision::off(Selection::Idle);
        }
        let lim = self;
        let magnitude = u_a2.abs();
        let wire = if u_a2 >= T::zero() {
            Wire::Bending
        } else {
            Wire::Resetting
        };
        let antagonist_c = match wire {
            Wire::Bending => temp_r_c,
            Wire::Resetting => temp_b_c,
        };
        let max_u = lim.max_current_a * lim.max_current_a;
        // A NaN estimate fails this test, so it also waits: off when in doubt.
        let antagonist_cool = match lim.interlock_threshold_c {
            Some(threshold) => antagonist_c <= threshold,
            None => true,
        };
        let mut limited = if antagonist_cool {
            magnitude.min(max_u)
        } else {
            T::zero()
        };
        if let Some(t_max) = lim.max_temperature_c {
            // A NaN cap (never from finite estimates) denies the current.
            let cap_a2 = cap(wire, t_max);
            limited = if cap_a2 >= T::zero() {
                limited.min(cap_a2)
            } else {
                T::zero()
            };
        }
        let signed = |v: T| if wire == Wire::Bending { v } else { -v };
        let gated = Decision {
            u_limited_a2: signed(limited),
            limited: magnitude > limited,
            ..Decision::off(Selection::Idle)
        };
        if magnitude <= lim.deadband_a2 {
            return gated;
        }
        // Any wire that is not the one last used is "idle" (both are at first).
        if *last != Some(wire) && magnitude <= lim.switch_threshold_a2 {
            return gated;
        }
        *last = Some(wire);
        if !antagonist_cool {
            return Decision {
                selection: Selection::Waiting(wire),
                ..gated
            };
        }
        let current = limited.sqrt().min(lim.max_current_a);
        let (current_b_a, current_r_a) = match wire {
            Wire::Bending => (current, T::zero()),
            Wire::Resetting => (T::zero(), current),
        };
        Decision {
            selection: Selection::Energized(wire),
            u_applied_a2: signed(limited),
            current_b_a,
            current_r_a,
            ..gated
        }
    }
}
