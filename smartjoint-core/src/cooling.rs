//! Cooling that improves during a run (a fan switched on), found from the
//! run's own history of SMA_B's motion.
//!
//! On a heating stroke the angle SMA_B reaches rises with its temperature,
//! so the estimate at which it first passes an angle reads the temperature
//! that angle takes. When the wire later sits at its T_max cap short of an
//! angle it passed earlier in the run at an estimate more than `margin_c`
//! cooler, the estimate runs hot of the wire: the room cools it better than
//! the model says (a larger h). The factor on h is then raised a `step`
//! (10 %) at a time, each of which must let the wire move on (`confirm_rad`
//! within `confirm_s`) or it is taken back: a wire held by an obstacle, not
//! by its cap, looks the same until the cap opens, and then does not move.
//! Without evidence the factor falls back toward 1 with the time constant
//! `relax_s` — should the fan stop again, the estimate returns to the model.
//!
//! The factor only rises above 1: a wire cooled worse than its model is
//! what the cap, the latent book and the bound guard, and this never
//! relaxes the bound (`thermal_uncertainty`). A wire that never passed an
//! angle at a cool estimate (one whose band lies hot: it stalls at the cap
//! from its first stroke) gives no evidence, so a static model error is
//! never read as a fan. Records are first passages of a heating stroke —
//! the angle beyond the farthest of the present heating, on a stroke that
//! started with the wire cold — so neither the cooling branch nor a minor
//! loop sets them — and only with SMA_R cold: a warm antagonist loads SMA_B
//! harder and shifts its band up (a law that heats both at once would
//! otherwise read its own co-contraction as a fan).

use crate::error::{check, ConfigError};
use nalgebra::RealField;

/// How many angle bins the record keeps (from 0 rad up, `bin_rad` each).
pub const COOLING_BINS: usize = 16;

/// The cooling tracker's settings ([`crate::ControllerParams::cooling_tracking`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CoolingTracking<T> {
    /// Width of one angle bin of the record, rad (the record covers
    /// [`COOLING_BINS`] of them from 0 rad).
    pub bin_rad: T,
    /// How much hotter than the record the estimate at the cap must be
    /// before it counts as running hot, °C: the spread of the estimate at
    /// one angle from stroke to stroke (the first stroke from cold differs
    /// by up to about 10 °C from the later ones on the nominal rig).
    pub margin_c: T,
    /// How long the wire must have sat at the cap, gaining less than one
    /// bin, before that counts, s (a wire that touches the cap while it
    /// still follows is not short of anything yet).
    pub hold_s: T,
    /// A pause of SMA_B's heating at most this long does not end its
    /// stroke, s: what it passes beyond its farthest angle after the pause is
    /// still its heating branch (a noisy sensor makes the law switch wires
    /// for a sample or two near the top).
    pub pause_s: T,
    /// One step of the factor on h (relative): each step must be followed
    /// by motion, or it is taken back.
    pub step: T,
    /// The motion a step must allow, rad (above the sensor's noise), and
    /// within how long, s. A wire held by an obstacle, not by its cap, does
    /// not move when the cap opens: its step is taken back and no other is
    /// taken until it is next switched on.
    pub confirm_rad: T,
    /// See `confirm_rad`, s.
    pub confirm_s: T,
    /// Largest factor on h (> 1).
    pub max_factor: T,
    /// Time constant of the factor's return toward 1 without evidence, s.
    pub relax_s: T,
}

impl<T: RealField + Copy> CoolingTracking<T> {
    /// Defaults: 0.05 rad bins, 8 °C margin, held 0.25 s, pauses up to 1 s,
    /// steps of 10 % each confirmed by 0.03 rad of motion within 2 s, up to
    /// × 2, back over 120 s.
    pub fn defaults() -> Self {
        Self {
            bin_rad: crate::c(0.05),
            margin_c: crate::c(8.0),
            hold_s: crate::c(0.25),
            pause_s: crate::c(1.0),
            step: crate::c(0.1),
            confirm_rad: crate::c(0.03),
            confirm_s: crate::c(2.0),
            max_factor: crate::c(2.0),
            relax_s: crate::c(120.0),
        }
    }

