//! Reference preview: the wire a coming reversal will need, heated ahead of it.
//!
//! An SMA wire answers a request only once it is inside its transformation
//! band, so a controller that switches wires when the error changes sign
//! loses the heating time at every reversal (and, with the interlock, the
//! time the active wire takes to cool to the threshold as well). Given
//! r_{k+1…k+P}, the controller looks ahead by the time the coming wire
//! needs — [`PreviewParams::lead_samples`]: cooling the active wire to the
//! interlock threshold, then heating the coming one to A_f at I_max, both on
//! the controller's own thermal model — and compares the reference there
//! with the angle and with r_k. When that calls for the other wire, the active wire is
//! switched off (pre-cooling) and the other one is heated to `preheat_c` on
//! its estimate (pre-heating), or waits for the interlock — a wait the joint
//! is held through, so it starts at the sample where holding errs least over
//! it ([`PreviewParams::worth_waiting`]), not centred on the reversal. The law resumes
//! when its own error asks for the new wire. Without a resetting wire
//! (`resetting_wire: false`) nothing holds the joint while SMA_B pre-heats
//! and nothing could undo a bend, so SMA_B is pre-heated only to A_s. No
//! plant knowledge is used: the window, the angle and the controller's own
//! estimates.

use crate::arbiter::Wire;
use crate::error::{check, ConfigError};
use crate::thermal::ThermalModel;
use crate::wire::WireParams;
use nalgebra::RealField;

/// Most samples of preview a controller looks at (20 s at τ = 50 ms).
pub const MAX_PREVIEW_SAMPLES: u32 = 400;

/// Settings of the reference preview (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: RealField + Copy + serde::Deserialize<'de>"
    ))
)]
pub struct PreviewParams<T> {
    /// The window the controller reads, samples (1 to
    /// [`MAX_PREVIEW_SAMPLES`]), and so the longest look-ahead. A caller
    /// that gives fewer values than this (e.g. [`crate::JointController::step`]
    /// with r_{k+1} alone) runs without the preview: no guess beyond what it gave.
    pub window_samples: u32,
    /// The reference ahead must leave the angle by more than this to call
    /// for the other wire, rad.
    pub reversal_band_rad: T,
    /// Estimated temperature the coming wire is pre-heated to, °C (at or
    /// below the cap); `None` (`"off"` in a file): switch early at full
    /// current instead.
    #[cfg_attr(feature = "serde", serde(with = "crate::off_or_value"))]
    pub preheat_c: Option<T>,
    /// With the interlock, this many samples before a scheduled wait the law
    /// aims at the mean of the reference over the wait (the level that errs
    /// least while the joint is held), samples; 0 is off. Default 40 (2 s).
    #[cfg_attr(feature = "serde", serde(default = "crate::preview::aim_default"))]
    pub aim_samples: u32,
    /// With the interlock, time each wait by least squares: the active wire
    /// stops only once holding the angle over the coming wait errs no more
    /// than tracking one sample longer and holding from there
    /// ([`PreviewParams::worth_waiting`]). Off: the wait is centred on the
    /// reversal. Default on.
    #[cfg_attr(feature = "serde", serde(default = "crate::yes"))]
    pub least_squares_waits: bool,
}

/// serde's default for `aim_samples`.
#[cfg(feature = "serde")]
pub(crate) fn aim_default() -> u32 {
    40
}

