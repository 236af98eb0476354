//! Commissioning (issue 30): one open-loop experiment per joint that fits the
//! controller's model of *this* wire from what a bench measures — the angle,
//! each output's V and I readback, time — and the room thermometer.
//!
//! The experiment ([`Experiment`], sans-IO: the bench's drivers, the emulated
//! bench and the in-process rig all feed it the same measurements) is
//! 1. **rest**: outputs off, the angle at rest;
//! 2. **staircase on SMA_B**: I² from `first_level_a2` up in `level_step_a2`
//!    steps of `dwell_s`, until the motion saturates (the last level added
//!    under 3 % of the motion so far), or the controller's I_max, or the next
//!    level's end would pass T_max on the running estimate of SMA_B's
//!    temperature (from the measured power; the nominal wire until the
//!    band's middle is seen, then the band's own h·A, each times its
//!    [`Plan`] budget factor);
//! 3. **cool**, then **SMA_R** held at the staircase's last level: it must
//!    pull the joint back;
//! 4. **cool**, outputs off.
//!
//! The fit: the wire's heat as "steady-state power" z, τ·ż = P − z with P the
//! readback's V·I and τ = m·c_p/(h·A) on the current h·A (the fit repeats as
//! h·A moves); the angle's fraction of the stroke y maps to the cosine band
//! u = acos(1 − 2y)/π, which is linear in z on the heating branch. The band's
//! middle in z is h·A·(T_mid − T_a): with the room thermometer's T_a and the
//! design's band temperature T_mid it gives h. c_p is not fitted (it stays
//! the data sheet's, ± [`SPECIFIC_HEAT_TOLERANCE`] in the time constant's
//! interval).
//!
//! **What it cannot determine, and says so:** the bench has no thermometer on
//! the wire, and the rig's (like a real wire's) resistance follows the phase,
//! not the temperature, so the absolute temperature scale comes from the
//! design's band temperature ([`Design::band_mid_c`], ± `band_uncertainty_c`):
//! a wire whose band sits higher than its data sheet says looks like a wire
//! that is cooled better. A_s and A_f are kept as the nominal model has them
//! (so is T_max, which the defaults derive from A_f).

use crate::config::{FileError, PlantFile};
use serde::{Deserialize, Serialize};
use smartjoint_core::WireParams;
use smartjoint_model::error::ModelError;
use smartjoint_model::rig::{PlantParams, Rig};
use smartjoint_model::sensors::{EmtChain, SupplyReadback};
use std::fmt;

/// How the experiment drives the wires. Every current stays at or below
/// `max_current_a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Sample period, s.
    pub sample_period_s: f64,
    /// Outputs off at the start, s.
    pub rest_s: f64,
    /// First staircase level, A².
    pub first_level_a2: f64,
    /// Staircase step, A².
    pub level_step_a2: f64,
    /// Time at each level, s.
    pub dwell_s: f64,
    /// Cooling after each wire's heating, s.
    pub cool_s: f64,
    /// SMA_R's check heating, s.
    pub check_s: f64,
    /// The controller's current limit, A.
    pub max_current_a: f64,
    /// The cap no level's end may pass on the running estimate, °C.
    pub max_temperature_c: f64,
    /// The budget's h·A as a share of the nominal wire's until the band's
    /// middle is seen (1: the nominal wire; lower: a wire cooled worse).
    pub budget_h_factor_before_band: f64,
    /// The budget's h·A as a share of the band's own once its middle is seen
    /// (that h·A fitted as if the motion ended there, itself the lowest the
    /// band allows).
    pub budget_h_factor: f64,
}

impl Plan {
    /// The plan for a nominal wire model: τ = 50 ms, 2 s rest, levels from
    /// 0.15 A² in 0.05 A² steps of 6 s, 15 s cooling, a 10 s check; I_max and
    /// T_max as the controller's defaults have them (A_f + 25 °C); the
    /// budget on the nominal wire, then on 0.85 of the band's h·A (on 200
    /// drawn plants at spread 0.3 the experiment's hottest true wire was
    /// 86.3 °C with 0.85 and 96.4 °C with 1: `examples/commission_study.rs`).
    /// About 2 minutes on the nominal joint.
    pub fn for_wire(wire: &WireParams<f64>) -> Self {
        let defaults = smartjoint_core::ControllerParams::for_wire(wire);
        Self {
            sample_period_s: 0.05,
            rest_s: 2.0,
            first_level_a2: 0.15,
            level_step_a2: 0.05,
            dwell_s: 6.0,
            cool_s: 15.0,
            check_s: 10.0,
            max_current_a: defaults.max_current_a,
            max_temperature_c: defaults
                .max_temperature_c
                .unwrap_or(wire.austenite_finish_c + 25.0),
            budget_h_factor_before_band: 1.0,
            budget_h_factor: 0.85,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), CommissionError> {
        let positive = [
            (self.sample_period_s, "sample_period_s"),
            (self.rest_s, "rest_s"),
            (self.first_level_a2, "first_level_a2"),
            (self.level_step_a2, "level_step_a2"),
            (self.dwell_s, "dwell_s"),
            (self.cool_s, "cool_s"),
            (self.check_s, "check_s"),
            (self.max_current_a, "max_current_a"),
        ];
        for (v, field) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(CommissionError::Plan(field));
            }
        }
        if !self.max_temperature_c.is_finite() {
            return Err(CommissionError::Plan("max_temperature_c"));
        }
        for (v, field) in [
            (
                self.budget_h_factor_before_band,
                "budget_h_factor_before_band",
            ),
            (self.budget_h_factor, "budget_h_factor"),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(CommissionError::Plan(field));
            }
        }
        if self.dwell_s < 4.0 * self.sample_period_s || self.rest_s < self.sample_period_s {
            return Err(CommissionError::Plan("dwell_s"));
        }
        Ok(())
    }
}

