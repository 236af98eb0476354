//! The temperature book of both wires: the estimates, their upper bounds
//! (`thermal_uncertainty`), the latent heat booked (`latent_stroke_rad`),
//! the measured power (`power_feedback`), and the T_max cap they feed.

use super::JointState;
use crate::arbiter::{Decision, Selection, Wire};
use crate::cooling::{CoolingConfig, Observation};
use crate::joint_config::JointConfig;
use crate::thermal::{ThermalBound, ThermalModel};
use nalgebra::RealField;

/// One wire's upper bound of temperature ([`ThermalBound`]): its models at
/// the measured resistance, the bound now and at the start of the last sample, °C.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct UpperBound<T> {
    model: ThermalBound<T>,
    temp_c: T,
    before_c: T,
}

impl<T: RealField + Copy> UpperBound<T> {
    /// Starting from `temp_c` (°C), or the warmest ambient if that is warmer:
    /// a wire at rest may be that warm.
    pub(super) fn new(model: ThermalBound<T>, temp_c: T) -> Self {
        let temp_c = temp_c.max(model.heating.ambient_c);
        Self {
            model,
            temp_c,
            before_c: temp_c,
        }
    }

    /// One sample at `current_a` (A).
    fn advance(&mut self, current_a: T) {
        self.before_c = self.temp_c;
        self.temp_c = self.model.next_c(self.temp_c, current_a);
    }

    /// Redoes the last sample with the measured power (W) and, when a current
    /// flowed, the resistance it implies (Ω).
    fn redo(&mut self, power_w: T, resistance_ohm: Option<T>) {
        if let Some(r) = resistance_ohm {
            self.model = self.model.with_resistance(r);
        }
        self.temp_c = self.model.next_with_power_c(self.before_c, power_w);
    }
}

/// Lowest and highest resistance a power reading may imply, × nominal: a
/// reading outside is taken as a bad reading (the estimate keeps the model).
/// R(ξ) spans ±11 % of its mean across the transformation and a wire may be
/// ±30 % off its datasheet value; a reading at half the resistance would
/// already make the estimate count half the heat, so no wider.
const RESISTANCE_RANGE: (f64, f64) = (0.5, 2.0);

/// How far one reading moves the resistance the estimator uses, at
/// [`RESISTANCE_FULL_WEIGHT_A`] and above (a share of the way from the
/// resistance used to the reading's). A supply reads V to 10 mV and I to
/// 1 mA (CPX200), so one reading's P / I² is a few per cent off; averaging
/// over about five samples (¼ s at 50 ms) brings that to about one, while
/// the wire's R(ξ) changes over seconds as it transforms.
const RESISTANCE_GAIN: f64 = 0.2;

/// The current at and above which a reading has its full weight, A; below
/// it the weight falls with I² (a reading's relative error grows as 1/I
/// through the voltage's last digit, so its variance as 1/I²).
const RESISTANCE_FULL_WEIGHT_A: f64 = 0.5;

impl<T: RealField + Copy> JointState<T> {
    /// The latent heat booked for each wire's present heating (SMA_B,
    /// SMA_R), °C, from 0 to ΔH/c_p (`latent_stroke_rad`, [`crate::latent`]):
    /// the T_max cap acts on the estimate less it.
    pub fn latent_deficits_c(&self) -> (T, T) {
        (self.latent_b.deficit_c(), self.latent_r.deficit_c())
    }

    /// Each wire's resistance the estimator uses (SMA_B, SMA_R), Ω: the
    /// nominal one until [`Self::record_power`] has measured it.
    pub fn resistances_ohm(&self) -> (T, T) {
        (self.thermal_b.resistance_ohm, self.thermal_r.resistance_ohm)
    }

    /// Both upper bounds of temperature (SMA_B, SMA_R), °C, with
    /// `thermal_uncertainty` set (`None` without).
    pub fn temperature_bounds_c(&self) -> Option<(T, T)> {
        Some((self.bound_b?.temp_c, self.bound_r?.temp_c))
    }

