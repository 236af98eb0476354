//! The sample in order: checks, the law, the planner, the arbiter, the estimates.

use super::{JointOutput, JointState};
use crate::arbiter::{Decision, Selection, Wire};
use crate::joint_config::JointConfig;
use crate::mode::{FaultReason, Mode};
use crate::reference::Setpoint;
use nalgebra::RealField;

impl<T: RealField + Copy> JointState<T> {
    /// One sample under `cfg`: the reference now and one sample ahead (rad)
    /// and the measured angle (rad, `None` when the sensor gave nothing).
    /// With a preview configured, r_{k+1} is all it sees ahead: use
    /// [`Self::step_preview`] to give it the window.
    pub fn step(
        &mut self,
        cfg: &JointConfig<T>,
        setpoint: Setpoint<T>,
        measured_rad: Option<T>,
    ) -> JointOutput<T> {
        self.step_preview(cfg, setpoint.now_rad, &[setpoint.next_rad], measured_rad)
    }

    /// One sample under `cfg` with a window of the reference ahead: r_k
    /// (`now_rad`) and `ahead[i]` = r_{k+1+i}, rad (an empty window holds
    /// r_k). The law tracks r_k → r_{k+1}; the preview ([`crate::preview`],
    /// when configured) acts when the window holds at least its
    /// `window_samples` and reads that many. Every value read must be finite
    /// and within `angle_limit_rad`, or the reference is invalid (a latched fault).
    pub fn step_preview(
        &mut self,
        cfg: &JointConfig<T>,
        now_rad: T,
        ahead: &[T],
        measured_rad: Option<T>,
    ) -> JointOutput<T> {
        let (decision, u_requested, mode) = match self.decide(cfg, now_rad, ahead, measured_rad) {
            Ok((d, u, preheating)) => {
                let mode = match d.selection {
                    Selection::Idle => Mode::Idle,
                    Selection::Energized(wire) if preheating => Mode::Preheating(wire),
                    Selection::Energized(Wire::Bending) => Mode::Bending,
                    Selection::Energized(Wire::Resetting) => Mode::Resetting,
                    Selection::Waiting(wire) => Mode::Waiting(wire),
                };
                (d, u, mode)
            }
            Err(mode) => (Decision::off(Selection::Idle), T::zero(), mode),
        };
        // The estimators always run, so cooling is tracked through faults too.
        self.advance_estimates(cfg, &decision);
        JointOutput {
            current_b_a: decision.current_b_a,
            current_r_a: decision.current_r_a,
            u_requested_a2: u_requested,
            u_applied_a2: decision.u_applied_a2,
            mode,
            temp_b_c: self.temp_b_c,
            temp_r_c: self.temp_r_c,
            eta_rad: self.law.eta(),
            d_hat_rad: self.law.d_hat(cfg),
        }
    }

    /// The arbiter's decision, the request and whether it pre-heats, or the
    /// mode that keeps both off.
    fn decide(
        &mut self,
        cfg: &JointConfig<T>,
        now_rad: T,
        ahead: &[T],
        measured_rad: Option<T>,
    ) -> Result<(Decision<T>, T, bool), Mode> {
        if let Some(reason) = self.fault {
            return Err(Mode::Fault(reason));
        }
        let (preview, window) = self.checked_reference(cfg, now_rad, ahead)?;
        let next_rad = window.first().copied().unwrap_or(now_rad);
        let theta = self.checked_measurement(cfg, measured_rad)?;
        self.book_latent(cfg, theta);
        let (law_now, law_next) = self.reachable(cfg, now_rad, next_rad);
        let (aim, hold_lead) = self.hold_aim(cfg, preview, theta, law_now, window);
        let (law_now, law_next) = match aim {
            Some(aim) => (aim, aim),
            None => (law_now, law_next),
        };
        let Some(u_law) = self.law.step(cfg, theta, law_now, law_next) else {
            return Err(self.latch(FaultReason::ControlOverflow));
        };
        let ff = self.feed_forward_a2(cfg, now_rad, window);
        let u_requested = u_law + ff;
        let preheat = preview
            .and_then(|pv| self.preheat_wire(cfg, pv, u_law, hold_lead, (theta, now_rad, window)));
        let (request, preheating) = self.request(cfg, preheat, u_requested);
        let decision = self.arbitrate(cfg, request);
        self.track_cooling(cfg, theta, &decision);
        if preheating {
            // Pre-heating stays below the band the law's model moves in: to
            // the law nothing was applied, and it restarts from the error
            // it sees when its own request calls for the new wire.
            self.law.applied(cfg, T::zero(), T::zero());
            self.stall_count = 0;
            return Ok((decision, u_requested, true));
        }
        // The law's share: what reached the wire beyond the feed-forward
        // (a wait or the cap that holds SMA_B back takes the feed-forward first).
        let own = |u: T| u - ff.min(u.max(T::zero()));
        self.law
            .applied(cfg, own(decision.u_applied_a2), own(decision.u_limited_a2));
        self.watch_stall(cfg, &decision, theta, now_rad, next_rad)?;
        Ok((decision, u_requested, false))
    }
}