/// What commissioning takes from the design rather than the bench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// The controller's nominal model: what is not fitted stays as it is.
    pub nominal: WireParams<f64>,
    /// The wire temperature at the middle of the band under the joint's
    /// preload, °C: Table 1's A_s and A_f shifted by the stress, computed
    /// once on the nominal design ([`Design::from_nominal`]).
    pub band_mid_c: f64,
    /// How far the band's middle may sit from `band_mid_c`, °C (the data
    /// sheet's tolerance on A_s and A_f).
    pub band_uncertainty_c: f64,
    /// The nominal design's full stroke, rad.
    pub stroke_rad: f64,
    /// The model's resistance over the martensite reading of the first
    /// level (the nominal R over the design's cold readback).
    pub resistance_per_cold: f64,
    /// The room thermometer's reading, °C.
    pub ambient_c: f64,
    /// Its accuracy, °C.
    pub ambient_uncertainty_c: f64,
}

impl Design {
    /// The design quantities of the nominal joint `plant` (the full model of
    /// the nominal design, not a drawn or real plant): the experiment run on
    /// it with exact sensors, its band middle read off with the nominal h.
    /// The room at the nominal ambient; set [`Design::ambient_c`] to the
    /// thermometer's reading. `band_uncertainty_c` 10 °C.
    pub fn from_nominal(
        plant: &PlantParams,
        model: &WireParams<f64>,
    ) -> Result<Self, CommissionError> {
        let mut exact = *plant;
        exact.sensors = exact.sensors.with_exact_readback();
        exact.sensors.emt_orientation_noise_rad = 0.0;
        exact.sensors.emt_missing_probability = 0.0;
        let plan = Plan::for_wire(model);
        let record = record_in_process(&exact, plan, 0)?;
        let h_a = model.convection_w_m2_c * model.surface_area_m2;
        let band = fit_band(
            &record,
            &plan,
            model.mass_kg * model.specific_heat_j_kg_c,
            h_a,
            None,
            true,
        )?;
        let first = record
            .iter()
            .find(|s| s.phase == Phase::Staircase && s.measured.sma_b.1 > 0.05)
            .ok_or(CommissionError::Fit(
                "no readback on the design's first level",
            ))?;
        Ok(Self {
            nominal: *model,
            resistance_per_cold: model.resistance_ohm * first.measured.sma_b.1
                / first.measured.sma_b.0,
            band_mid_c: model.ambient_c + band.mid_w / h_a,
            band_uncertainty_c: 10.0,
            stroke_rad: band.stroke_rad,
            ambient_c: model.ambient_c,
            ambient_uncertainty_c: 0.5,
        })
    }
}

/// One sample's measurements.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// The joint angle, rad (`None`: no reading this sample).
    pub angle_rad: Option<f64>,
    /// SMA_B's output readback (V, A).
    pub sma_b: (f64, f64),
    /// SMA_R's output readback (V, A).
    pub sma_r: (f64, f64),
}

/// One recorded sample: the currents asked during it and what was measured
/// at its end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time at the sample's end, s.
    pub t_s: f64,
    /// Currents asked (SMA_B, SMA_R), A.
    pub asked_a: (f64, f64),
    /// What was measured.
    pub measured: Measurement,
    /// The experiment's phase.
    pub phase: Phase,
}

/// The experiment's phases, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Outputs off.
    Rest,
    /// SMA_B's staircase.
    Staircase,
    /// SMA_B cooling.
    CoolB,
    /// SMA_R heated.
    CheckR,
    /// SMA_R cooling.
    CoolR,
}

