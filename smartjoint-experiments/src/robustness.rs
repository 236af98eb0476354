//! Monte Carlo robustness: plant parameters drawn around nominal while the
//! controller keeps its nominal model; DISMC and the PID baseline on each draw.
//!
//! Draw i uses its own generator seeded from (seed, i), so results do not depend
//! on the thread count or on how the draws are split into shards.
//!
//! An *oracle* study ([`run_oracle`]) gives the controller's model the drawn
//! value of some quantities ([`Known`]): not a robustness result (a real
//! controller does not know its plant) but the reference for what knowing
//! them is worth, e.g. to an estimator that would learn them.

use crate::metrics::metrics;
use crate::scenario::{self, ControllerKind, Scenario};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use smartjoint_core::{ControllerParams, WireParams};
use smartjoint_model::error::ModelError;
use smartjoint_model::rig::PlantParams;

/// A quantity the draws vary that an oracle study copies from each drawn
/// plant into the controller's model ([`run_oracle`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Known {
    /// The convection coefficient h, W/(m²·°C).
    Convection,
    /// The wire's resistance, Ω.
    Resistance,
    /// The specific heat c_p, J/(kg·°C).
    SpecificHeat,
    /// The stress influence coefficient C_A, Pa/°C.
    StressInfluence,
    /// The recoverable strain ε_L.
    RecoverableStrain,
    /// The ambient temperature, A_s and A_f, °C (drawn together).
    Temperatures,
}

impl Known {
    /// Every quantity: the controller's model is the drawn wire.
    pub const ALL: [Known; 6] = [
        Known::Convection,
        Known::Resistance,
        Known::SpecificHeat,
        Known::StressInfluence,
        Known::RecoverableStrain,
        Known::Temperatures,
    ];

    /// The name on the command line and in the JSON.
    pub fn name(self) -> &'static str {
        match self {
            Known::Convection => "convection",
            Known::Resistance => "resistance",
            Known::SpecificHeat => "specific-heat",
            Known::StressInfluence => "stress-influence",
            Known::RecoverableStrain => "recoverable-strain",
            Known::Temperatures => "temperatures",
        }
    }

    /// The quantity named `name` ([`Known::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// `known`'s names, comma-separated (`none` when empty): how messages
    /// and the histogram's title list an oracle.
    pub fn names(known: &[Known]) -> String {
        if known.is_empty() {
            return "none".into();
        }
        known
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// `model` with this quantity taken from `drawn`.
    fn apply(self, model: &mut WireParams<f64>, drawn: &WireParams<f64>) {
        match self {
            Known::Convection => model.convection_w_m2_c = drawn.convection_w_m2_c,
            Known::Resistance => model.resistance_ohm = drawn.resistance_ohm,
            Known::SpecificHeat => model.specific_heat_j_kg_c = drawn.specific_heat_j_kg_c,
            Known::StressInfluence => model.stress_influence_pa_c = drawn.stress_influence_pa_c,
            Known::RecoverableStrain => model.max_recoverable_strain = drawn.max_recoverable_strain,
            Known::Temperatures => {
                model.ambient_c = drawn.ambient_c;
                model.austenite_start_c = drawn.austenite_start_c;
                model.austenite_finish_c = drawn.austenite_finish_c;
            }
        }
    }
}