    /// Checks every field; the error names the bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let pos = |v: T, field, lo: f64, hi: f64, range| {
            check::within(v, crate::c(lo), crate::c(hi), false, field, range)
        };
        pos(
            self.bin_rad,
            "cooling_tracking.bin_rad",
            1e-3,
            1.0,
            "1e-3 to 1 rad",
        )?;
        pos(
            self.margin_c,
            "cooling_tracking.margin_c",
            0.0,
            100.0,
            "0 to 100 °C",
        )?;
        pos(
            self.hold_s,
            "cooling_tracking.hold_s",
            0.0,
            1e3,
            "0 to 1000 s",
        )?;
        pos(
            self.pause_s,
            "cooling_tracking.pause_s",
            0.0,
            1e3,
            "0 to 1000 s",
        )?;
        pos(self.step, "cooling_tracking.step", 0.0, 1.0, "0 to 1")?;
        pos(
            self.confirm_rad,
            "cooling_tracking.confirm_rad",
            0.0,
            1.0,
            "0 to 1 rad",
        )?;
        pos(
            self.confirm_s,
            "cooling_tracking.confirm_s",
            0.0,
            1e3,
            "0 to 1000 s",
        )?;
        pos(
            self.max_factor,
            "cooling_tracking.max_factor",
            1.0,
            10.0,
            "1 to 10",
        )?;
        pos(
            self.relax_s,
            "cooling_tracking.relax_s",
            1.0,
            1e6,
            "1 to 1e6 s",
        )?;
        Ok(())
    }
}

/// The tracker's settings as one sample reads them: borrowed from the
/// controller's parameters, with the per-sample constant its configuration
/// derived once ([`relax_per_sample`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CoolingConfig<'a, T> {
    pub params: &'a CoolingTracking<T>,
    /// The sample period, s.
    pub period_s: T,
    /// [`relax_per_sample`] of these settings and period.
    pub relax_per_sample: T,
}

/// The factor's excess over 1 kept per sample without evidence,
/// e^{−period/relax_s} (computed once, by [`crate::JointConfig`]).
pub(crate) fn relax_per_sample<T: RealField + Copy>(params: &CoolingTracking<T>, period_s: T) -> T {
    (-period_s / params.relax_s).exp()
}

/// What a sample with SMA_B heated showed the tracker (one with it off is
/// [`CoolingTracker::off`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Observation<T> {
    /// The measured angle after a sample with SMA_B heated, rad (finite).
    pub theta_rad: T,
    /// SMA_B's estimate the cap acts on, °C.
    pub estimate_c: T,
    /// SMA_B was held at its T_max cap short of its request.
    pub at_cap: bool,
    /// Below this estimate a wire is cold (martensite): the model's A_s, °C.
    pub cold_below_c: T,
    /// SMA_R's estimate, °C: a warm antagonist loads SMA_B harder and
    /// shifts its band up, so only samples with SMA_R cold are compared.
    pub antagonist_c: T,
}

/// The record and the factor on h, small enough for a joint's RAM budget
/// (40 B in f32): the records are whole degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CoolingTracker<T> {
    /// The lowest estimate at which each bin was first entered on a heating
    /// stroke, °C rounded up to a whole degree ([`NO_RECORD`]: none yet).
    record_c: [u8; COOLING_BINS],
    /// The present stroke's farthest angle, rad (while `marking`).
    mark_rad: T,
    /// The upper edge of the mark's bin, rad, and that bin.
    mark_edge_rad: T,
    mark_bin: u8,
    /// SMA_B is heated now (its present heating has started).
    heating: bool,
    /// The present heating started cold, so its passages are recorded.
    marking: bool,
    /// How long SMA_B has been off, s (while off).
    off_s: T,
    /// The bin SMA_B sits in at its cap ([`NO_RECORD`] outside the record).
    held_bin: u8,
    /// How long SMA_B has sat at its cap within about a bin, s, and the
    /// upper edge of the bin above the one it began in, rad.
    held_s: T,
    held_limit_rad: T,
    factor: T,
    /// A step awaiting its motion: since when, s, from which angle, rad,
    /// and the factor before it; `blocked`: a step was taken back in this
    /// heating.
    probing: bool,
    blocked: bool,
    probe_s: T,
    probe_from_rad: T,
    factor_before: T,
}

/// An empty record, and a bin outside the record.
const NO_RECORD: u8 = u8::MAX;