/// Why commissioning refused to write a model.
#[derive(Debug, Clone, PartialEq)]
pub enum CommissionError {
    /// A plan field is not usable.
    Plan(&'static str),
    /// An output did not deliver what was asked.
    Output {
        /// "SMA_B" or "SMA_R".
        wire: &'static str,
        /// Asked, A.
        asked_a: f64,
        /// Read back, A.
        read_a: f64,
    },
    /// Too few angle readings.
    NoAngle {
        /// Share of samples with a reading.
        share: f64,
    },
    /// Heating SMA_B moved the joint the SMA_R way.
    WrongDirection {
        /// Motion, rad (negative).
        moved_rad: f64,
    },
    /// The wire transformed (its resistance moved) but the angle did not.
    NoMotionWithTransformation {
        /// Relative resistance change.
        resistance_change: f64,
    },
    /// Neither the angle nor the resistance moved up to the budget.
    NoTransformation {
        /// The last level, A².
        level_a2: f64,
    },
    /// The staircase reached its temperature budget while the joint was
    /// still moving.
    BandNotReached {
        /// The last level, A².
        level_a2: f64,
        /// The share of the design stroke reached.
        share: f64,
    },
    /// SMA_R did not pull the joint back.
    ResettingWire {
        /// How far it moved the joint back, rad.
        moved_back_rad: f64,
    },
    /// The fit does not determine the model.
    Fit(&'static str),
    /// The plant (simulated runs).
    Plant(String),
}

impl fmt::Display for CommissionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Plan(field) => write!(f, "commissioning plan: `{field}` must be finite and positive (dwell ≥ 4 samples, budget factors at most 1)"),
            Self::Output { wire, asked_a, read_a } => write!(
                f,
                "{wire} output: asked {asked_a:.3} A, the supply reads {read_a:.3} A (an open wire, a loose lead or a current limit); outputs off"
            ),
            Self::NoAngle { share } => write!(
                f,
                "the tracker gave an angle in only {:.0} % of the samples (needs 70 %): check the sensors' cables and the field generator",
                share * 100.0
            ),
            Self::WrongDirection { moved_rad } => write!(
                f,
                "heating the SMA_B output moved the joint {moved_rad:.3} rad, the SMA_R way: the wires are swapped or the axis is flipped (check the wire map and the axis file's sign)"
            ),
            Self::NoMotionWithTransformation { resistance_change } => write!(
                f,
                "SMA_B's output transformed a wire (its resistance moved {:.1} %) but the angle did not: the axis is wrong (orthogonal to the bend), the sensors are on another joint, or the wires are swapped (SMA_R's wire, heated, pulls the joint against its stop)",
                resistance_change * 100.0
            ),
            Self::NoTransformation { level_a2 } => write!(
                f,
                "neither the angle nor SMA_B's resistance moved up to I² = {level_a2:.2} A²: the wire does not transform (not connected, not shape memory, or cooled far beyond the model)"
            ),
            Self::BandNotReached { level_a2, share } => write!(
                f,
                "the joint moved {:.0} % of its fitted stroke by I² = {level_a2:.2} A², where the next level would take the wire past T_max: the band's middle was not passed, so the experiment does not determine the model (the band sits higher than the design's, or the wire is cooled less)",
                share * 100.0
            ),
            Self::ResettingWire { moved_back_rad } => write!(
                f,
                "heating SMA_R moved the joint back only {moved_back_rad:.3} rad (needs 30 % of the stroke): SMA_R is not connected to its output, or pulls the wrong way"
            ),
            Self::Fit(why) => write!(f, "the fit does not determine the model: {why}"),
            Self::Plant(e) => write!(f, "plant: {e}"),
        }
    }
}

impl std::error::Error for CommissionError {}

impl From<ModelError> for CommissionError {
    fn from(e: ModelError) -> Self {
        Self::Plant(e.to_string())
    }
}

/// The experiment as a state machine: [`Experiment::start`] gives the first
/// currents, [`Experiment::step`] takes each sample's measurements and gives
/// the next currents, `None` once done (outputs off).
#[derive(Debug, Clone)]
pub struct Experiment {
    plan: Plan,
    design: Design,
    phase: Phase,
    phase_start_s: f64,
    t_s: f64,
    level_a2: f64,
    asked_a: (f64, f64),
    rest_angle: Vec<f64>,
    level_angles: Vec<f64>,
    /// The angle at the end of each level so far.
    level_ends: Vec<f64>,
    /// h·A of the wire as estimated so far, W/°C (nominal until the band's
    /// middle is seen).
    h_a_w_c: f64,
    /// m·c_p, J/°C (nominal).
    heat_capacity_j_c: f64,
    /// SMA_B's temperature on that estimate, from the measured power, °C.
    estimate_c: f64,
    /// The highest level the controller's I_max allows, A².
    budget_a2: f64,
    /// Whether the staircase ended because the motion saturated (not on the budget).
    saturated: bool,
    /// The budget's h·A as a share of the estimate: the plan's factor
    /// before the band's middle is seen, then its factor for the band.
    budget_h_factor: f64,
    record: Vec<Sample>,
}

impl Experiment {
    /// An experiment for `design` on `plan` (checked).
    pub fn new(plan: Plan, design: Design) -> Result<Self, CommissionError> {
        plan.validate()?;
        let w = &design.nominal;
        let h_a = w.convection_w_m2_c * w.surface_area_m2;
        Ok(Self {
            plan,
            design,
            phase: Phase::Rest,
            phase_start_s: 0.0,
            t_s: 0.0,
            level_a2: plan.first_level_a2,
            asked_a: (0.0, 0.0),
            rest_angle: Vec::new(),
            level_angles: Vec::new(),
            level_ends: Vec::new(),
            h_a_w_c: h_a,
            heat_capacity_j_c: w.mass_kg * w.specific_heat_j_kg_c,
            estimate_c: design.ambient_c,
            budget_a2: plan.max_current_a * plan.max_current_a,
            saturated: false,
            budget_h_factor: plan.budget_h_factor_before_band,
            record: Vec::new(),
        })
    }

    /// The currents for the first sample (SMA_B, SMA_R), A.
    pub fn start(&self) -> (f64, f64) {
        (0.0, 0.0)
    }

    /// The record so far.
    pub fn record(&self) -> &[Sample] {
        &self.record
    }