/// The plant of draw `index`: each listed quantity scaled by (1 + s·u),
/// u uniform in [−1, 1]: h, R (and the phase resistances with it), c_p, C_A,
/// ε_L, the ambient temperature, A_s − T_a, A_f − A_s (so A_s < A_f always),
/// and the EMT orientation noise.
pub fn draw(nominal: &PlantParams, spread: f64, seed: u64, index: u64) -> PlantParams {
    let mut rng = Pcg64Mcg::seed_from_u64(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut f = || 1.0 + spread * (2.0 * rand::RngExt::random::<f64>(&mut rng) - 1.0);
    let mut p = *nominal;
    let w = &mut p.wire;
    w.convection_w_m2_c *= f();
    let r = f();
    w.resistance_ohm *= r;
    p.material.resistance_martensite_ohm *= r;
    p.material.resistance_austenite_ohm *= r;
    w.specific_heat_j_kg_c *= f();
    w.stress_influence_pa_c *= f();
    w.max_recoverable_strain *= f();
    let (ta, a_s, a_f) = (w.ambient_c, w.austenite_start_c, w.austenite_finish_c);
    let ambient = ta * f();
    let start = ambient + (a_s - ta) * f();
    let finish = start + (a_f - a_s) * f();
    w.ambient_c = ambient;
    w.austenite_start_c = start;
    w.austenite_finish_c = finish;
    // Keep M_s at or below A_s, as the material requires.
    p.material.martensite_start_c = p.material.martensite_start_c.min(start);
    p.material.martensite_finish_c = p
        .material
        .martensite_finish_c
        .min(p.material.martensite_start_c - 1.0);
    p.sensors.emt_orientation_noise_rad *= f();
    // Drawn last, so the draws of the parameters above are what they were before it existed.
    p.material.latent_heat_j_kg *= f();
    p
}

/// One draw's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawResult {
    /// Draw index.
    pub index: u64,
    /// "dismc" or "pid-preview" ([`CONTROLLERS`]).
    pub controller: String,
    /// RMS error of the true angle, rad (`None` if the run failed).
    pub rms_error_rad: Option<f64>,
    /// Faults that latched (or the plant error).
    pub faults: Vec<String>,
    /// Highest true wire temperature of the run, °C (`None` if it failed,
    /// or in a file from before it was recorded).
    #[serde(default)]
    pub max_temperature_c: Option<f64>,
    /// How far the true wire temperature went over the controller's T_max,
    /// °C (0 when it stayed at or below; `None` without a cap, a run, or in
    /// a file from before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub over_t_max_c: Option<f64>,
}

/// A draw counts as over-temperature in the stats when its true wire went
/// more than this over T_max, °C (the estimate's own resolution and the
/// rig's 1 ms step are well inside it).
pub const OVER_T_MAX_MARGIN_C: f64 = 2.0;

/// One of the hottest draws, with the wire it drew.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HotDraw {
    /// Draw index.
    pub index: u64,
    /// "dismc" or "pid-preview" ([`CONTROLLERS`]).
    pub controller: String,
    /// Highest true wire temperature, °C.
    pub max_temperature_c: f64,
    /// Over the controller's T_max, °C (0 at or below it; `None` without a cap).
    pub over_t_max_c: Option<f64>,
    /// RMS error of the true angle, rad.
    pub rms_error_rad: Option<f64>,
    /// The drawn plant's wire (what the controller did not know).
    pub wire: WireParams<f64>,
    /// The drawn plant's latent heat, J/kg.
    pub latent_heat_j_kg: f64,
}

/// How many of the hottest draws a study lists per controller.
pub const HOT_DRAWS: usize = 5;

/// The range a true wire temperature a study records may have, °C: from a
/// cold room's −60 to NiTi's melting point, about 1,310 °C.
pub const TEMPERATURE_RANGE_C: std::ops::RangeInclusive<f64> = -60.0..=1310.0;

impl DrawResult {
    /// A draw's figures are physical: RMS finite and ≥ 0 (at most 2π rad),
    /// the temperature within [`TEMPERATURE_RANGE_C`]; the error names the field.
    pub fn check(&self) -> Result<(), DrawCheckError> {
        if let Some(rms) = self.rms_error_rad {
            if !(rms.is_finite() && (0.0..=std::f64::consts::TAU).contains(&rms)) {
                return Err(DrawCheckError {
                    field: "rms_error_rad",
                    value: rms,
                    allowed: "0 to 2π rad",
                });
            }
        }
        if let Some(t) = self.max_temperature_c {
            if !(t.is_finite() && TEMPERATURE_RANGE_C.contains(&t)) {
                return Err(DrawCheckError {
                    field: "max_temperature_c",
                    value: t,
                    allowed: "−60 to 1,310 °C",
                });
            }
        }
        Ok(())
    }
}

/// A draw's figure that is not physical ([`DrawResult::check`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("`{field}` = {value:?}: allowed {allowed}")]
pub struct DrawCheckError {
    /// The field.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The allowed range.
    pub allowed: &'static str,
}

/// Why shards do not make one study ([`merge`]): the message names the part,
/// the field that differs or the draws missing.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct MergeError(String);

/// Figures of one controller over the draws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerStats {
    /// Runs.
    pub runs: usize,
    /// Median RMS, rad (`None` without a finished run).
    pub median_rms_rad: Option<f64>,
    /// 95th percentile RMS, rad.
    pub p95_rms_rad: Option<f64>,
    /// Worst RMS, rad.
    pub worst_rms_rad: Option<f64>,
    /// Fraction of runs with a fault.
    pub fault_fraction: f64,
    /// Highest true wire temperature over the runs, °C (`None` without one).
    #[serde(default)]
    pub worst_temperature_c: Option<f64>,
    /// Share of the runs whose true wire went more than
    /// [`OVER_T_MAX_MARGIN_C`] over T_max: a failure beside the faults.
    #[serde(default)]
    pub over_t_max_fraction: f64,
    /// The most any run's true wire went over T_max, °C (0 when none did;
    /// `None` without a cap).
    #[serde(default)]
    pub worst_over_t_max_c: Option<f64>,
}

