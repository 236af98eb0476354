//! One joint: DISMC + observer + thermal estimators + arbiter, one `step` per sample.
//!
//! The SISO specialization of [`crate::Dismc`] with x = y = θ (rad) and
//! u = signed I² (A²), on the plant of [`crate::LinearizedPlant`]. Faults
//! (bad measurement, sensor timeout, stall, bad reference) latch with a
//! reason until [`JointController::reset`]; while faulted both outputs are 0.

use crate::arbiter::{Arbiter, Decision, Selection, Wire};
use crate::dismc::Dismc;
use crate::error::{check, ConfigError};
use crate::joint_config::JointConfig;
use crate::latent::LatentDeficit;
use crate::mode::{FaultReason, Mode};
use crate::pid::Pid;
use crate::preview::PreviewParams;
use crate::reference::Setpoint;
use crate::thermal::{ThermalBound, ThermalModel};
use nalgebra::{RealField, Vector1};

/// Everything one sample produced. Currents are what to drive; the rest is telemetry.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOutput<T> {
    /// Current for SMA_B, A (0 ≤ I ≤ I_max).
    pub current_b_a: T,
    /// Current for SMA_R, A (0 ≤ I ≤ I_max).
    pub current_r_a: T,
    /// Signed input the law asked for, A², with the feed-forward when on (0
    /// when it could not run).
    pub u_requested_a2: T,
    /// Signed input applied, A² (+ SMA_B, − SMA_R).
    pub u_applied_a2: T,
    /// Mode, with the fault reason when faulted.
    pub mode: Mode,
    /// SMA_B estimated temperature at the end of this sample, °C.
    pub temp_b_c: T,
    /// SMA_R estimated temperature at the end of this sample, °C.
    pub temp_r_c: T,
    /// Sliding variable η, rad (0 for the PID baseline).
    pub eta_rad: T,
    /// Disturbance estimate d̂, rad per sample (0 for the PID baseline).
    pub d_hat_rad: T,
}

impl<T: RealField + Copy> JointOutput<T> {
    /// Both outputs off, every signal zero, mode idle.
    pub fn off() -> Self {
        Self {
            current_b_a: T::zero(),
            current_r_a: T::zero(),
            u_requested_a2: T::zero(),
            u_applied_a2: T::zero(),
            mode: Mode::Idle,
            temp_b_c: T::zero(),
            temp_r_c: T::zero(),
            eta_rad: T::zero(),
            d_hat_rad: T::zero(),
        }
    }
}

/// Controller of one antagonistic joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointController<T> {
    cfg: JointConfig<T>,
    law: Law<T>,
    arbiter: Arbiter<T>,
    temp_b_c: T,
    temp_r_c: T,
    fault: Option<FaultReason>,
    missing: u32,
    stall_count: u32,
    stall_anchor_rad: T,
    /// Each wire's thermal model at its resistance as last measured (nominal until then).
    thermal_b: ThermalModel<T>,
    thermal_r: ThermalModel<T>,
    /// The direction given up on and the angle reached there
    /// (`unreachable_time_s`), until the reference comes back within reach.
    unreachable: Option<(Wire, T)>,
    /// Estimates at the start of the last sample and its currents, for
    /// [`Self::record_power`] to redo that sample's update with the power.
    before_b_c: T,
    before_r_c: T,
    last_current_b_a: T,
    last_current_r_a: T,
    /// Each wire's upper bound of temperature, with `thermal_uncertainty`.
    bound_b: Option<UpperBound<T>>,
    bound_r: Option<UpperBound<T>>,
    /// Each wire's latent heat booked over its present heating (`latent_stroke_rad`).
    latent_b: LatentDeficit<T>,
    latent_r: LatentDeficit<T>,
}

/// One wire's upper bound of temperature ([`ThermalBound`]): its models at
/// the measured resistance, the bound now and at the start of the last sample, °C.
#[derive(Debug, Clone, Copy, PartialEq)]
struct UpperBound<T> {
    model: ThermalBound<T>,
    temp_c: T,
    before_c: T,
}