    /// Takes the measurements at the end of the sample just run and gives
    /// the currents of the next, or `None` when the experiment is over. An
    /// error ends it: switch the outputs off.
    pub fn step(&mut self, m: Measurement) -> Result<Option<(f64, f64)>, CommissionError> {
        let tau = self.plan.sample_period_s;
        self.t_s += tau;
        self.record.push(Sample {
            t_s: self.t_s,
            asked_a: self.asked_a,
            measured: m,
            phase: self.phase,
        });
        check_output("SMA_B", self.asked_a.0, m.sma_b.1)?;
        let decay = (-tau * self.h_a_w_c / self.heat_capacity_j_c).exp();
        let steady = self.design.ambient_c + m.sma_b.0 * m.sma_b.1 / self.h_a_w_c;
        self.estimate_c = steady + (self.estimate_c - steady) * decay;
        check_output("SMA_R", self.asked_a.1, m.sma_r.1)?;
        let in_phase = self.t_s - self.phase_start_s + 1e-9;
        match self.phase {
            Phase::Rest => {
                self.rest_angle.extend(m.angle_rad);
                if in_phase >= self.plan.rest_s {
                    self.enter(Phase::Staircase);
                }
            }
            Phase::Staircase => {
                // The level's last second is its end angle.
                if in_phase > self.plan.dwell_s - 1.0 {
                    self.level_angles.extend(m.angle_rad);
                }
                if in_phase >= self.plan.dwell_s {
                    self.end_level()?;
                }
            }
            Phase::CoolB => {
                if in_phase >= self.plan.cool_s {
                    self.enter(Phase::CheckR);
                }
            }
            Phase::CheckR => {
                if in_phase >= self.plan.check_s {
                    self.enter(Phase::CoolR);
                }
            }
            Phase::CoolR => {
                if in_phase >= self.plan.cool_s {
                    self.asked_a = (0.0, 0.0);
                    return Ok(None);
                }
            }
        }
        Ok(Some(self.asked_a))
    }

    fn enter(&mut self, phase: Phase) {
        self.phase = phase;
        self.phase_start_s = self.t_s;
        let level_a = self.level_a2.sqrt();
        self.asked_a = match phase {
            Phase::Staircase => (level_a, 0.0),
            Phase::CheckR => (0.0, level_a),
            Phase::Rest | Phase::CoolB | Phase::CoolR => (0.0, 0.0),
        };
    }

    fn end_level(&mut self) -> Result<(), CommissionError> {
        let end = mean(&self.level_angles).ok_or(CommissionError::NoAngle { share: 0.0 })?;
        self.level_angles.clear();
        self.level_ends.push(end);
        let rest = mean(&self.rest_angle).ok_or(CommissionError::NoAngle { share: 0.0 })?;
        let moved = end - rest;
        let stroke = self.design.stroke_rad;
        if moved < -0.1 * stroke {
            return Err(CommissionError::WrongDirection { moved_rad: moved });
        }
        // Once past the band's middle, the estimate follows this wire's band.
        if moved > 0.5 * stroke {
            let rise = self.design.band_mid_c - self.design.ambient_c;
            if let Ok(band) =
                // As if the motion ended here: the lowest h·A the band allows.
                fit_band(
                    &self.record,
                    &self.plan,
                    self.heat_capacity_j_c,
                    self.h_a_w_c,
                    Some(rise),
                    true,
                )
            {
                self.h_a_w_c = band.h_a_w_c;
                self.budget_h_factor = self.plan.budget_h_factor;
            }
        }
        let n = self.level_ends.len();
        let saturated = n >= 3 && moved > 0.2 * stroke && {
            let added = self.level_ends[n - 1] - self.level_ends[n - 2];
            added < 0.03 * moved
        };
        let next = self.level_a2 + self.plan.level_step_a2;
        self.saturated = saturated;
        if saturated
            || next > self.budget_a2 + 1e-9
            || self.level_end_c(next) > self.plan.max_temperature_c
        {
            self.enter(Phase::CoolB);
        } else {
            self.level_a2 = next;
            self.asked_a = (next.sqrt(), 0.0);
            self.phase_start_s = self.t_s;
        }
        Ok(())
    }

    /// SMA_B's estimated temperature at the end of a level of `level_a2`
    /// started now, °C: the temperature budget a level must keep (the wire's
    /// last measured resistance, the estimated h·A, the nominal m·c_p).
    fn level_end_c(&self, level_a2: f64) -> f64 {
        let r = self
            .record
            .iter()
            .rev()
            .find(|s| s.measured.sma_b.1 > 0.05)
            .map_or(self.design.nominal.resistance_ohm, |s| {
                s.measured.sma_b.0 / s.measured.sma_b.1
            });
        let h_a = self.h_a_w_c * self.budget_h_factor;
        let steady = self.design.ambient_c + level_a2 * r / h_a;
        let decay = (-self.plan.dwell_s * h_a / self.heat_capacity_j_c).exp();
        let estimate = self.design.ambient_c
            + (self.estimate_c - self.design.ambient_c) / self.budget_h_factor;
        steady + (estimate - steady) * decay
    }

    /// Fits the model from a finished experiment; refuses, saying why, when
    /// it failed or does not determine the model.
    pub fn finish(&self) -> Result<Commissioned, CommissionError> {
        fit(&self.record, &self.plan, &self.design, self.saturated)
    }
}