    /// The electrical power each wire took over the last sample, as the
    /// supply reports it (W; `None` when there is no reading), called after
    /// [`Self::step`] and before the next one. With `power_feedback` on, the
    /// last sample's temperature update is redone with the measured power
    /// instead of I² R_nominal, and P / I² moves the wire's resistance for
    /// the next samples' estimate and T_max cap toward it (a fifth of the
    /// way at 0.5 A and above, less at lower currents, by I²: a readback's
    /// last digit weighs more there). While the average catches up with a
    /// wire whose resistance is far from the model's, the corrected estimate
    /// may pass the cap by a fraction of a degree (0.24 °C for 1.3 Ω against
    /// 0.9 Ω; a cap on each raw reading would follow the readback's noise
    /// and make the current jitter at the cap). A reading that is not
    /// finite, is negative, or implies a resistance outside 0.5–2× nominal
    /// is ignored (the model's estimate stands).
    pub fn record_power(
        &mut self,
        cfg: &JointConfig<T>,
        power_b_w: Option<T>,
        power_r_w: Option<T>,
    ) {
        if !cfg.params.power_feedback {
            return;
        }
        let nominal = cfg.wire.resistance_ohm;
        let (lo, hi) = (
            nominal * crate::c(RESISTANCE_RANGE.0),
            nominal * crate::c(RESISTANCE_RANGE.1),
        );
        let thermal = self.base_thermal(cfg);
        let update = |power: Option<T>,
                      current: T,
                      before: T,
                      temp: &mut T,
                      model: &mut ThermalModel<T>,
                      bound: &mut Option<UpperBound<T>>| {
            let Some(p) = power.filter(|p| p.is_finite() && *p >= T::zero()) else {
                return;
            };
            let i2 = current * current;
            let mut resistance = None;
            if i2 > crate::c(1e-6) {
                let measured = p / i2;
                if !(measured >= lo && measured <= hi) {
                    return;
                }
                let full: T = crate::c(RESISTANCE_FULL_WEIGHT_A);
                let share = i2 / (full * full);
                let weight = share.min(T::one()) * crate::c(RESISTANCE_GAIN);
                let used = model.resistance_ohm + (measured - model.resistance_ohm) * weight;
                *model = thermal.with_resistance(used);
                resistance = Some(used);
            } else if p > nominal * crate::c(1e-6) {
                // Power with no current asked for: a reading to distrust.
                return;
            }
            *temp = thermal.next_with_power_c(before, p);
            if let Some(b) = bound {
                b.redo(p, resistance);
            }
        };
        update(
            power_b_w,
            self.last_current_b_a,
            self.before_b_c,
            &mut self.temp_b_c,
            &mut self.thermal_b,
            &mut self.bound_b,
        );
        update(
            power_r_w,
            self.last_current_r_a,
            self.before_r_c,
            &mut self.temp_r_c,
            &mut self.thermal_r,
            &mut self.bound_r,
        );
    }

    /// Both estimates, their bounds and the latent book over one sample of
    /// `decision`'s currents.
    pub(super) fn advance_estimates(&mut self, cfg: &JointConfig<T>, decision: &Decision<T>) {
        let (thermal_b, thermal_r) = (self.thermal_b, self.thermal_r);
        self.before_b_c = self.temp_b_c;
        self.before_r_c = self.temp_r_c;
        self.last_current_b_a = decision.current_b_a;
        self.last_current_r_a = decision.current_r_a;
        self.temp_b_c = thermal_b.next_c(self.temp_b_c, decision.current_b_a);
        self.temp_r_c = thermal_r.next_c(self.temp_r_c, decision.current_r_a);
        if cfg.latent.is_some() {
            let decay = cfg.thermal.decay;
            self.latent_b
                .advance(decision.current_b_a > T::zero(), decay);
            self.latent_r
                .advance(decision.current_r_a > T::zero(), decay);
        }
        if let Some(b) = &mut self.bound_b {
            b.advance(decision.current_b_a);
        }
        if let Some(b) = &mut self.bound_r {
            b.advance(decision.current_r_a);
        }
        if self.cooling_changed {
            self.cooling_changed = false;
            let base = self.base_thermal(cfg);
            self.thermal_b = base.with_resistance(self.thermal_b.resistance_ohm);
            self.thermal_r = base.with_resistance(self.thermal_r.resistance_ohm);
        }
    }

    /// Books the latent heat the motion to `theta` (rad) shows for each wire
    /// heated over the last sample (`latent_stroke_rad`).
    pub(super) fn book_latent(&mut self, cfg: &JointConfig<T>, theta: T) {
        if let Some((per_rad, whole_c)) = cfg.latent {
            let heated = |i: T| i > T::zero();
            self.latent_b.observe(
                theta,
                heated(self.last_current_b_a),
                T::one(),
                per_rad,
                whole_c,
            );
            self.latent_r.observe(
                theta,
                heated(self.last_current_r_a),
                -T::one(),
                per_rad,
                whole_c,
            );
        }
    }

