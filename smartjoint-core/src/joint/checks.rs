//! The checks and faults of a sample: the reference and the measurement
//! (NaN, ±∞, out of range, missing samples), the stall watch, and the
//! direction given up on when the reference is out of reach.

use super::JointState;
use crate::arbiter::{Decision, Selection, Wire};
use crate::joint_config::JointConfig;
use crate::mode::{FaultReason, Mode};
use crate::preview::PreviewParams;
use nalgebra::RealField;

impl<T: RealField + Copy> JointState<T> {
    /// The preview (when the whole window it was configured for was given)
    /// and the part of `ahead` read, or the latched invalid-reference fault.
    pub(super) fn checked_reference<'a>(
        &mut self,
        cfg: &JointConfig<T>,
        now_rad: T,
        ahead: &'a [T],
    ) -> Result<(Option<PreviewParams<T>>, &'a [T]), Mode> {
        let p = &cfg.params;
        let limit = p.angle_limit_rad;
        let in_range = |v: T| v.is_finite() && v.abs() <= limit;
        // The preview runs only on the whole window it was configured for.
        let preview = p
            .preview
            .filter(|pv| ahead.len() >= pv.window_samples as usize);
        let read = preview.map_or(ahead.len().min(1), |pv| pv.window_samples as usize);
        let window = ahead.get(..read).unwrap_or(&[]);
        // Branch-free over the window (NaN and ±∞ fail `abs() <= limit`).
        let window_ok = window.iter().fold(true, |ok, &v| ok & (v.abs() <= limit));
        if !(in_range(now_rad) && window_ok) {
            return Err(self.latch(FaultReason::InvalidReference));
        }
        Ok((preview, window))
    }

    /// The measured angle, rad, or the mode of a missing sample (the
    /// sensor-timeout fault after too many) or of a latched measurement fault.
    pub(super) fn checked_measurement(
        &mut self,
        cfg: &JointConfig<T>,
        measured_rad: Option<T>,
    ) -> Result<T, Mode> {
        let p = &cfg.params;
        let limit = p.angle_limit_rad;
        let Some(theta) = measured_rad else {
            self.missing = self.missing.saturating_add(1);
            self.stall_count = 0;
            self.law.hold();
            if self.missing > p.max_missing_samples {
                return Err(self.latch(FaultReason::SensorTimeout));
            }
            return Err(Mode::MissingSample);
        };
        if !theta.is_finite() {
            return Err(self.latch(FaultReason::NonFiniteMeasurement));
        }
        if theta.abs() > limit {
            return Err(self.latch(FaultReason::MeasurementOutOfRange));
        }
        self.missing = 0;
        Ok(theta)
    }

    /// The stall count, giving up an unreachable reference, and the stall
    /// fault (latched), after `decision` at the angle `theta` (rad).
    pub(super) fn watch_stall(
        &mut self,
        cfg: &JointConfig<T>,
        decision: &Decision<T>,
        theta: T,
        now_rad: T,
        next_rad: T,
    ) -> Result<(), Mode> {
        let p = &cfg.params;
        // Stall: samples at a hard limit while energized with the angle in the
        // band. A sample energized below the limit holds the count (the
        // observer re-settles for a few samples when the T_max cap engages);
        // switching off or moving out of the band restarts it.
        let energized = matches!(decision.selection, Selection::Energized(_));
        if !energized {
            self.stall_count = 0;
        } else if self.stall_count == 0 || (theta - self.stall_anchor_rad).abs() > p.stall_angle_rad
        {
            self.stall_anchor_rad = theta;
            self.stall_count = u32::from(decision.limited);
        } else if decision.limited {
            self.stall_count += 1;
        }
        // A moving reference the joint cannot follow, or a held one just past
        // the end of the stroke: give that direction up (before the stall
        // fault, which stays for obstacles).
        // Only at the T_max cap: at I_max from cold the angle also waits
        // (the heating dead time) without the reference being out of reach.
        if let (Some(n), Selection::Energized(wire), Some(t_max)) = (
            cfg.unreachable_samples,
            decision.selection,
            p.max_temperature_c,
        ) {
            let own_c = self.capped_temp_c(wire);
            // Held references: only the end of the stroke, a shortfall within
            // the margin; farther is an obstacle (the stall fault below).
            let moving = next_rad != now_rad;
            let near = (now_rad - theta).abs() <= p.unreachable_margin_rad;
            if own_c >= t_max - T::one() && self.stall_count >= n && (moving || near) {
                self.unreachable = Some((wire, theta));
                self.stall_count = 0;
            }
        }
        if cfg.params.stall_detection && self.stall_count >= cfg.stall_samples {
            return Err(self.latch(FaultReason::Stall));
        }
        Ok(())
    }

    /// The reference the law tracks: within `reachable_range_rad`, and
    /// clamped at the angle reached in a direction given up on (cleared once
    /// the reference is back within reach).
    pub(super) fn reachable(&mut self, cfg: &JointConfig<T>, now_rad: T, next_rad: T) -> (T, T) {
        let (mut now, mut next) = match cfg.params.reachable_range_rad {
            Some([lo, hi]) => (now_rad.max(lo).min(hi), next_rad.max(lo).min(hi)),
            None => (now_rad, next_rad),
        };
        match self.unreachable {
            Some((Wire::Bending, reached)) if now < reached => self.unreachable = None,
            Some((Wire::Resetting, reached)) if now > reached => self.unreachable = None,
            Some((Wire::Bending, reached)) => (now, next) = (reached, next.min(reached)),
            Some((Wire::Resetting, reached)) => (now, next) = (reached, next.max(reached)),
            None => {}
        }
        (now, next)
    }

    /// Latches `reason` and returns its mode.
    pub(super) fn latch(&mut self, reason: FaultReason) -> Mode {
        self.fault = Some(reason);
        Mode::Fault(reason)
    }
}