impl<T: RealField + Copy> CoolingTracker<T> {
    /// No record, factor 1.
    pub(crate) fn new() -> Self {
        Self {
            record_c: [NO_RECORD; COOLING_BINS],
            mark_rad: T::zero(),
            mark_edge_rad: T::zero(),
            mark_bin: 0,
            heating: false,
            marking: false,
            off_s: T::zero(),
            held_bin: NO_RECORD,
            held_s: T::zero(),
            held_limit_rad: T::zero(),
            factor: T::one(),
            probing: false,
            blocked: false,
            probe_s: T::zero(),
            probe_from_rad: T::zero(),
            factor_before: T::one(),
        }
    }

    /// The factor on the model's h (≥ 1).
    pub(crate) fn factor(&self) -> T {
        self.factor
    }

    /// The bin of `theta` and its upper edge (rad), if the record covers
    /// it, walking up from bin `from` whose upper edge is `edge` (a bin at or
    /// below `theta`'s): no float-to-index conversion on the chip, and a
    /// stroke's passages, which only rise, resume where the last one ended.
    fn locate(p: &CoolingTracking<T>, theta: T, (from, edge): (u8, T)) -> Option<(u8, T)> {
        if !theta.is_finite() || theta < T::zero() {
            return None;
        }
        let (mut k, mut edge) = (from, edge);
        while usize::from(k) < COOLING_BINS {
            if theta < edge {
                return Some((k, edge));
            }
            k += 1;
            edge += p.bin_rad;
        }
        None
    }

    /// A finite estimate (°C) as a record: rounded up to a whole degree
    /// within 0–254 °C (rounding up makes the evidence only harder).
    fn whole_degrees(estimate_c: T) -> u8 {
        let x = estimate_c.to_subset().unwrap_or(f64::INFINITY);
        // `as` saturates (NaN to 0); one step up where it truncated.
        let d = (x as u8).min(NO_RECORD - 1);
        if f64::from(d) < x && d < NO_RECORD - 1 {
            d + 1
        } else {
            d
        }
    }

    /// Books one sample with SMA_B heated and returns whether the factor changed.
    pub(crate) fn observe(&mut self, c: &CoolingConfig<'_, T>, o: Observation<T>) -> bool {
        let (p, period_s) = (c.params, c.period_s);
        let before = self.factor;
        let comparable = o.antagonist_c < o.cold_below_c;
        if !self.heating {
            self.heating = true;
            // Only a stroke from a cold wire is on the heating branch; one that
            // starts warm (a chattering law) may retrace a minor loop. After a
            // short pause a stroke goes on beyond its farthest angle.
            if !(self.marking && self.off_s <= p.pause_s) {
                self.marking = o.estimate_c < o.cold_below_c;
                self.mark_rad = o.theta_rad;
                (self.mark_bin, self.mark_edge_rad) = (0, p.bin_rad);
            }
        } else if self.marking && comparable && o.theta_rad > self.mark_rad {
            // A bin's record is its first entry on the stroke (the estimate
            // rises along it): only an angle past the bin's edge is looked up.
            if o.theta_rad >= self.mark_edge_rad && o.estimate_c.is_finite() {
                if let Some((k, edge)) =
                    Self::locate(p, o.theta_rad, (self.mark_bin, self.mark_edge_rad))
                {
                    (self.mark_bin, self.mark_edge_rad) = (k, edge);
                    let whole = Self::whole_degrees(o.estimate_c);
                    if let Some(r) = self.record_c.get_mut(usize::from(k)) {
                        *r = (*r).min(whole);
                    }
                }
            }
            self.mark_rad = o.theta_rad;
        }
        let held = o.at_cap && comparable;
        if held && self.held_s > T::zero() && o.theta_rad < self.held_limit_rad {
            self.held_s += period_s;
        } else if held {
            self.held_s = period_s;
            let found = Self::locate(p, o.theta_rad, (0, p.bin_rad));
            self.held_bin = found.map_or(NO_RECORD, |(k, _)| k);
            self.held_limit_rad = found.map_or(T::zero(), |(_, edge)| edge + p.bin_rad);
        } else {
            self.held_s = T::zero();
        }
        // Evidence: held at the cap, and an angle above this one was passed
        // at a clearly cooler estimate.
        let hot = held
            && self.held_s >= p.hold_s
            && usize::from(self.held_bin) < COOLING_BINS
            && self
                .record_c
                .iter()
                .skip(usize::from(self.held_bin) + 1)
                .filter(|&&r| r != NO_RECORD)
                .any(|&r| o.estimate_c > crate::c::<T>(f64::from(r)) + p.margin_c);
        if self.probing {
            self.probe_s += period_s;
            if o.theta_rad >= self.probe_from_rad + p.confirm_rad {
                self.probing = false;
            } else if self.probe_s >= p.confirm_s {
                self.take_back();
            }
        }
        if hot && !self.probing && !self.blocked && self.factor < p.max_factor {
            self.factor_before = self.factor;
            self.factor = (self.factor * (T::one() + p.step)).min(p.max_factor);
            self.probing = true;
            self.probe_s = T::zero();
            self.probe_from_rad = o.theta_rad;
        } else if !hot && !self.probing && self.factor > T::one() {
            self.relax(c);
        }
        self.factor != before
    }