impl<T: RealField + Copy> UpperBound<T> {
    /// Starting from `temp_c` (°C), or the warmest ambient if that is warmer:
    /// a wire at rest may be that warm.
    fn new(model: ThermalBound<T>, temp_c: T) -> Self {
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

impl<T: RealField + Copy> JointController<T> {
    /// A controller with both wires at ambient temperature.
    pub fn new(cfg: JointConfig<T>) -> Self {
        let ambient = cfg.wire.ambient_c;
        Self {
            law: match cfg.pid {
                None => Law::Dismc(Dismc::new(cfg.dismc)),
                Some(pid) => Law::Pid(Pid::new(pid)),
            },
            arbiter: Arbiter::from_valid(cfg.limits),
            temp_b_c: ambient,
            temp_r_c: ambient,
            fault: None,
            missing: 0,
            stall_count: 0,
            stall_anchor_rad: T::zero(),
            unreachable: None,
            thermal_b: cfg.thermal,
            thermal_r: cfg.thermal,
            before_b_c: ambient,
            before_r_c: ambient,
            last_current_b_a: T::zero(),
            last_current_r_a: T::zero(),
            bound_b: cfg.thermal_bound.map(|m| UpperBound::new(m, ambient)),
            bound_r: cfg.thermal_bound.map(|m| UpperBound::new(m, ambient)),
            latent_b: LatentDeficit::new(),
            latent_r: LatentDeficit::new(),
            cfg,
        }
    }

    /// The direction given up on and the angle reached there (rad), while a
    /// moving reference is out of reach (`unreachable_time_s`).
    pub fn unreachable(&self) -> Option<(Wire, T)> {
        self.unreachable
    }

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

    /// The electrical power each wire took over the last sample, as the
    /// supply reports it (W; `None` when there is no reading), called after
    /// [`Self::step`] and before the next one. With `power_feedback` on, the
    /// last sample's temperature update is redone with the measured power
    /// instead of I² R_nominal, and P / I² becomes the wire's resistance for
    /// the next samples' estimate and T_max cap. A reading that is not
    /// finite, is negative, or implies a resistance outside 0.5–2× nominal
    /// is ignored (the model's estimate stands).
    pub fn record_power(&mut self, power_b_w: Option<T>, power_r_w: Option<T>) {
        if !self.cfg.params.power_feedback {
            return;
        }
        let nominal = self.cfg.wire.resistance_ohm;
        let (lo, hi) = (
            nominal * crate::c(RESISTANCE_RANGE.0),
            nominal * crate::c(RESISTANCE_RANGE.1),
        );
        let thermal = self.cfg.thermal;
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
                *model = thermal.with_resistance(measured);
                resistance = Some(measured);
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

    /// A controller whose estimators start at the given temperatures (°C),
    /// e.g. when a wire is known to be warm. Each must be finite, at least
    /// ambient and at most T_max (when the cap is on).
    pub fn with_temperatures(
        cfg: JointConfig<T>,
        temp_b_c: T,
        temp_r_c: T,
    ) -> Result<Self, ConfigError> {
        for (temp, field) in [(temp_b_c, "temp_b_c"), (temp_r_c, "temp_r_c")] {
            check::finite(temp, field)?;
            let hi = cfg.params.max_temperature_c.unwrap_or(crate::c(1000.0));
            if temp < cfg.wire.ambient_c || temp > hi {
                return Err(ConfigError::OutOfRange {
                    field,
                    expected: "ambient_c ..= max_temperature_c",
                });
            }
        }
        let mut c = Self::new(cfg);
        c.temp_b_c = temp_b_c;
        c.temp_r_c = temp_r_c;
        c.before_b_c = temp_b_c;
        c.before_r_c = temp_r_c;
        c.bound_b = cfg.thermal_bound.map(|m| UpperBound::new(m, temp_b_c));
        c.bound_r = cfg.thermal_bound.map(|m| UpperBound::new(m, temp_r_c));
        Ok(c)
    }

    /// The configuration.
    pub fn config(&self) -> &JointConfig<T> {
        &self.cfg
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<FaultReason> {
        self.fault
    }

    /// Both estimated temperatures (SMA_B, SMA_R), °C.
    pub fn temperatures_c(&self) -> (T, T) {
        (self.temp_b_c, self.temp_r_c)
    }

    /// Both upper bounds of temperature (SMA_B, SMA_R), °C, with
    /// `thermal_uncertainty` set (`None` without).
    pub fn temperature_bounds_c(&self) -> Option<(T, T)> {
        Some((self.bound_b?.temp_c, self.bound_r?.temp_c))
    }

    /// The temperature the T_max cap acts on for `wire`, °C: the upper bound
    /// with `thermal_uncertainty`, else the estimate (the larger of the two,
    /// should the bound ever start below it).
    fn capped_temp_c(&self, wire: Wire) -> T {
        let (estimate, bound) = match wire {
            Wire::Bending => (self.temp_b_c - self.latent_b.deficit_c(), self.bound_b),
            Wire::Resetting => (self.temp_r_c - self.latent_r.deficit_c(), self.bound_r),
        };
        bound.map_or(estimate, |b| b.temp_c.max(estimate))
    }

    /// Clears a latched fault and restarts the law (temperatures are kept:
    /// the wires do not cool because the fault was cleared).
    pub fn reset(&mut self) {
        self.fault = None;
        self.missing = 0;
        self.stall_count = 0;
        self.unreachable = None;
        self.law.reset();
        self.arbiter.reset();
    }

    /// One sample: the reference now and one sample ahead (rad) and the
    /// measured angle (rad, `None` when the sensor gave nothing). With a
    /// preview configured, r_{k+1} is all it sees ahead: use
    /// [`Self::step_preview`] to give it the window.
    pub fn step(&mut self, setpoint: Setpoint<T>, measured_rad: Option<T>) -> JointOutput<T> {
        self.step_preview(setpoint.now_rad, &[setpoint.next_rad], measured_rad)
    }

    /// One sample with a window of the reference ahead: r_k (`now_rad`) and
    /// `ahead[i]` = r_{k+1+i}, rad (an empty window holds r_k). The law
    /// tracks r_k → r_{k+1}; the preview ([`crate::preview`], when
    /// configured) acts when the window holds at least its `window_samples`
    /// and reads that many. Every value read must be finite and within
    /// `angle_limit_rad`, or the reference is invalid (a latched fault).
    pub fn step_preview(
        &mut self,
        now_rad: T,
        ahead: &[T],
        measured_rad: Option<T>,
    ) -> JointOutput<T> {
        let (decision, u_requested, mode) = match self.decide(now_rad, ahead, measured_rad) {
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
        let (thermal_b, thermal_r) = (self.thermal_b, self.thermal_r);
        self.before_b_c = self.temp_b_c;
        self.before_r_c = self.temp_r_c;
        self.last_current_b_a = decision.current_b_a;
        self.last_current_r_a = decision.current_r_a;
        self.temp_b_c = thermal_b.next_c(self.temp_b_c, decision.current_b_a);
        self.temp_r_c = thermal_r.next_c(self.temp_r_c, decision.current_r_a);
        if self.cfg.latent.is_some() {
            let decay = self.cfg.thermal.decay;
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
        JointOutput {
            current_b_a: decision.current_b_a,
            current_r_a: decision.current_r_a,
            u_requested_a2: u_requested,
            u_applied_a2: decision.u_applied_a2,
            mode,
            temp_b_c: self.temp_b_c,
            temp_r_c: self.temp_r_c,
            eta_rad: self.law.eta(),
            d_hat_rad: self.law.d_hat(),
        }
    }

    /// The arbiter's decision, the request and whether it pre-heats, or the
    /// mode that keeps both off.
    fn decide(
        &mut self,
        now_rad: T,
        ahead: &[T],
        measured_rad: Option<T>,
    ) -> Result<(Decision<T>, T, bool), Mode> {
        if let Some(reason) = self.fault {
            return Err(Mode::Fault(reason));
        }
        let (preview, window) = self.checked_reference(now_rad, ahead)?;
        let next_rad = window.first().copied().unwrap_or(now_rad);
        let theta = self.checked_measurement(measured_rad)?;
        self.book_latent(theta);
        let (law_now, law_next) = self.reachable(now_rad, next_rad);
        let (aim, hold_lead) = self.hold_aim(preview, theta, law_now, window);
        let (law_now, law_next) = match aim {
            Some(aim) => (aim, aim),
            None => (law_now, law_next),
        };
        let Some(u_law) = self.law.step(theta, law_now, law_next) else {
            return Err(self.latch(FaultReason::ControlOverflow));
        };
        let ff = self.feed_forward_a2(now_rad, window);
        let u_requested = u_law + ff;
        let preheat =
            preview.and_then(|pv| self.preheat_wire(pv, u_law, hold_lead, theta, now_rad, window));
        let (request, preheating) = self.request(preheat, u_requested);
        let decision = self.arbitrate(request);
        if preheating {
            // Pre-heating stays below the band the law's model moves in: to
            // the law nothing was applied, and it restarts from the error
            // it sees when its own request calls for the new wire.
            self.law.applied(T::zero(), T::zero());
            self.stall_count = 0;
            return Ok((decision, u_requested, true));
        }
        // The law's share: what reached the wire beyond the feed-forward
        // (a wait or the cap that holds SMA_B back takes the feed-forward first).
        let own = |u: T| u - ff.min(u.max(T::zero()));
        self.law
            .applied(own(decision.u_applied_a2), own(decision.u_limited_a2));
        self.watch_stall(&decision, theta, now_rad, next_rad)?;
        Ok((decision, u_requested, false))
    }

    /// The preview (when the whole window it was configured for was given)
    /// and the part of `ahead` read, or the latched invalid-reference fault.
    fn checked_reference<'a>(
        &mut self,
        now_rad: T,
        ahead: &'a [T],
    ) -> Result<(Option<PreviewParams<T>>, &'a [T]), Mode> {
        let p = &self.cfg.params;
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
    fn checked_measurement(&mut self, measured_rad: Option<T>) -> Result<T, Mode> {
        let p = &self.cfg.params;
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

    /// Books the latent heat the motion to `theta` (rad) shows for each wire
    /// heated over the last sample (`latent_stroke_rad`).
    fn book_latent(&mut self, theta: T) {
        if let Some((per_rad, whole_c)) = self.cfg.latent {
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

    /// The wire the preview calls for ahead of the law (and its pre-heat
    /// target, °C), given the law's request `u_law` (A²) and the look-ahead
    /// the aim computed, if any.
    fn preheat_wire(
        &self,
        pv: PreviewParams<T>,
        u_law: T,
        hold_lead: Option<(T, T, u32)>,
        theta: T,
        now_rad: T,
        window: &[T],
    ) -> Option<(Wire, Option<T>)> {
        let p = &self.cfg.params;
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
                &self.cfg.thermal,
                p.max_current_a,
                active_c,
                coming_c,
                p.interlock_threshold_c,
                self.cfg.wire.austenite_finish_c,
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
    fn request(&self, preheat: Option<(Wire, Option<T>)>, u_requested: T) -> (T, bool) {
        let p = &self.cfg.params;
        let wired = p.resetting_wire;
        // A wire already at its pre-heat target is left to the law: pre-heating
        // only ever adds heat ahead of the law, it never holds a wire back.
        let (request, preheating) = match preheat
            .filter(|(wire, _)| wired || *wire == Wire::Bending)
            .map(|(wire, target_c)| {
                // Without an SMA_R no cold antagonist holds the joint while SMA_B
                // pre-heats, and nothing could undo the bend: only to A_s.
                let onset_c = self.cfg.wire.austenite_start_c;
                let target_c = if wired {
                    target_c
                } else {
                    Some(target_c.map_or(onset_c, |t| t.min(onset_c)))
                };
                self.preheat_request(wire, target_c)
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

    /// The arbiter's decision on `request` (A²), each wire's T_max cap on its
    /// estimate less the latent heat booked (and on its bound, when configured).
    fn arbitrate(&mut self, request: T) -> Decision<T> {
        let (est_b, est_r) = (self.temp_b_c, self.temp_r_c);
        let (model_b, model_r) = (&self.thermal_b, &self.thermal_r);
        let (bound_b, bound_r) = (&self.bound_b, &self.bound_r);
        let (latent_b, latent_r) = (self.latent_b.deficit_c(), self.latent_r.deficit_c());
        self.arbiter
            .decide_with_cap(request, est_b, est_r, |wire, t_max| {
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

    /// The stall count, giving up an unreachable reference, and the stall
    /// fault (latched), after `decision` at the angle `theta` (rad).
    fn watch_stall(
        &mut self,
        decision: &Decision<T>,
        theta: T,
        now_rad: T,
        next_rad: T,
    ) -> Result<(), Mode> {
        let p = &self.cfg.params;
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
            self.cfg.unreachable_samples,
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
        if self.cfg.params.stall_detection && self.stall_count >= self.cfg.stall_samples {
            return Err(self.latch(FaultReason::Stall));
        }
        Ok(())
    }

    /// With the interlock and the preview: the level to aim at before a
    /// scheduled wait ([`PreviewParams::hold_aim`]); the hotter wire is the
    /// active one. Also the look-ahead it computed, with the two estimates
    /// it was for (hotter, colder; °C).
    fn hold_aim(
        &self,
        preview: Option<PreviewParams<T>>,
        theta: T,
        now_rad: T,
        window: &[T],
    ) -> (Option<T>, Option<(T, T, u32)>) {
        let p = &self.cfg.params;
        let (Some(pv), Some(_)) = (preview, p.interlock_threshold_c) else {
            return (None, None);
        };
        let (active, hot_c, cold_c) = if self.temp_b_c >= self.temp_r_c {
            (Wire::Bending, self.temp_b_c, self.temp_r_c)
        } else {
            (Wire::Resetting, self.temp_r_c, self.temp_b_c)
        };
        let lead = pv.lead_samples(
            &self.cfg.thermal,
            p.max_current_a,
            hot_c,
            cold_c,
            p.interlock_threshold_c,
            self.cfg.wire.austenite_finish_c,
        );
        (
            pv.hold_aim(theta, now_rad, window, lead, active),
            Some((hot_c, cold_c, lead)),
        )
    }

    /// The reference the law tracks: within `reachable_range_rad`, and
    /// clamped at the angle reached in a direction given up on (cleared once
    /// the reference is back within reach).
    fn reachable(&mut self, now_rad: T, next_rad: T) -> (T, T) {
        let (mut now, mut next) = match self.cfg.params.reachable_range_rad {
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

    /// The feed-forward I² for SMA_B (A², ≥ 0; 0 when off): the reference
    /// `feed_forward_s` ahead (or the last of `ahead` if shorter) as a
    /// temperature on Eq. 11, and the constant I² that brings the estimate
    /// there over that horizon on the thermal model.
    #[inline]
    fn feed_forward_a2(&self, now_rad: T, ahead: &[T]) -> T {
        let p = &self.cfg.params;
        let Some((n_samples, decay_n)) = self.cfg.feed_forward else {
            return T::zero();
        };
        let Some(&target) = ahead
            .get(..(n_samples as usize).min(ahead.len()))
            .and_then(<[T]>::last)
        else {
            return T::zero();
        };
        let plant = &self.cfg.plant;
        if !(target > T::zero() && target > now_rad) {
            return T::zero();
        }
        let x = (T::one() - target / plant.stroke_rad)
            .max(-T::one())
            .min(T::one());
        let wire = &self.cfg.wire;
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
    fn preheat_request(&self, wire: Wire, target_c: Option<T>) -> T {
        let max_u = self.cfg.params.max_current_a * self.cfg.params.max_current_a;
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

    fn latch(&mut self, reason: FaultReason) -> Mode {
        self.fault = Some(reason);
        Mode::Fault(reason)
    }
}

/// The law inside a joint controller (flat dispatch, no trait).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Law<T> {
    Dismc(Dismc<T, 1, 1>),
    Pid(Pid<T>),
}

impl<T: RealField + Copy> Law<T> {
    fn step(&mut self, theta: T, r_now: T, r_next: T) -> Option<T> {
        match self {
            Self::Dismc(l) => l
                .step(
                    &Vector1::new(theta),
                    &Vector1::new(r_now),
                    &Vector1::new(r_next),
                )
                .ok()
                .map(|s| s.u.x),
            Self::Pid(l) => l.step(theta, r_now, r_next),
        }
    }
    #[inline]
    fn applied(&mut self, applied: T, limited: T) {
        match self {
            Self::Dismc(l) => l.applied(&Vector1::new(applied), &Vector1::new(limited)),
            Self::Pid(l) => l.applied(limited),
        }
    }
    fn hold(&mut self) {
        match self {
            Self::Dismc(l) => l.hold(),
            Self::Pid(l) => l.hold(),
        }
    }
    fn reset(&mut self) {
        match self {
            Self::Dismc(l) => l.reset(),
            Self::Pid(l) => l.reset(),
        }
    }
    /// η for the DISMC, 0 for the PID.
    fn eta(&self) -> T {
        match self {
            Self::Dismc(l) => l.eta().x,
            Self::Pid(_) => T::zero(),
        }
    }
    /// d̂ for the DISMC, 0 for the PID.
    fn d_hat(&self) -> T {
        match self {
            Self::Dismc(l) => l.d_hat().x,
            Self::Pid(_) => T::zero(),
        }
    }
}