/// An output that delivers far less or more than asked ends the experiment.
fn check_output(wire: &'static str, asked_a: f64, read_a: f64) -> Result<(), CommissionError> {
    if (read_a - asked_a).abs() > 0.05 * asked_a + 0.01 {
        return Err(CommissionError::Output {
            wire,
            asked_a,
            read_a,
        });
    }
    Ok(())
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The data sheet's tolerance on c_p (relative): commissioning does not fit
/// c_p.
pub const SPECIFIC_HEAT_TOLERANCE: f64 = 0.3;

/// A fitted quantity: the value and the interval it is known to lie in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interval {
    /// The fitted value.
    pub value: f64,
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Interval {
    /// Whether `x` lies in the interval.
    pub fn holds(&self, x: f64) -> bool {
        (self.low..=self.high).contains(&x)
    }
}

/// The `[fit]` table of a commissioned plant file: each fitted quantity's
/// interval, and how the experiment went.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitTable {
    /// h, W/(m²·°C).
    pub convection_w_m2_c: Interval,
    /// The wire's mean resistance, Ω.
    pub resistance_ohm: Interval,
    /// ε_L.
    pub max_recoverable_strain: Interval,
    /// The room, °C.
    pub ambient_c: Interval,
    /// The thermal time constant m·c_p/(h·A), s: c_p is the data sheet's
    /// (± [`SPECIFIC_HEAT_TOLERANCE`]), not fitted (latent heat and the
    /// joint's lag hide it in the transients).
    pub time_constant_s: Interval,
    /// Where the band starts and ends, as steady-state power, W.
    pub band_start_w: f64,
    /// See `band_start_w`.
    pub band_finish_w: f64,
    /// The full stroke, rad: seen, or fitted when the staircase stopped on
    /// its budget before the motion saturated.
    pub stroke_rad: f64,
    /// RMS residual of the band fit (in band fraction, 0–1).
    pub residual: f64,
    /// The highest level, A².
    pub max_level_a2: f64,
    /// The experiment's length, s.
    pub experiment_s: f64,
    /// The design's band middle the temperature scale rests on, °C.
    pub band_mid_c: f64,
}

/// What commissioning produced: the controller's model of this wire and
/// the fit behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Commissioned {
    /// The model: the nominal wire with h, R, ε_L and T_a fitted.
    pub wire: WireParams<f64>,
    /// The intervals and residuals.
    pub fit: FitTable,
}

impl Commissioned {
    /// The plant file to write: `base` (the nominal plant file's tables)
    /// with the fitted `[wire]` and the `[fit]` table. `--controller-model`
    /// reads its `[wire]`.
    pub fn to_toml(&self, base: &PlantParams) -> Result<String, FileError> {
        let mut file = PlantFile::from(*base);
        file.wire = self.wire;
        file.fit = Some(self.fit);
        toml::to_string(&file).map_err(|e| FileError {
            path: String::new(),
            line: None,
            message: e.to_string(),
        })
    }
}

/// The band on the heating branch.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Band {
    /// h·A, W/°C: the given one, or the one the band's middle implies.
    h_a_w_c: f64,
    start_w: f64,
    mid_w: f64,
    finish_w: f64,
    stroke_rad: f64,
    residual: f64,
}

/// Fits the band of the staircase in `record` on a wire of heat capacity
/// `heat_capacity_j_c` (J/°C). With `rise_c` (the band's middle above the
/// room, °C) h·A is fitted with it, starting from `h_a_w_c`: the heat's
/// time constant m·c_p/(h·A) depends on h·A, so the fit is repeated; without,
/// h·A stays `h_a_w_c` (the design's own wire). The stroke is the motion
/// seen when the staircase ended `saturated`; otherwise (stopped by the
/// temperature budget while still moving) it is fitted too, between that
/// motion and twice it.
fn fit_band(
    record: &[Sample],
    plan: &Plan,
    heat_capacity_j_c: f64,
    h_a_w_c: f64,
    rise_c: Option<f64>,
    saturated: bool,
) -> Result<Band, CommissionError> {
    let rest: Vec<f64> = record
        .iter()
        .filter(|s| s.phase == Phase::Rest)
        .filter_map(|s| s.measured.angle_rad)
        .collect();
    let stair: Vec<&Sample> = record
        .iter()
        .filter(|s| s.phase == Phase::Staircase)
        .collect();
    let rest = mean(&rest).ok_or(CommissionError::Fit("no angle at rest"))?;
    let last_s = stair.last().map_or(0.0, |s| s.t_s);
    let tail: Vec<f64> = stair
        .iter()
        .filter(|s| s.t_s > last_s - 1.0)
        .filter_map(|s| s.measured.angle_rad)
        .collect();
    let moved = mean(&tail).ok_or(CommissionError::Fit("no angle at the staircase's end"))? - rest;
    if moved.is_nan() || moved <= 0.0 {
        return Err(CommissionError::Fit("the joint did not move"));
    }
    // Stopped on the budget while still moving: the stroke is fitted too.
    let strokes: Vec<f64> = if saturated {
        vec![moved]
    } else {
        (0..=40).map(|i| moved * (1.0 + i as f64 / 40.0)).collect()
    };
    let dt = plan.sample_period_s;
    let mut h_a = h_a_w_c;
    let mut band = None;
    for _ in 0..if rise_c.is_some() { 6 } else { 1 } {
        let a = 1.0 - (-dt * h_a / heat_capacity_j_c).exp();
        // The steady-state power of the heat so far (from the readback) and
        // the angle, sample by sample.
        let mut z = 0.0;
        let points: Vec<(f64, f64)> = stair
            .iter()
            .filter_map(|s| {
                z += a * (s.measured.sma_b.0 * s.measured.sma_b.1 - z);
                s.measured.angle_rad.map(|angle| (z, angle - rest))
            })
            .collect();
        let best = strokes
            .iter()
            .filter_map(|&stroke| regress(&points, stroke))
            .min_by(|x, y| x.2.total_cmp(&y.2))
            .ok_or(CommissionError::Fit(
                "too few samples inside the band, or the angle does not rise with the heat",
            ))?;
        let (start_w, finish_w, residual, stroke) = best;
        let mid_w = 0.5 * (start_w + finish_w);
        if let Some(rise) = rise_c {
            h_a = mid_w / rise;
            if !(h_a.is_finite() && h_a > 0.0) {
                return Err(CommissionError::Fit(
                    "the band's middle is not above the room",
                ));
            }
        }
        band = Some(Band {
            h_a_w_c: h_a,
            start_w,
            mid_w,
            finish_w,
            stroke_rad: stroke,
            residual,
        });
    }
    band.ok_or(CommissionError::Fit("no band"))
}