impl<T: RealField + Copy> PreviewParams<T> {
    /// Defaults for a wire sampled every `sample_period_s`: a 15 s window
    /// (at most [`MAX_PREVIEW_SAMPLES`]; a cold wire needs ≈ 2 s to cross
    /// its band, the interlock adds up to ≈ 8.6 s for a wire at 90 °C to
    /// cool to 26 °C, and the aim looks 2 s further), a 0.01 rad band (about
    /// one 0.6° encoder step), aiming 40 samples (2 s) ahead of each
    /// interlock wait, and pre-heating to the linearization temperature
    /// T_o = (A_s + A_f)/2, where the model's angle is still half its stroke
    /// away and the real joint, held by the cold antagonist's martensite,
    /// has not started to move.
    pub fn for_wire(wire: &WireParams<T>, sample_period_s: T) -> Self {
        let window = (crate::c::<T>(15.0) / sample_period_s).ceil();
        let window = nalgebra::try_convert::<T, f64>(window)
            .filter(|w| w.is_finite() && *w >= 1.0)
            .map_or(MAX_PREVIEW_SAMPLES, |w| (w as u32).min(MAX_PREVIEW_SAMPLES));
        Self {
            window_samples: window,
            reversal_band_rad: crate::c(0.01),
            preheat_c: Some((wire.austenite_start_c + wire.austenite_finish_c) / crate::c(2.0)),
            aim_samples: 40,
            least_squares_waits: true,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.window_samples == 0 || self.window_samples > MAX_PREVIEW_SAMPLES {
            return Err(ConfigError::OutOfRange {
                field: "preview.window_samples",
                expected: "1 to 400 samples",
            });
        }
        check::non_negative(self.reversal_band_rad, "preview.reversal_band_rad")?;
        if self.aim_samples >= self.window_samples {
            return Err(ConfigError::OutOfRange {
                field: "preview.aim_samples",
                expected: "below window_samples",
            });
        }
        if let Some(t) = self.preheat_c {
            check::finite(t, "preview.preheat_c")?;
        }
        Ok(())
    }

    /// The look-ahead a reversal needs, samples (1 to `window_samples`):
    /// the active wire (estimate `active_c`) cooling to the interlock
    /// threshold when there is one, then the coming wire (estimate
    /// `coming_c`) heating to `finish_c` at `max_current_a`, on `thermal`.
    pub fn lead_samples(
        &self,
        thermal: &ThermalModel<T>,
        max_current_a: T,
        active_c: T,
        coming_c: T,
        interlock_c: Option<T>,
        finish_c: T,
    ) -> u32 {
        let ambient = thermal.ambient_c;
        // Samples of e^{−τ/τ_th} to shrink `from` to `to` (both above 0).
        let per_sample = thermal.e_folds_per_sample;
        let samples = |from: T, to: T| {
            if from > to && to > T::zero() {
                (from / to).ln() / per_sample
            } else {
                T::zero()
            }
        };
        let cool = match interlock_c {
            Some(threshold) => samples(active_c - ambient, threshold - ambient),
            None => T::zero(),
        };
        // Steady state at I_max, then the time to climb to `finish_c`.
        let steady = ambient
            + max_current_a * max_current_a * thermal.rise_c_per_a2 / (T::one() - thermal.decay);
        let heat = samples(steady - coming_c, steady - finish_c);
        let lead = (cool + heat).ceil().max(T::one());
        let window = T::from_subset(&f64::from(self.window_samples));
        if lead.is_finite() && lead < window {
            nalgebra::try_convert::<T, f64>(lead).map_or(self.window_samples, |v| v as u32)
        } else {
            self.window_samples
        }
    }

    /// The wire the reference `lead` samples ahead calls for, if it differs
    /// from `current` (the wire the law's own request selects, `None` when
    /// idle): the reference there must leave both the angle and r_k
    /// (`now_rad`) by more than the band in that wire's direction, so a held
    /// reference never pre-heats. `ahead[i]` is r_{k+1+i}; a window shorter
    /// than the lead gives `None` (no preview this sample). With `interlock`
    /// (the switch starts a wait: the joint is held) and
    /// `least_squares_waits`, an energized wire is stopped only when
    /// [`Self::worth_waiting`].
    pub fn coming_wire(
        &self,
        theta_rad: T,
        now_rad: T,
        ahead: &[T],
        lead: u32,
        current: Option<Wire>,
        interlock: bool,
    ) -> Option<Wire> {
        let r = *ahead.get((lead as usize).checked_sub(1)?)?;
        let band = self.reversal_band_rad;
        let wanted = if r - theta_rad > band && r - now_rad > band {
            Wire::Bending
        } else if r - theta_rad < -band && r - now_rad < -band {
            Wire::Resetting
        } else {
            return None;
        };
        if current == Some(wanted) {
            return None;
        }
        if interlock && self.least_squares_waits && current.is_some() {
            self.worth_waiting(theta_rad, ahead, lead).then_some(wanted)
        } else {
            Some(wanted)
        }
    }

    /// Whether to start a wait of `lead` samples now rather than one sample
    /// later: Σ (r_{k+i} − θ)² over i = 1…L (hold at the angle reached) is at
    /// most Σ (r_{k+1+i} − r_{k+1})² over i = 1…L (track one more sample,
    /// then hold). On a peak this stops later than a wait centred on it —
    /// the held level nearer the mean of what it holds through (for a
    /// parabola, 3/8 of the wait before the top instead of 1/2); before a
    /// step (a held reference) it stops as early as the centred rule. `ahead`
    /// as in [`Self::coming_wire`]; false when it is shorter than L + 1.
    pub fn worth_waiting(&self, theta_rad: T, ahead: &[T], lead: u32) -> bool {
        let l = lead as usize;
        let (Some(now), Some(later), Some(&next)) =
            (ahead.get(..l), ahead.get(1..=l), ahead.first())
        else {
            return false;
        };
        let held = |level: T, window: &[T]| {
            window
                .iter()
                .fold(T::zero(), |sum, &r| sum + (r - level) * (r - level))
        };
        held(theta_rad, now) <= held(next, later)
    }

    /// With the interlock: when a wait for `active`'s antagonist will begin
    /// within `aim_samples` (the reference `lead + aim_samples` ahead calls
    /// for the other wire), the level to aim at until then — the mean of
    /// the reference over the wait (from `aim_samples` to `lead + aim_samples`
    /// ahead), if it lies beyond r_k in `active`'s direction. `None`
    /// otherwise (and when the window is too short).
    pub fn hold_aim(
        &self,
        theta_rad: T,
        now_rad: T,
        ahead: &[T],
        lead: u32,
        active: Wire,
    ) -> Option<T> {
        let m = self.aim_samples as usize;
        let end = lead as usize + m;
        if m == 0 || lead < 2 || end > ahead.len() {
            return None;
        }
        let r = *ahead.get(end - 1)?;
        let band = self.reversal_band_rad;
        let wait_soon = match active {
            Wire::Bending => r < theta_rad - band,
            Wire::Resetting => r > theta_rad + band,
        };
        if !wait_soon {
            return None;
        }
        let wait = ahead.get(m..end)?;
        let n = T::from_subset(&(wait.len() as f64));
        let mean = wait.iter().fold(T::zero(), |a, &v| a + v) / n;
        let beyond = match active {
            Wire::Bending => mean > now_rad,
            Wire::Resetting => mean < now_rad,
        };
        beyond.then_some(mean)
    }
}