/// A study (or a shard of one): its settings and every draw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Scenario name.
    pub scenario: String,
    /// Relative spread.
    pub spread: f64,
    /// Seed.
    pub seed: u64,
    /// Total draws of the study (all shards).
    pub total_runs: u64,
    /// The controller parameters every draw started from (the DISMC as
    /// given, the PID baseline with the same limits), `None` for the
    /// defaults on the nominal model.
    #[serde(default)]
    pub controller_params: Option<ControllerParams<f64>>,
    /// The rig's internal step of every draw, s: the scenario's 1 ms, or a
    /// coarser screening step (faster, approximate; see BENCHMARKS-HISTORY.md).
    /// Files from before it was recorded ran at 1 ms.
    #[serde(default = "exact_internal_step_s")]
    pub internal_step_s: f64,
    /// The quantities the controller's model took from each drawn plant:
    /// empty for a robustness study (files from before it existed are);
    /// otherwise an oracle reference, not a robustness result.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub oracle: Vec<Known>,
    /// Whether each draw's controller model was commissioned on the drawn
    /// plant ([`ModelSource::Commissioned`]) instead of nominal.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub commissioned: bool,
    /// Every draw run here.
    pub draws: Vec<DrawResult>,
    /// Per controller, over `draws`.
    pub stats: Vec<(String, ControllerStats)>,
    /// Per controller the [`HOT_DRAWS`] draws whose true wire ran hottest,
    /// hottest first, with the wire each drew.
    #[serde(default)]
    pub hottest: Vec<HotDraw>,
}

/// serde's default for [`Study::internal_step_s`]: the rig's 1 ms.
fn exact_internal_step_s() -> f64 {
    1e-3
}

/// The controllers compared: the DISMC and the best tuned baseline, the PID
/// with the preview (issue 31).
pub const CONTROLLERS: [ControllerKind; 2] = [ControllerKind::Dismc, ControllerKind::PidPreview];

fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    sorted
        .get((((sorted.len().max(1) - 1) as f64) * p).round() as usize)
        .copied()
}

/// Statistics of `draws` per controller.
pub fn stats(draws: &[DrawResult]) -> Vec<(String, ControllerStats)> {
    CONTROLLERS
        .iter()
        .map(|k| {
            let mine: Vec<&DrawResult> =
                draws.iter().filter(|d| d.controller == k.name()).collect();
            let mut rms: Vec<f64> = mine
                .iter()
                .filter_map(|d| d.rms_error_rad)
                .filter(|v| v.is_finite())
                .collect();
            rms.sort_by(f64::total_cmp);
            let faulted = mine.iter().filter(|d| !d.faults.is_empty()).count();
            (
                k.name().to_string(),
                ControllerStats {
                    runs: mine.len(),
                    median_rms_rad: percentile(&rms, 0.5),
                    p95_rms_rad: percentile(&rms, 0.95),
                    worst_rms_rad: rms.last().copied(),
                    fault_fraction: if mine.is_empty() {
                        0.0
                    } else {
                        faulted as f64 / mine.len() as f64
                    },
                    worst_temperature_c: mine
                        .iter()
                        .filter_map(|d| d.max_temperature_c)
                        .max_by(f64::total_cmp),
                    over_t_max_fraction: if mine.is_empty() {
                        0.0
                    } else {
                        mine.iter()
                            .filter(|d| d.over_t_max_c.is_some_and(|o| o > OVER_T_MAX_MARGIN_C))
                            .count() as f64
                            / mine.len() as f64
                    },
                    worst_over_t_max_c: mine
                        .iter()
                        .filter_map(|d| d.over_t_max_c)
                        .max_by(f64::total_cmp),
                },
            )
        })
        .collect()
}

/// Runs draws `indices` of a study (in parallel on the current rayon pool)
/// with the default controller parameters on the nominal model.
pub fn run(
    scenario: &Scenario,
    spread: f64,
    seed: u64,
    total_runs: u64,
    indices: std::ops::Range<u64>,
    progress: &(dyn Fn() + Sync),
) -> Result<Study, ModelError> {
    run_with(scenario, None, spread, seed, total_runs, indices, progress)
}