    /// A sample with SMA_B off (the common one, nothing to compare):
    /// returns whether the factor changed.
    pub(crate) fn off(&mut self, c: &CoolingConfig<'_, T>) -> bool {
        let (p, period_s) = (c.params, c.period_s);
        let before = self.factor;
        // A step the heating ended before it moved the wire is not evidence
        // (keeping it when the wire had moved half the way let a wire at an
        // obstacle, under the EMT's noise, reach 93.6 °C).
        if self.probing {
            self.take_back();
        }
        self.blocked = false;
        if self.heating {
            self.heating = false;
            self.off_s = T::zero();
        } else if self.off_s <= p.pause_s {
            self.off_s += period_s;
        }
        self.held_s = T::zero();
        if self.factor > T::one() {
            self.relax(c);
        }
        self.factor != before
    }

    /// The last step taken back: it did not move the wire.
    fn take_back(&mut self) {
        self.factor = self.factor_before;
        self.probing = false;
        self.blocked = true;
    }

    /// One sample of the factor's return toward 1.
    fn relax(&mut self, c: &CoolingConfig<'_, T>) {
        self.factor = T::one() + (self.factor - T::one()) * c.relax_per_sample;
    }
}

#[cfg(test)]
#[allow(clippy::expect_used)]
mod tests {
    use super::*;

    const TAU_S: f64 = 0.05;

    fn sample(theta_rad: f64, estimate_c: f64, at_cap: bool) -> Observation<f64> {
        Observation {
            theta_rad,
            estimate_c,
            at_cap,
            cold_below_c: 35.0,
            antagonist_c: 20.0,
        }
    }

    /// A stroke from cold that passes 0 → 0.6 rad with the estimate rising
    /// from 30 to 80 °C, then the wire off.
    fn cold_stroke(t: &mut CoolingTracker<f64>, c: &CoolingConfig<'_, f64>) {
        for k in 0..=60 {
            let x = k as f64 / 60.0;
            t.observe(c, sample(0.6 * x, 30.0 + 50.0 * x, false));
        }
        t.off(c);
    }

    /// A new heating from cold, then held at the cap at `theta` (rad) with
    /// the estimate at `estimate_c` for `s` seconds.
    fn stall(
        t: &mut CoolingTracker<f64>,
        c: &CoolingConfig<'_, f64>,
        theta: f64,
        estimate_c: f64,
        s: f64,
    ) {
        t.observe(c, sample(0.0, 30.0, false));
        sit(t, c, theta, estimate_c, s);
    }

    /// Held at the cap at `theta` (rad) with the estimate at `estimate_c`
    /// for `s` seconds, the heating going on.
    fn sit(
        t: &mut CoolingTracker<f64>,
        c: &CoolingConfig<'_, f64>,
        theta: f64,
        estimate_c: f64,
        s: f64,
    ) {
        for _ in 0..(s / TAU_S).round() as usize {
            t.observe(c, sample(theta, estimate_c, true));
        }
    }