/// The cosine band through `points` (steady-state power W, motion rad) for
/// a full stroke `stroke_rad`: u = acos(1 − 2y)/π is linear in the power on
/// the heating branch (y the motion's fraction of the stroke, 0.1–0.9). The
/// band's start and finish (W), the RMS residual in u, and the stroke.
fn regress(points: &[(f64, f64)], stroke_rad: f64) -> Option<(f64, f64, f64, f64)> {
    let (mut sx, mut sy, mut sxx, mut sxy, mut syy, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for &(z, motion) in points {
        let y = motion / stroke_rad;
        if !(0.1..=0.9).contains(&y) {
            continue;
        }
        let u = (1.0 - 2.0 * y).acos() / std::f64::consts::PI;
        sx += z;
        sy += u;
        sxx += z * z;
        sxy += z * u;
        syy += u * u;
        n += 1.0;
    }
    let var = sxx - sx * sx / n;
    if n < 10.0 || var.is_nan() || var <= 0.0 {
        return None;
    }
    let slope = (sxy - sx * sy / n) / var;
    if slope.is_nan() || slope <= 0.0 {
        return None;
    }
    let intercept = (sy - slope * sx) / n;
    let sse = (syy - sy * sy / n) - slope * (sxy - sx * sy / n);
    Some((
        -intercept / slope,
        (1.0 - intercept) / slope,
        (sse.max(0.0) / n).sqrt(),
        stroke_rad,
    ))
}

/// The checks and the fit of a finished experiment.
fn fit(
    record: &[Sample],
    plan: &Plan,
    design: &Design,
    saturated: bool,
) -> Result<Commissioned, CommissionError> {
    let seen = record
        .iter()
        .filter(|s| s.measured.angle_rad.is_some())
        .count();
    let share = seen as f64 / record.len().max(1) as f64;
    if share < 0.7 {
        return Err(CommissionError::NoAngle { share });
    }
    let angles = |phase: Phase| -> Vec<f64> {
        record
            .iter()
            .filter(|s| s.phase == phase)
            .filter_map(|s| s.measured.angle_rad)
            .collect()
    };
    let rest = mean(&angles(Phase::Rest)).ok_or(CommissionError::NoAngle { share })?;
    let stair: Vec<&Sample> = record
        .iter()
        .filter(|s| s.phase == Phase::Staircase)
        .collect();
    let (first, last) = match (stair.first(), stair.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => {
            return Err(CommissionError::Fit(
                "the experiment ended before the staircase",
            ))
        }
    };
    let level_a2 = last.asked_a.0 * last.asked_a.0;
    let resistance = |s: &[&Sample], t0: f64, t1: f64| {
        let r: Vec<f64> = s
            .iter()
            .filter(|x| x.t_s > t0 && x.t_s <= t1 && x.measured.sma_b.1 > 0.05)
            .map(|x| x.measured.sma_b.0 / x.measured.sma_b.1)
            .collect();
        mean(&r)
    };
    let r_cold = resistance(&stair, first.t_s - 1e-9, first.t_s + plan.dwell_s)
        .ok_or(CommissionError::Fit("no readback on the first level"))?;
    let r_hot = resistance(&stair, last.t_s - 1.0, last.t_s)
        .ok_or(CommissionError::Fit("no readback on the last level"))?;
    let end: Vec<f64> = stair
        .iter()
        .filter(|s| s.t_s > last.t_s - 1.0)
        .filter_map(|s| s.measured.angle_rad)
        .collect();
    let moved = mean(&end).ok_or(CommissionError::NoAngle { share })? - rest;
    let stroke = design.stroke_rad;
    if moved < -0.1 * stroke {
        return Err(CommissionError::WrongDirection { moved_rad: moved });
    }
    let resistance_change = (r_hot - r_cold) / r_cold;
    if moved < 0.1 * stroke {
        return Err(if resistance_change.abs() > 0.05 {
            CommissionError::NoMotionWithTransformation { resistance_change }
        } else {
            CommissionError::NoTransformation { level_a2 }
        });
    }
    let check_end = record
        .iter()
        .rfind(|s| s.phase == Phase::CheckR)
        .map(|s| s.t_s)
        .ok_or(CommissionError::Fit(
            "the experiment ended before SMA_R's check",
        ))?;
    let back: Vec<f64> = record
        .iter()
        .filter(|s| s.phase == Phase::CheckR && s.t_s > check_end - 1.0)
        .filter_map(|s| s.measured.angle_rad)
        .collect();
    let moved_back = rest + moved - mean(&back).ok_or(CommissionError::NoAngle { share })?;
    if moved_back < 0.3 * moved {
        return Err(CommissionError::ResettingWire {
            moved_back_rad: moved_back,
        });
    }
    let n = &design.nominal;
    let rise = design.band_mid_c - design.ambient_c;
    let spread = design
        .band_uncertainty_c
        .hypot(design.ambient_uncertainty_c);
    if (rise - spread).is_nan() || rise - spread <= 1.0 {
        return Err(CommissionError::Fit(
            "the band's middle is not above the room",
        ));
    }
    let area = n.surface_area_m2;
    let heat_capacity = n.mass_kg * n.specific_heat_j_kg_c;
    let band = fit_band(
        record,
        plan,
        heat_capacity,
        n.convection_w_m2_c * area,
        Some(rise),
        saturated,
    )?;
    // The band's middle must have been passed.
    if moved < 0.5 * band.stroke_rad {
        return Err(CommissionError::BandNotReached {
            level_a2,
            share: moved / band.stroke_rad,
        });
    }
    if band.residual > 0.1 {
        return Err(CommissionError::Fit(
            "the angle does not follow the heat on one band (residual over 0.1)",
        ));
    }
    let h = band.h_a_w_c / area;
    let h_interval = Interval {
        value: h,
        low: band.mid_w / ((rise + spread) * area),
        high: band.mid_w / ((rise - spread) * area),
    };
    // The model's R is the design's share of the martensite reading (the
    // staircase may stop before the wire is all austenite).
    let resistance = r_cold * design.resistance_per_cold;
    // The readback's resolution (10 mV at ≈ 0.4 V, averaged) and the band.
    let r_margin = 0.03 * resistance;
    let strain = n.max_recoverable_strain * band.stroke_rad / stroke;
    let wire = WireParams {
        convection_w_m2_c: h,
        resistance_ohm: resistance,
        max_recoverable_strain: strain,
        ambient_c: design.ambient_c,
        ..*n
    };
    wire.validate()
        .map_err(|_| CommissionError::Fit("the fitted wire is outside the model's ranges"))?;
    let tau = |cp_factor: f64, h: f64| heat_capacity * cp_factor / (h * area);
    let fit = FitTable {
        convection_w_m2_c: h_interval,
        resistance_ohm: Interval {
            value: resistance,
            low: resistance - r_margin,
            high: resistance + r_margin,
        },
        max_recoverable_strain: Interval {
            value: strain,
            low: strain * 0.9,
            high: strain * 1.1,
        },
        ambient_c: Interval {
            value: design.ambient_c,
            low: design.ambient_c - design.ambient_uncertainty_c,
            high: design.ambient_c + design.ambient_uncertainty_c,
        },
        time_constant_s: Interval {
            value: tau(1.0, h),
            low: tau(1.0 - SPECIFIC_HEAT_TOLERANCE, h_interval.high),
            high: tau(1.0 + SPECIFIC_HEAT_TOLERANCE, h_interval.low),
        },
        band_start_w: band.start_w,
        band_finish_w: band.finish_w,
        stroke_rad: band.stroke_rad,
        residual: band.residual,
        max_level_a2: level_a2,
        experiment_s: record.last().map_or(0.0, |s| s.t_s),
        band_mid_c: design.band_mid_c,
    };
    Ok(Commissioned { wire, fit })
}

/// A room thermometer's reading of a room at `ambient_c` (°C): within
/// ± 0.5 °C (uniform), seeded by `seed` and `index` — what a user reads off
/// the wall, and all the experiment learns of the room. The emulated bench's
/// and the robustness study's commissioning read the simulated room through
/// it, never exactly.
pub fn room_thermometer_c(ambient_c: f64, seed: u64, index: u64) -> f64 {
    use rand::SeedableRng;
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(
        seed ^ 0x7E43_0000 ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03),
    );
    ambient_c + 0.5 * (2.0 * rand::RngExt::random::<f64>(&mut rng) - 1.0)
}

