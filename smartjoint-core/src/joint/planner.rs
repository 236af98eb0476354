//! The planner: the preview's pre-heating ahead of the law and its aim
//! before a scheduled wait ([`crate::preview`]), and the feed-forward I² for SMA_B.

use super::JointState;
use crate::arbiter::Wire;
use crate::joint_config::JointConfig;
use crate::preview::PreviewParams;
use nalgebra::RealField;

impl<T: RealField + Copy> JointState<T> {
    /// The wire the preview calls for ahead of the law (and its pre-heat
    /// target, °C), given the law's request `u_law` (A²), the look-ahead
    /// the aim computed, if any, and the angle, the reference and its window (rad).
    pub(super) fn preheat_wire(
        &self,
        cfg: &JointConfig<T>,
        pv: PreviewParams<T>,
        u_law: T,
        hold_lead: Option<(T, T, u32)>,
        (theta, now_rad, window): (T, T, &[T]),
    ) -> Option<(Wire, Option<T>)> {
        let p = &cfg.params;
        let current = if u_law.abs() <= p.deadband_a2 {
            None
        } else if u_law > T::zero() {
            Some(Wire::Bending)
        } else {
            Some(Wire::Resetting)
        };
        // The wire that would come: the other one than the law's (either when idle).
        let (active_c, coming_c) = match current {
            Some(Wire::Resetting) => (self.temp_r_c, self.temp_b_c),
            Some(Wire::Bending) => (self.temp_b_c, self.temp_r_c),
            None => (
                self.temp_b_c.max(self.temp_r_c),
                self.temp_b_c.min(self.temp_r_c),
            ),
        };
        // The aim's look-ahead when it was for the same two wires (two logarithms saved).
        let lead = match hold_lead {
            Some((hot_c, cold_c, lead)) if hot_c == active_c && cold_c == coming_c => lead,
            _ => pv.lead_samples(
                &cfg.thermal,
                p.max_current_a,
                active_c,
                coming_c,
                p.interlock_threshold_c,
                cfg.wire.austenite_finish_c,
            ),
        };
        let wire = pv.coming_wire(
            theta,
            now_rad,
            window,
            lead,
            current,
            p.interlock_threshold_c.is_some(),
        )?;
        Some((wire, pv.preheat_c))
    }

    /// The request for the arbiter (A²) and whether it is a pre-heat: the
    /// pre-heat's when there is one that adds heat beyond the deadband, else
    /// `u_requested`.
    pub(super) fn request(
        &self,
        cfg: &JointConfig<T>,
        preheat: Option<(Wire, Option<T>)>,
        u_requested: T,
    ) -> (T, bool) {
        let p = &cfg.params;
        let wired = p.resetting_wire;
        // A wire already at its pre-heat target is left to the law: pre-heating
        // only ever adds heat ahead of the law, it never holds a wire back.
        let (request, preheating) = match preheat
            .filter(|(wire, _)| wired || *wire == Wire::Bending)
            .map(|(wire, target_c)| {
                // Without an SMA_R no cold antagonist holds the joint while SMA_B
                // pre-heats, and nothing could undo the bend: only to A_s.
                let onset_c = cfg.wire.austenite_start_c;
                let target_c = if wired {
                    target_c
                } else {
                    Some(target_c.map_or(onset_c, |t| t.min(onset_c)))
                };
                self.preheat_request(cfg, wire, target_c)
            })
            .filter(|u| u.abs() > p.deadband_a2)
        {
            Some(u) => (u, true),
            None => (u_requested, false),
        };
        // Without an SMA_R, resetting is idling: the wire cools on its own.
        if wired {
            (request, preheating)
        } else {
            (request.max(T::zero()), preheating)
        }
    }

    /// With the interlock and the preview: the level to aim at before a
    /// scheduled wait ([`PreviewParams::hold_aim`]); the hotter wire is the
    /// active one. Also the look-ahead it computed, with the two estimates
    /// it was for (hotter, colder; °C).
    pub(super) fn hold_aim(
        &self,
        cfg: &JointConfig<T>,
        preview: Option<PreviewParams<T>>,
        theta: T,
        now_rad: T,
        window: &[T],
    ) -> (Option<T>, Option<(T, T, u32)>) {
        let p = &cfg.params;
        let (Some(pv), Some(_)) = (preview, p.interlock_threshold_c) else {
            return (None, None);
        };
        let (active, hot_c, cold_c) = if self.temp_b_c >= self.temp_r_c {
            (Wire::Bending, self.temp_b_c, self.temp_r_c)
        } else {
            (Wire::Resetting, self.temp_r_c, self.temp_b_c)
        };
        let lead = pv.lead_samples(
            &cfg.thermal,
            p.max_current_a,
            hot_c,
            cold_c,
            p.interlock_threshold_c,
            cfg.wire.austenite_finish_c,
        );
        (
            pv.hold_aim(theta, now_rad, window, lead, active),
            Some((hot_c, cold_c, lead)),
        )
    }

    /// The feed-forward I² for SMA_B (A², ≥ 0; 0 when off): the reference
    /// `feed_forward_s` ahead (or the last of `ahead` if shorter) as a
    /// temperature on Eq. 11, and the constant I² that brings the estimate
    /// there over that horizon on the thermal model.
    #[inline]
    pub(super) fn feed_forward_a2(&self, cfg: &JointConfig<T>, now_rad: T, ahead: &[T]) -> T {
        let p = &cfg.params;
        let Some((n_samples, decay_n)) = cfg.feed_forward else {
            return T::zero();
        };
        let Some(&target) = ahead
            .get(..(n_samples as usize).min(ahead.len()))
            .and_then(<[T]>::last)
        else {
            return T::zero();
        };
        let plant = &cfg.plant;
        if !(target > T::zero() && target > now_rad) {
            return T::zero();
        }
        let x = (T::one() - target / plant.stroke_rad)
            .max(-T::one())
            .min(T::one());
        let wire = &cfg.wire;
        let target_c = wire.austenite_start_c + x.acos() / plant.a_a_per_c;
        let th = &self.thermal_b;
        let gain = th.rise_c_per_a2 * (T::one() - decay_n) / (T::one() - th.decay);
        let free = decay_n * (self.temp_b_c - th.ambient_c);
        let u = (target_c - th.ambient_c - free) / gain;
        let max_u = p.max_current_a * p.max_current_a;
        if u.is_finite() {
            u.max(T::zero()).min(max_u)
        } else {
            T::zero()
        }
    }

    /// The signed request (A²) that heats `wire` toward `target_c` on its
    /// estimate (full current without a target), the arbiter's limits apart.
    fn preheat_request(&self, cfg: &JointConfig<T>, wire: Wire, target_c: Option<T>) -> T {
        let max_u = cfg.params.max_current_a * cfg.params.max_current_a;
        let (own_c, thermal) = match wire {
            Wire::Bending => (self.temp_b_c, &self.thermal_b),
            Wire::Resetting => (self.temp_r_c, &self.thermal_r),
        };
        let u = match target_c {
            Some(t) => thermal.max_current_sq_a2(own_c, t).min(max_u),
            None => max_u,
        };
        match wire {
            Wire::Bending => u,
            Wire::Resetting => -u,
        }
    }
}