/// [`run`] from the controller parameters `controller` (`None`: the
/// defaults on the scenario's nominal controller model). They are the
/// controller's only knowledge: the same for every draw.
pub fn run_with(
    scenario: &Scenario,
    controller: Option<ControllerParams<f64>>,
    spread: f64,
    seed: u64,
    total_runs: u64,
    indices: std::ops::Range<u64>,
    progress: &(dyn Fn() + Sync),
) -> Result<Study, ModelError> {
    run_oracle(
        scenario,
        controller,
        &[],
        spread,
        seed,
        total_runs,
        indices,
        progress,
    )
}

/// [`run_oracle`] that stops between draws once `stop()` is true: the draws
/// under way finish, none starts, and the result is [`ModelError::Stopped`]
/// (no partial study passes for a complete one). `model` says where each
/// draw's controller model comes from.
#[allow(clippy::too_many_arguments)]
pub fn run_stoppable(
    scenario: &Scenario,
    controller: Option<ControllerParams<f64>>,
    model: ModelSource<'_>,
    spread: f64,
    seed: u64,
    total_runs: u64,
    indices: std::ops::Range<u64>,
    progress: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Study, ModelError> {
    let skipped = std::sync::atomic::AtomicBool::new(false);
    let study = study(
        scenario,
        controller,
        model,
        (spread, seed, total_runs),
        indices,
        progress,
        &|| {
            let s = stop();
            if s {
                skipped.store(true, std::sync::atomic::Ordering::Relaxed);
            }
            s
        },
    )?;
    if skipped.load(std::sync::atomic::Ordering::Relaxed) {
        return Err(ModelError::Stopped);
    }
    Ok(study)
}

/// [`run_with`] with the controller's model taking the quantities `known`
/// from each drawn plant (the rest stays nominal): an oracle reference for
/// what knowing them is worth, not a robustness result. Without a parameter
/// file the controller's defaults follow that model; with one, every draw
/// starts from it. Empty `known` is [`run_with`].
#[allow(clippy::too_many_arguments)]
pub fn run_oracle(
    scenario: &Scenario,
    controller: Option<ControllerParams<f64>>,
    known: &[Known],
    spread: f64,
    seed: u64,
    total_runs: u64,
    indices: std::ops::Range<u64>,
    progress: &(dyn Fn() + Sync),
) -> Result<Study, ModelError> {
    run_stoppable(
        scenario,
        controller,
        ModelSource::Oracle(known),
        spread,
        seed,
        total_runs,
        indices,
        progress,
        &|| false,
    )
}

/// Where each draw's controller model comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelSource<'a> {
    /// The nominal model, with these quantities copied from the drawn plant
    /// (none: a robustness study; some: an oracle reference).
    Oracle(&'a [Known]),
    /// Each draw first commissioned on its own drawn plant
    /// ([`crate::commission::run_in_process`]: the experiment through the
    /// rig's sensor models, the room thermometer
    /// [`crate::commission::room_thermometer_c`]), then controlled on the
    /// identified model (with the defaults for it, or the parameter file). A
    /// draw whose commissioning refuses counts as faulted ("commission: …");
    /// the experiment's hottest true wire counts in the draw's temperature.
    Commissioned,
}

/// The study's draws; a draw for which `skip()` is true is not run.
fn study(
    scenario: &Scenario,
    controller: Option<ControllerParams<f64>>,
    model: ModelSource<'_>,
    (spread, seed, total_runs): (f64, u64, u64),
    indices: std::ops::Range<u64>,
    progress: &(dyn Fn() + Sync),
    skip: &(dyn Fn() -> bool + Sync),
) -> Result<Study, ModelError> {
    if !(1..=MAX_RUNS).contains(&total_runs) || indices.end > total_runs {
        return Err(ModelError::Parameter {
            field: "runs",
            reason: "must be 1 to 1,000,000, and every draw index below it",
        });
    }
    if !(spread.is_finite() && (0.0..1.0).contains(&spread)) {
        return Err(ModelError::Parameter {
            field: "spread",
            reason: "must be in [0, 1)",
        });
    }
    let mut known = match model {
        ModelSource::Oracle(k) => k.to_vec(),
        ModelSource::Commissioned => Vec::new(),
    };
    known.sort();
    known.dedup();
    // Commissioning's design and plan, the same for every draw.
    let commissioning = match model {
        ModelSource::Commissioned => Some((
            crate::commission::Design::from_nominal(&scenario.plant, &scenario.controller_model)
                .map_err(|e| ModelError::Io(format!("commissioning's design: {e}")))?,
            crate::commission::Plan::for_wire(&scenario.controller_model),
        )),
        ModelSource::Oracle(_) => None,
    };
    // Without an oracle the controller keeps the nominal wire whatever the draw.
    let nominal_controller =
        controller.unwrap_or_else(|| ControllerParams::for_wire(&scenario.controller_model));
    let mut draws: Vec<DrawResult> = indices
        .into_par_iter()
        .flat_map_iter(|i| {
            if skip() {
                return Vec::new();
            }
            let mut sc = scenario.clone();
            sc.plant = draw(&scenario.plant, spread, seed, i);
            let mut params = nominal_controller;
            // The commissioning experiment's hottest true wire, °C.
            let mut commission_hottest = None;
            if let Some((mut design, plan)) = commissioning {
                design.ambient_c =
                    crate::commission::room_thermometer_c(sc.plant.wire.ambient_c, seed, i);
                let (identified, hottest) = crate::commission::run_in_process(
                    &sc.plant,
                    plan,
                    design,
                    seed.wrapping_add(i),
                );
                commission_hottest = Some(hottest);
                match identified {
                    Ok(c) => {
                        sc.controller_model = c.wire;
                        params = controller
                            .unwrap_or_else(|| ControllerParams::for_wire(&sc.controller_model));
                    }
                    Err(e) => {
                        progress();
                        return CONTROLLERS
                            .iter()
                            .map(|k| DrawResult {
                                index: i,
                                controller: k.name().into(),
                                rms_error_rad: None,
                                faults: vec![format!("commission: {e}")],
                                max_temperature_c: Some(hottest),
                                over_t_max_c: nominal_controller
                                    .max_temperature_c
                                    .map(|t| (hottest - t).max(0.0)),
                            })
                            .collect();
                    }
                }
            }
            if !known.is_empty() {
                for k in &known {
                    k.apply(&mut sc.controller_model, &sc.plant.wire);
                }
                params =
                    controller.unwrap_or_else(|| ControllerParams::for_wire(&sc.controller_model));
            }
            let out: Vec<DrawResult> = CONTROLLERS
                .iter()
                .map(
                    |k| match scenario::run(&sc, k.params(params), seed.wrapping_add(i)) {
                        Ok(r) => {
                            let m = metrics(&r);
                            // The wire does not care whether commissioning or control heated it.
                            let hottest = commission_hottest
                                .map_or(m.max_temperature_c, |h| h.max(m.max_temperature_c));
                            DrawResult {
                                index: i,
                                controller: k.name().into(),
                                rms_error_rad: Some(m.rms_error_rad),
                                faults: m.faults,
                                max_temperature_c: Some(hottest),
                                over_t_max_c: m
                                    .over_t_max_c
                                    .zip(r.t_max_c)
                                    .map(|(over, t)| over.max(hottest - t).max(0.0)),
                            }
                        }
                        Err(e) => DrawResult {
                            index: i,
                            controller: k.name().into(),
                            rms_error_rad: None,
                            faults: vec![format!("plant: {e}")],
                            max_temperature_c: None,
                            over_t_max_c: None,
                        },
                    },
                )
                .collect();
            progress();
            out
        })
        .collect();
    draws.sort_by(|a, b| a.index.cmp(&b.index).then(a.controller.cmp(&b.controller)));
    Ok(Study {
        scenario: scenario.name.clone(),
        spread,
        seed,
        total_runs,
        controller_params: controller,
        internal_step_s: scenario.plant.internal_step_s,
        oracle: known,
        commissioned: matches!(model, ModelSource::Commissioned),
        stats: stats(&draws),
        hottest: hottest(&draws, |index| draw(&scenario.plant, spread, seed, index)),
        draws,
    })
}

/// Per controller the [`HOT_DRAWS`] hottest of `draws`, hottest first
/// (ties by index), each with the plant `plant_of` its index drew (drawn
/// again for those kept only).
fn hottest(draws: &[DrawResult], plant_of: impl Fn(u64) -> PlantParams) -> Vec<HotDraw> {
    let mut hot: Vec<(&DrawResult, f64)> = draws
        .iter()
        .filter_map(|d| Some((d, d.max_temperature_c?)))
        .collect();
    hot.sort_by(|(a, ta), (b, tb)| {
        hot_order((&a.controller, *ta, a.index), (&b.controller, *tb, b.index))
    });
    hot.chunk_by(|(a, _), (b, _)| a.controller == b.controller)
        .flat_map(|same| same.iter().take(HOT_DRAWS))
        .map(|&(d, max_temperature_c)| {
            let plant = plant_of(d.index);
            HotDraw {
                index: d.index,
                controller: d.controller.clone(),
                max_temperature_c,
                over_t_max_c: d.over_t_max_c,
                rms_error_rad: d.rms_error_rad,
                wire: plant.wire,
                latent_heat_j_kg: plant.material.latent_heat_j_kg,
            }
        })
        .collect()
}

/// The order of the hottest lists: by controller, then hottest first, ties by index.
fn hot_order(a: (&str, f64, u64), b: (&str, f64, u64)) -> std::cmp::Ordering {
    a.0.cmp(b.0).then(b.1.total_cmp(&a.1)).then(a.2.cmp(&b.2))
}

/// Sorts by controller, then hottest first (ties by index), and keeps
/// [`HOT_DRAWS`] of each controller.
fn keep_hottest(all: &mut Vec<HotDraw>) {
    all.sort_by(|a, b| {
        hot_order(
            (&a.controller, a.max_temperature_c, a.index),
            (&b.controller, b.max_temperature_c, b.index),
        )
    });
    let mut kept = 0;
    let mut last: Option<String> = None;
    all.retain(|h| {
        if last.as_ref() != Some(&h.controller) {
            last = Some(h.controller.clone());
            kept = 0;
        }
        kept += 1;
        kept <= HOT_DRAWS
    });
}

/// The most draws one study may have.
pub const MAX_RUNS: u64 = 1_000_000;

/// Combines the shards of one study. They must agree on scenario, spread,
/// seed, total_runs, controller parameters, oracle and internal step, carry only
/// the known controllers, draw indices below
/// total_runs, no draw twice, and together every draw of the study for every
/// controller; the error names the part (by its label, e.g. its file), the
/// field that differs or the draws missing.
pub fn merge(parts: Vec<(String, Study)>) -> Result<Study, MergeError> {
    merge_parts(parts).map_err(MergeError)
}

fn merge_parts(parts: Vec<(String, Study)>) -> Result<Study, String> {
    let (first_label, first) = parts.first().ok_or("nothing to merge")?.clone();
    if !(first.spread.is_finite() && (0.0..1.0).contains(&first.spread)) {
        return Err(format!(
            "{first_label}: `spread` = {:?}: allowed 0 ≤ spread < 1",
            first.spread
        ));
    }
    if !(1..=MAX_RUNS).contains(&first.total_runs) {
        return Err(format!(
            "{first_label}: `total_runs` = {}: allowed 1 to {MAX_RUNS}",
            first.total_runs
        ));
    }
    if !(first.internal_step_s.is_finite() && (1e-4..=0.01).contains(&first.internal_step_s)) {
        return Err(format!(
            "{first_label}: `internal_step_s` = {:?}: allowed 1e-4 to 0.01 s",
            first.internal_step_s
        ));
    }
    let mut draws = Vec::new();
    // Each shard's hottest hold every draw of the whole study's hottest from it.
    let mut hot = Vec::new();
    for (label, p) in parts {
        let differs = |field: &str, a: &dyn std::fmt::Display, b: &dyn std::fmt::Display| {
            format!("{label} is of another study: {field} is {a}, {first_label} has {b}")
        };
        if p.scenario != first.scenario {
            return Err(differs("scenario", &p.scenario, &first.scenario));
        }
        if p.spread.to_bits() != first.spread.to_bits() {
            return Err(differs("spread", &p.spread, &first.spread));
        }
        if p.seed != first.seed {
            return Err(differs("seed", &p.seed, &first.seed));
        }
        if p.total_runs != first.total_runs {
            return Err(differs("total_runs", &p.total_runs, &first.total_runs));
        }
        if p.internal_step_s.to_bits() != first.internal_step_s.to_bits() {
            return Err(differs(
                "internal_step_s",
                &p.internal_step_s,
                &first.internal_step_s,
            ));
        }
        if p.commissioned != first.commissioned {
            return Err(differs(
                "commissioned",
                &p.commissioned,
                &first.commissioned,
            ));
        }
        if p.oracle != first.oracle {
            return Err(differs(
                "oracle",
                &Known::names(&p.oracle),
                &Known::names(&first.oracle),
            ));
        }
        if p.controller_params != first.controller_params {
            let (mine, theirs) = match (&p.controller_params, &first.controller_params) {
                (Some(_), Some(_)) => ("a parameter file's", "another file's"),
                (Some(_), None) => ("a parameter file's", "the defaults"),
                (None, _) => ("the defaults", "a parameter file's"),
            };
            return Err(differs("controller_params", &mine, &theirs));
        }
        for d in &p.draws {
            if !CONTROLLERS.iter().any(|k| k.name() == d.controller) {
                return Err(format!(
                    "{label}: draw {} has unknown controller `{}` (known: {})",
                    d.index,
                    d.controller,
                    CONTROLLERS.map(|k| k.name()).join(", ")
                ));
            }
            if d.index >= first.total_runs {
                return Err(format!(
                    "{label}: draw index {} is not below total_runs {}",
                    d.index, first.total_runs
                ));
            }
            d.check()
                .map_err(|e| format!("{label}: draw {} ({}): {e}", d.index, d.controller))?;
        }
        draws.extend(p.draws);
        hot.extend(p.hottest);
    }
    keep_hottest(&mut hot);
    draws.sort_by(|a, b| a.index.cmp(&b.index).then(a.controller.cmp(&b.controller)));
    if let Some(w) = draws
        .windows(2)
        .find(|w| w[0].index == w[1].index && w[0].controller == w[1].controller)
    {
        return Err(format!(
            "shards overlap: draw {} of {} appears twice",
            w[0].index, w[0].controller
        ));
    }
    let missing = missing_draws(&draws, first.total_runs);
    if !missing.is_empty() {
        return Err(format!(
            "incomplete study: {} of {} draws missing (indices {})",
            missing.len(),
            first.total_runs,
            ranges(&missing)
        ));
    }
    Ok(Study {
        stats: stats(&draws),
        hottest: hot,
        draws,
        ..first
    })
}

/// Indices below `total` that lack a result for some controller (`draws` sorted).
fn missing_draws(draws: &[DrawResult], total: u64) -> Vec<u64> {
    let mut complete = draws
        .chunk_by(|a, b| a.index == b.index)
        .filter_map(|c| (c.len() == CONTROLLERS.len()).then(|| c.first().map(|d| d.index))?);
    let mut next = complete.next();
    (0..total)
        .filter(|i| {
            if next == Some(*i) {
                next = complete.next();
                false
            } else {
                true
            }
        })
        .collect()
}

/// `0-4, 9, 12-13` (the first 20 runs, then how many more).
fn ranges(indices: &[u64]) -> String {
    let mut runs: Vec<(u64, u64)> = Vec::new();
    for &i in indices {
        match runs.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => runs.push((i, i)),
        }
    }
    let mut text: Vec<String> = runs
        .iter()
        .take(20)
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    if runs.len() > 20 {
        text.push(format!("… {} more ranges", runs.len() - 20));
    }
    text.join(", ")
}