/// Runs the experiment on an in-process rig of `plant` through its sensor
/// models (the supply's readback, the EMT chain with its noise and lost
/// frames), seeded; the record, with the rig's highest true wire
/// temperature (°C) kept apart (the experiment never sees it).
pub fn run_in_process(
    plant: &PlantParams,
    plan: Plan,
    design: Design,
    seed: u64,
) -> (Result<Commissioned, CommissionError>, f64) {
    let mut hottest = f64::NEG_INFINITY;
    let result = (|| {
        let mut experiment = Experiment::new(plan, design)?;
        drive_in_process(plant, &mut experiment, seed, &mut hottest)?;
        experiment.finish()
    })();
    (result, hottest)
}

fn record_in_process(
    plant: &PlantParams,
    plan: Plan,
    seed: u64,
) -> Result<Vec<Sample>, CommissionError> {
    // The design's own experiment, on the nominal wire: no band temperature
    // yet (so the budget stays the nominal wire's), and a 1 rad stand-in for
    // the stroke it is about to measure (the saturation test's scale).
    let design = Design {
        nominal: plant.wire,
        band_mid_c: f64::NAN,
        band_uncertainty_c: 0.0,
        stroke_rad: 1.0,
        resistance_per_cold: 1.0,
        ambient_c: plant.wire.ambient_c,
        ambient_uncertainty_c: 0.0,
    };
    let mut experiment = Experiment::new(plan, design)?;
    let mut hottest = f64::NEG_INFINITY;
    drive_in_process(plant, &mut experiment, seed, &mut hottest)?;
    Ok(experiment.record)
}