    #[test]
    fn a_wire_held_at_its_cap_short_of_an_angle_it_passed_cooler_raises_h_step_by_step() {
        let p = CoolingTracking::defaults();
        let c = CoolingConfig {
            params: &p,
            period_s: TAU_S,
            relax_per_sample: relax_per_sample(&p, TAU_S),
        };
        let mut t = CoolingTracker::new();
        cold_stroke(&mut t, &c);
        assert_eq!(t.factor(), 1.0);
        // 0.35 rad was passed at ≈ 59 °C: at 89 °C the estimate runs hot. A
        // new heating from cold sits at the cap at 0.3 rad.
        t.observe(&c, sample(0.0, 30.0, false));
        sit(&mut t, &c, 0.3, 89.0, p.hold_s + TAU_S);
        assert!((t.factor() - 1.1).abs() < 1e-12, "{}", t.factor());
        // The step let the wire move on: it stays, and the next one follows
        // while the wire still sits at the cap; that one waits for its own motion.
        sit(&mut t, &c, 0.3 + p.confirm_rad, 89.0, 2.0 * TAU_S);
        assert!((t.factor() - 1.21).abs() < 1e-12, "{}", t.factor());
        sit(&mut t, &c, 0.3 + p.confirm_rad, 89.0, 0.5 * p.confirm_s);
        assert!((t.factor() - 1.21).abs() < 1e-12, "{}", t.factor());
        // Each step moves the wire on, up to max_factor.
        let mut theta = 0.3 + p.confirm_rad;
        let mut last = t.factor();
        while theta < 0.55 {
            theta += p.confirm_rad;
            sit(&mut t, &c, theta, 89.0, 0.5);
            assert!(t.factor() >= last, "{} after {last}", t.factor());
            last = t.factor();
        }
        assert!(
            t.factor() >= 1.6 && t.factor() <= p.max_factor,
            "{}",
            t.factor()
        );
        // Without evidence it returns toward 1 with relax_s.
        t.off(&c);
        let f0 = t.factor();
        for _ in 0..(120.0 / TAU_S) as usize {
            t.off(&c);
        }
        let expected = 1.0 + (f0 - 1.0) * (-(120.0 + TAU_S) / 120.0f64).exp();
        assert!(
            (t.factor() - expected).abs() < 1e-3,
            "{} against {expected}",
            t.factor()
        );
    }

    /// A wire held by an obstacle looks like a fan until the cap opens; then
    /// it does not move, and the step is taken back, no other taken in that
    /// heating, nor kept when the heating ends before the motion came.
    #[test]
    fn a_step_that_does_not_move_the_wire_is_taken_back() {
        let p = CoolingTracking::defaults();
        let c = CoolingConfig {
            params: &p,
            period_s: TAU_S,
            relax_per_sample: relax_per_sample(&p, TAU_S),
        };
        let mut t = CoolingTracker::new();
        cold_stroke(&mut t, &c);
        t.observe(&c, sample(0.0, 30.0, false));
        sit(&mut t, &c, 0.3, 89.0, p.hold_s + TAU_S);
        assert!(t.factor() > 1.0);
        // Noise below confirm_rad is no motion.
        for k in 0..(p.confirm_s / TAU_S) as usize {
            let noise = if k % 2 == 0 { 0.4 } else { -0.4 } * p.confirm_rad;
            t.observe(&c, sample(0.3 + noise, 89.0, true));
        }
        assert_eq!(t.factor(), 1.0);
        sit(&mut t, &c, 0.3, 89.0, 10.0);
        assert_eq!(t.factor(), 1.0, "blocked for the rest of the heating");
        // A new heating may try again; one it ends before the motion is taken back.
        t.off(&c);
        sit(&mut t, &c, 0.3, 89.0, 5.0 * TAU_S);
        t.observe(&c, sample(0.0, 30.0, false));
        sit(&mut t, &c, 0.3, 89.0, p.hold_s + TAU_S);
        assert!(t.factor() > 1.0);
        t.off(&c);
        assert_eq!(t.factor(), 1.0);
    }

    #[test]
    fn no_evidence_leaves_h_alone() {
        let p = CoolingTracking::defaults();
        let c = CoolingConfig {
            params: &p,
            period_s: TAU_S,
            relax_per_sample: relax_per_sample(&p, TAU_S),
        };
        // At the cap with nothing passed before (a wire whose band lies hot).
        let mut t = CoolingTracker::new();
        stall(&mut t, &c, 0.3, 89.0, 10.0);
        assert_eq!(t.factor(), 1.0);
        // Within the margin of the record above it.
        let mut t = CoolingTracker::new();
        cold_stroke(&mut t, &c);
        stall(&mut t, &c, 0.3, 55.0 + p.margin_c, 10.0);
        assert_eq!(t.factor(), 1.0);
        // Touching the cap for less than hold_s at a time.
        let mut t = CoolingTracker::new();
        cold_stroke(&mut t, &c);
        for _ in 0..20 {
            stall(&mut t, &c, 0.3, 89.0, 0.2);
            t.off(&c);
        }
        assert_eq!(t.factor(), 1.0);
        // Past the highest record: nothing above to compare with.
        let mut t = CoolingTracker::new();
        cold_stroke(&mut t, &c);
        stall(&mut t, &c, 0.62, 89.0, 10.0);
        assert_eq!(t.factor(), 1.0);
    }