/// The draws `[start, end)` of shard `i` of `n` (1-based `i`); `None` unless
/// 1 ≤ i ≤ n ≤ total. Computed in 128 bits: no overflow for any u64.
pub fn shard_range(total: u64, i: u64, n: u64) -> Option<std::ops::Range<u64>> {
    if !(n > 0 && n <= total && (1..=n).contains(&i)) {
        return None;
    }
    let at = |k: u64| u64::try_from(u128::from(total) * u128::from(k) / u128::from(n)).ok();
    Some(at(i - 1)?..at(i)?)
}

/// Draws the RMS histograms of both controllers.
pub fn histogram_svg(
    path: &std::path::Path,
    study: &Study,
) -> Result<(), crate::report::FigureError> {
    use crate::report::FigureError;
    let mut text = String::new();
    draw_histogram(&mut text, study).map_err(FigureError::Draw)?;
    crate::files::write_atomic(path, text.as_bytes()).map_err(|e| FigureError::Write(e.to_string()))
}

/// The caption's over-temperature part: each controller's share of draws
/// more than [`OVER_T_MAX_MARGIN_C`] over T_max and its worst excess.
fn over_t_max_caption(study: &Study) -> String {
    study
        .stats
        .iter()
        .filter_map(|(name, s)| {
            let worst = s.worst_over_t_max_c?;
            Some(format!(
                "; {name}: {:.1} % over T_max + {OVER_T_MAX_MARGIN_C} °C, worst +{worst:.1} °C",
                100.0 * s.over_t_max_fraction
            ))
        })
        .collect()
}