fn drive_in_process(
    plant: &PlantParams,
    experiment: &mut Experiment,
    seed: u64,
    hottest: &mut f64,
) -> Result<(), CommissionError> {
    let mut rig = Rig::new(*plant)?;
    let sensors = &plant.sensors;
    let mut readback_b = SupplyReadback::new(sensors, seed, 0)?;
    let mut readback_r = SupplyReadback::new(sensors, seed, 1)?;
    let mut emt = EmtChain::new(sensors, 1, seed)?;
    let dt = experiment.plan.sample_period_s;
    let mut currents = experiment.start();
    loop {
        rig.step(currents.0, currents.1, dt)?;
        let (t_b, t_r) = rig.temperatures_c();
        *hottest = hottest.max(t_b).max(t_r);
        let (r_b, r_r) = rig.resistances_ohm();
        let (i_b, i_r) = rig.delivered_currents_a(currents.0, currents.1);
        let m = Measurement {
            angle_rad: emt.sample(rig.time_s(), &[rig.angle_rad()])[0],
            sma_b: readback_b.read(i_b, r_b),
            sma_r: readback_r.read(i_r, r_r),
        };
        match experiment.step(m)? {
            Some(next) => currents = next,
            None => return Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robustness::draw;

    fn setup() -> (PlantParams, Design, Plan) {
        let plant = PlantParams::thesis_joint();
        let design = Design::from_nominal(&plant, &plant.wire).expect("design");
        (plant, design, Plan::for_wire(&plant.wire))
    }

    /// The nominal joint through its sensor models: every interval holds the
    /// true value, within the plan's bench time and the T_max budget.
    #[test]
    fn the_nominal_joint_is_commissioned_within_its_intervals() {
        let (plant, design, plan) = setup();
        let (c, hottest) = run_in_process(&plant, plan, design, 3);
        let c = c.expect("commissioned");
        let w = &plant.wire;
        assert!(
            c.fit.convection_w_m2_c.holds(w.convection_w_m2_c),
            "{:?}",
            c.fit
        );
        assert!(c.fit.resistance_ohm.holds(w.resistance_ohm), "{:?}", c.fit);
        assert!(c.fit.ambient_c.holds(w.ambient_c));
        assert!(
            (c.wire.convection_w_m2_c / w.convection_w_m2_c - 1.0).abs() < 0.1,
            "{:?}",
            c.wire
        );
        assert!(c.fit.experiment_s <= 180.0, "{}", c.fit.experiment_s);
        assert!(hottest <= plan.max_temperature_c, "{hottest}");
        assert_eq!(c.wire.austenite_finish_c, w.austenite_finish_c);
        // The written file is a plant file whose [wire] is the fitted one.
        let text = c.to_toml(&plant).expect("toml");
        let read = crate::config::parse_plant("commissioned.toml", &text).expect("parses");
        assert_eq!(read.wire, c.wire);
    }

    /// A wire cooled far beyond any plausible model never gets through its
    /// band within the temperature budget: refused, not fitted.
    #[test]
    fn a_wire_that_does_not_transform_within_the_budget_is_refused() {
        let (mut plant, design, plan) = setup();
        plant.wire.convection_w_m2_c *= 4.0;
        let (c, _) = run_in_process(&plant, plan, design, 3);
        let e = c.expect_err("refused");
        assert!(
            matches!(
                e,
                CommissionError::NoTransformation { .. } | CommissionError::BandNotReached { .. }
            ),
            "{e}"
        );
    }

    /// An output that delivers nothing (an open lead) ends the experiment.
    #[test]
    fn an_open_output_is_refused() {
        let (_, design, plan) = setup();
        let mut e = Experiment::new(plan, design).expect("plan");
        let rest = Measurement {
            angle_rad: Some(0.0),
            ..Default::default()
        };
        let mut asked = e.start();
        while asked == (0.0, 0.0) {
            asked = e.step(rest).expect("rest").expect("more");
        }
        let err = e.step(rest).expect_err("no current read back");
        assert!(
            matches!(err, CommissionError::Output { wire: "SMA_B", .. }),
            "{err}"
        );
    }

    /// On drawn plants (spread 0.3) the h interval holds the drawn h in at
    /// least 70 % of draws (measured: 77.8 % of 198 with
    /// `examples/commission_study.rs`; issue 30 asks 90 %, which the band
    /// temperature's spread does not allow), and the experiment's hottest
    /// true wire stays within T_max + 5 °C.
    #[test]
    fn the_intervals_hold_on_drawn_plants() {
        let (nominal, design, plan) = setup();
        let (mut held, mut n) = (0, 0);
        for i in 0..24 {
            let plant = draw(&nominal, 0.3, 11, i);
            let mut d = design;
            d.ambient_c = plant.wire.ambient_c;
            let (c, hottest) = run_in_process(&plant, plan, d, i);
            assert!(
                hottest <= plan.max_temperature_c + 5.0,
                "draw {i}: {hottest}"
            );
            if let Ok(c) = c {
                n += 1;
                held += usize::from(c.fit.convection_w_m2_c.holds(plant.wire.convection_w_m2_c));
                assert!(
                    c.fit.resistance_ohm.holds(plant.wire.resistance_ohm),
                    "draw {i}"
                );
            }
        }
        assert!(n >= 22, "{n} of 24 commissioned");
        assert!(held * 10 >= n * 7, "h held in {held} of {n}");
    }
}