    #[test]
    fn a_warm_antagonist_or_a_warm_start_is_not_compared() {
        let p = CoolingTracking::defaults();
        let c = CoolingConfig {
            params: &p,
            period_s: TAU_S,
            relax_per_sample: relax_per_sample(&p, TAU_S),
        };
        let warm_r = |mut o: Observation<f64>| {
            o.antagonist_c = 60.0;
            o
        };
        // Records taken with SMA_R warm are not kept ...
        let mut t = CoolingTracker::new();
        for k in 0..=60 {
            let x = k as f64 / 60.0;
            t.observe(&c, warm_r(sample(0.6 * x, 30.0 + 50.0 * x, false)));
        }
        t.off(&c);
        stall(&mut t, &c, 0.3, 89.0, 10.0);
        assert_eq!(t.factor(), 1.0);
        // ... a stall with SMA_R warm is no evidence ...
        let mut t = CoolingTracker::new();
        cold_stroke(&mut t, &c);
        t.observe(&c, sample(0.0, 30.0, false));
        for _ in 0..200 {
            t.observe(&c, warm_r(sample(0.3, 89.0, true)));
        }
        assert_eq!(t.factor(), 1.0);
        // ... and a stroke that starts warm sets no record.
        let mut t = CoolingTracker::new();
        for k in 0..=60 {
            let x = k as f64 / 60.0;
            t.observe(&c, sample(0.6 * x, 40.0 + 40.0 * x, false));
        }
        t.off(&c);
        stall(&mut t, &c, 0.3, 89.0, 10.0);
        assert_eq!(t.factor(), 1.0);
    }

    /// The factor on h gives the model of the wire with h × factor.
    #[test]
    fn a_factor_on_h_is_the_model_of_a_better_cooled_wire() {
        use crate::thermal::ThermalModel;
        use crate::wire::WireParams;
        let wire = WireParams::<f64>::thesis_table1();
        let fan = WireParams {
            convection_w_m2_c: wire.convection_w_m2_c * 1.5,
            ..wire
        };
        let scaled = ThermalModel::try_new(&wire, TAU_S)
            .expect("valid")
            .with_convection_factor(1.5);
        let direct = ThermalModel::try_new(&fan, TAU_S).expect("valid");
        for (a, b) in [
            (scaled.decay, direct.decay),
            (scaled.e_folds_per_sample, direct.e_folds_per_sample),
            (scaled.rise_c_per_a2, direct.rise_c_per_a2),
        ] {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} against {b}");
        }
        let model = ThermalModel::try_new(&wire, TAU_S).expect("valid");
        for bad in [1.0, 0.0, -2.0, f64::NAN, f64::INFINITY] {
            assert_eq!(model.with_convection_factor(bad), model, "{bad}");
        }
    }

    #[test]
    fn hostile_samples_change_nothing_and_bad_settings_are_named() {
        let p = CoolingTracking::defaults();
        let c = CoolingConfig {
            params: &p,
            period_s: TAU_S,
            relax_per_sample: relax_per_sample(&p, TAU_S),
        };
        let mut t = CoolingTracker::new();
        cold_stroke(&mut t, &c);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, 1e300] {
            t.observe(&c, sample(bad, 89.0, true));
            t.observe(&c, sample(0.3, bad, true));
        }
        assert!(t.factor().is_finite() && t.factor() >= 1.0 && t.factor() <= p.max_factor);
        assert_eq!(p.validate(), Ok(()));
        let field = |q: CoolingTracking<f64>| q.validate().map_err(|e| e.field());
        assert_eq!(
            field(CoolingTracking { bin_rad: 0.0, ..p }),
            Err("cooling_tracking.bin_rad")
        );
        assert_eq!(
            field(CoolingTracking {
                max_factor: 0.9,
                ..p
            }),
            Err("cooling_tracking.max_factor")
        );
        assert_eq!(
            field(CoolingTracking {
                margin_c: f64::NAN,
                ..p
            }),
            Err("cooling_tracking.margin_c")
        );
        assert_eq!(
            field(CoolingTracking { relax_s: 0.0, ..p }),
            Err("cooling_tracking.relax_s")
        );
    }
}