    /// The factor on the model's h the estimates run with (1 unless
    /// `cooling_tracking` found the wire cooled better than at the start of
    /// the run, [`crate::cooling`]).
    pub fn cooling_factor(&self) -> T {
        self.cooling.factor()
    }

    /// The thermal model at the nominal resistance and the tracked h.
    fn base_thermal(&self, cfg: &JointConfig<T>) -> ThermalModel<T> {
        cfg.thermal.with_convection_factor(self.cooling.factor())
    }

    /// Books this sample for the cooling tracker (`cooling_tracking`):
    /// `theta` (rad, finite) measured after a sample in which SMA_B was
    /// heated or not, and `decision`, the arbiter's on this one. A changed
    /// factor on h moves both wires' models (at their measured resistance)
    /// once this sample's estimates have advanced on the models its cap used.
    pub(super) fn track_cooling(&mut self, cfg: &JointConfig<T>, theta: T, decision: &Decision<T>) {
        let Some(params) = &cfg.params.cooling_tracking else {
            return;
        };
        let c = &CoolingConfig {
            params,
            period_s: cfg.params.sample_period_s,
            relax_per_sample: cfg.cooling_relax_per_sample,
        };
        self.cooling_changed = if self.last_current_b_a > T::zero() {
            self.cooling_sample(cfg, c, theta, decision)
        } else {
            self.cooling.off(c)
        };
    }

    /// [`Self::track_cooling`] after a sample with SMA_B heated.
    fn cooling_sample(
        &mut self,
        cfg: &JointConfig<T>,
        c: &CoolingConfig<'_, T>,
        theta: T,
        decision: &Decision<T>,
    ) -> bool {
        let estimate_c = self.capped_temp_c(Wire::Bending);
        // Held short by the cap (not by I_max): the estimate sits at T_max.
        let at_cap = decision.limited
            && decision.selection == Selection::Energized(Wire::Bending)
            && cfg
                .params
                .max_temperature_c
                .is_some_and(|t_max| estimate_c >= t_max - T::one());
        let seen = Observation {
            theta_rad: theta,
            estimate_c,
            at_cap,
            cold_below_c: cfg.wire.austenite_start_c,
            antagonist_c: self.temp_r_c,
        };
        self.cooling.observe(c, seen)
    }

    /// The temperature the T_max cap acts on for `wire`, °C: the upper bound
    /// with `thermal_uncertainty`, else the estimate (the larger of the two,
    /// should the bound ever start below it).
    pub(super) fn capped_temp_c(&self, wire: Wire) -> T {
        let (estimate, bound) = match wire {
            Wire::Bending => (self.temp_b_c - self.latent_b.deficit_c(), self.bound_b),
            Wire::Resetting => (self.temp_r_c - self.latent_r.deficit_c(), self.bound_r),
        };
        bound.map_or(estimate, |b| b.temp_c.max(estimate))
    }

    /// The arbiter's decision on `request` (A²), each wire's T_max cap on its
    /// estimate less the latent heat booked (and on its bound, when configured).
    pub(super) fn arbitrate(&mut self, cfg: &JointConfig<T>, request: T) -> Decision<T> {
        let (est_b, est_r) = (self.temp_b_c, self.temp_r_c);
        let (model_b, model_r) = (&self.thermal_b, &self.thermal_r);
        let (bound_b, bound_r) = (&self.bound_b, &self.bound_r);
        let (latent_b, latent_r) = (self.latent_b.deficit_c(), self.latent_r.deficit_c());
        cfg.limits
            .decide_with_cap(&mut self.last_wire, request, est_b, est_r, |wire, t_max| {
                let (estimate, model, bound) = match wire {
                    Wire::Bending => (est_b - latent_b, model_b, bound_b),
                    Wire::Resetting => (est_r - latent_r, model_r, bound_r),
                };
                let cap = model.max_current_sq_a2(estimate, t_max);
                // With the bound: its cap, never looser than the estimate's.
                bound
                    .as_ref()
                    .map_or(cap, |b| b.model.max_current_sq_a2(b.temp_c, t_max).min(cap))
            })
    }
}