fn draw_histogram(text: &mut String, study: &Study) -> Result<(), String> {
    use plotters::prelude::*;
    let root = SVGBackend::with_string(text, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let finite: Vec<f64> = study
        .draws
        .iter()
        .filter_map(|d| d.rms_error_rad)
        .filter(|v| v.is_finite())
        .collect();
    let hi = finite.iter().copied().fold(0.01f64, f64::max) * 1.05;
    let bins = 40usize;
    let width = hi / bins as f64;
    // Per bin, the draws, and those whose true wire went more than the
    // margin over T_max (marked darker: a burnt wire is a failure).
    let count = |name: &str, hot_only: bool| {
        let mut c = vec![0u32; bins];
        for v in study
            .draws
            .iter()
            .filter(|d| d.controller == name)
            .filter(|d| !hot_only || d.over_t_max_c.is_some_and(|o| o > OVER_T_MAX_MARGIN_C))
            .filter_map(|d| d.rms_error_rad)
        {
            c[((v / width) as usize).min(bins - 1)] += 1;
        }
        c
    };
    let baseline = CONTROLLERS[1].name();
    let (cd, cp) = (count(CONTROLLERS[0].name(), false), count(baseline, false));
    let (hd, hp) = (count(CONTROLLERS[0].name(), true), count(baseline, true));
    let top = cd.iter().chain(&cp).copied().max().unwrap_or(1) as f64 * 1.1;
    // Two lines: what was drawn, then how hot the wires ran.
    let root = root
        .titled(
            &format!(
                "{} — RMS error over {} draws, spread {}",
                study.scenario,
                study.draws.len() / 2,
                study.spread
            ),
            ("sans-serif", 18),
        )
        .map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}{}",
                over_t_max_caption(study).trim_start_matches("; "),
                if study.commissioned {
                    " — each draw commissioned on its own plant".to_string()
                } else if study.oracle.is_empty() {
                    String::new()
                } else {
                    format!(" — ORACLE: the model knows {}", Known::names(&study.oracle))
                }
            ),
            ("sans-serif", 14),
        )
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..hi, 0.0..top)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("RMS error (rad)")
        .y_desc("runs")
        .draw()
        .map_err(|e| e.to_string())?;
    for (c, colour, label) in [(&cd, BLUE.mix(0.6), "dismc"), (&cp, RED.mix(0.6), baseline)] {
        chart
            .draw_series(c.iter().enumerate().map(|(i, &n)| {
                let x0 = i as f64 * width;
                Rectangle::new([(x0, 0.0), (x0 + width, f64::from(n))], colour.filled())
            }))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled()));
    }
    let hot_label = format!("over T_max + {OVER_T_MAX_MARGIN_C} °C");
    // Side by side within the bin, so that neither hides the other.
    for (half, c, colour, label) in [
        (0.0, &hd, RGBColor(0, 0, 120), format!("dismc {hot_label}")),
        (
            0.5,
            &hp,
            RGBColor(120, 0, 0),
            format!("{baseline} {hot_label}"),
        ),
    ] {
        chart
            .draw_series(c.iter().enumerate().filter(|(_, &n)| n > 0).map(|(i, &n)| {
                let x0 = (i as f64 + half) * width;
                Rectangle::new(
                    [(x0, 0.0), (x0 + 0.5 * width, f64::from(n))],
                    colour.filled(),
                )
            }))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled()));
    }
    crate::report::legend_box(&mut chart)?;
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The histogram marks the draws whose true wire went over T_max + the
    /// margin, per controller, beside the counts of every draw.
    #[test]
    fn the_histogram_marks_the_hot_draws() {
        let draw = |index, controller: &str, rms, over| DrawResult {
            index,
            controller: controller.into(),
            rms_error_rad: Some(rms),
            faults: vec![],
            max_temperature_c: Some(90.0 + over),
            over_t_max_c: Some(over),
        };
        let draws = vec![
            draw(0, "dismc", 0.01, 0.0),
            draw(1, "dismc", 0.05, 5.0),
            draw(0, "pid-preview", 0.02, 9.0),
            draw(1, "pid-preview", 0.08, 0.0),
        ];
        let study = Study {
            scenario: "sine-0.04".into(),
            spread: 0.3,
            seed: 1,
            total_runs: 2,
            controller_params: None,
            internal_step_s: 0.001,
            oracle: Vec::new(),
            commissioned: false,
            stats: stats(&draws),
            hottest: Vec::new(),
            draws,
        };
        let mut svg = String::new();
        draw_histogram(&mut svg, &study).expect("draws");
        assert!(svg.contains("dismc over T_max + 2 °C"), "{svg}");
        assert!(svg.contains("pid-preview over T_max + 2 °C"));
        // One dark bar each (plus its legend swatch).
        assert_eq!(svg.matches("fill=\"#000078\"").count(), 2);
        assert_eq!(svg.matches("fill=\"#780000\"").count(), 2);
        assert!(svg.contains("dismc: 50.0 % over T_max + 2 °C"));
    }
}
