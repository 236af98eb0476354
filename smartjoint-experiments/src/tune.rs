//! Tuning a controller's parameters on training runs (`smartjoint tune`):
//! CMA-ES ([`cmaes`]) over a search space of named parameters, each
//! mapped to [0, 1] (linearly or on a log scale), minimising one documented
//! objective over the training scenarios; the best setting is then run on
//! held-out scenarios it was not tuned on.
//!
//! **Objective** (smaller is better), the mean over the training runs of
//! `rms_error_rad + FAULT_PENALTY_RAD · [any fault] + OVER_T_MAX_PENALTY_RAD_PER_C
//! · max(0, over_t_max_c − OVER_T_MAX_MARGIN_C)`: the tracking error, a fault
//! costing as much as a run that never moved, and the true wire's excess over
//! T_max beyond the 2 °C the studies allow counting 0.01 rad per °C. A point
//! outside the bounds is evaluated at the nearest point inside, plus its
//! squared distance (in the normalised coordinates) so that the search comes back.
//!
//! Runs are seeded and deterministic: the same search space, training set,
//! budget and seed give the same result on any number of threads.

use crate::metrics::metrics;
use crate::robustness::OVER_T_MAX_MARGIN_C;
use crate::scenario::{self, ControllerKind, Scenario};
use cmaes::{CMAESOptions, DVector};
use serde::{Deserialize, Serialize};
use smartjoint_core::{ControlLaw, ControllerParams, JointConfig, WireParams};
use smartjoint_model::ModelError;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// What a run with any fault adds to the objective, rad.
pub const FAULT_PENALTY_RAD: f64 = 1.0;
/// What each °C of true wire temperature beyond T_max + 2 °C adds, rad/°C.
pub const OVER_T_MAX_PENALTY_RAD_PER_C: f64 = 0.01;
/// The objective of a setting the controller refuses (a parameter out of
/// its own range): worse than any run.
const REFUSED_OBJECTIVE: f64 = 10.0;
/// The default training set: three suite runs (the setting of issue 31 was
/// found on three such runs).
pub const DEFAULT_TRAINING: [&str; 3] = ["sine-0.04", "sine-0.08", "continuous-interlock"];

/// One parameter of the search: its name (a field of the controller file),
/// bounds and scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// The field, as in the controller file (`kp_a2_per_rad`,
    /// `preview.preheat_c`, …); [`tunable_names`] lists them.
    pub name: String,
    /// Lower bound, in the field's unit.
    pub min: f64,
    /// Upper bound, in the field's unit.
    pub max: f64,
    /// Searched on a log scale (both bounds > 0).
    #[serde(default)]
    pub log: bool,
}

/// A search space file: the controller, its parameters, the training and
/// held-out scenarios, the budget and the seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSpace {
    /// The controller (`dismc`, `pid`, `pid-preview`, …).
    pub controller: String,
    /// Scenarios the objective is measured on.
    pub training: Vec<String>,
    /// Scenarios the best setting is reported on, never tuned on.
    #[serde(default)]
    pub held_out: Vec<String>,
    /// Objective evaluations (each runs every training scenario), 1 to 100,000.
    pub evaluations: usize,
    /// Seed of the search.
    pub seed: u64,
    /// The parameters searched (at least one).
    #[serde(rename = "parameter")]
    pub parameters: Vec<Parameter>,
}

/// A tunable field: its name, a getter and a setter on the controller parameters.
struct Tunable {
    name: &'static str,
    /// Whether it applies to this law (PID gains to the PID, the DISMC's to the DISMC).
    applies: fn(&ControllerParams<f64>) -> bool,
    get: fn(&ControllerParams<f64>) -> Option<f64>,
    set: fn(&mut ControllerParams<f64>, f64),
}

fn is_pid(p: &ControllerParams<f64>) -> bool {
    matches!(p.law, ControlLaw::Pid(_))
}

fn is_dismc(p: &ControllerParams<f64>) -> bool {
    matches!(p.law, ControlLaw::Dismc)
}

fn has_preview(p: &ControllerParams<f64>) -> bool {
    p.preview.is_some()
}

fn any(_: &ControllerParams<f64>) -> bool {
    true
}

/// A PID gain as a tunable field: read and written through the law's gains.
macro_rules! pid_gain {
    ($name:literal, $field:ident) => {
        Tunable {
            name: $name,
            applies: is_pid,
            get: |p| match p.law {
                ControlLaw::Pid(g) => Some(g.$field),
                _ => None,
            },
            set: |p, v| {
                if let ControlLaw::Pid(g) = &mut p.law {
                    g.$field = v;
                }
            },
        }
    };
}

/// Every field `tune` can search.
const TUNABLES: [Tunable; 10] = [
    pid_gain!("kp_a2_per_rad", kp_a2_per_rad),
    pid_gain!("ki_a2_per_rad_s", ki_a2_per_rad_s),
    pid_gain!("kd_a2_s_per_rad", kd_a2_s_per_rad),
    Tunable {
        name: "integral_gain",
        applies: is_dismc,
        get: |p| Some(p.integral_gain),
        set: |p, v| p.integral_gain = v,
    },
    Tunable {
        name: "dob_weight",
        applies: is_dismc,
        get: |p| Some(p.dob_weight),
        set: |p, v| p.dob_weight = v,
    },
    Tunable {
        name: "dob_filter",
        applies: is_dismc,
        get: |p| Some(p.dob_filter),
        set: |p, v| p.dob_filter = v,
    },
    Tunable {
        name: "preview.preheat_c",
        applies: has_preview,
        get: |p| p.preview.and_then(|v| v.preheat_c),
        set: |p, v| {
            if let Some(pv) = &mut p.preview {
                pv.preheat_c = Some(v);
            }
        },
    },
    Tunable {
        name: "preview.reversal_band_rad",
        applies: has_preview,
        get: |p| p.preview.map(|v| v.reversal_band_rad),
        set: |p, v| {
            if let Some(pv) = &mut p.preview {
                pv.reversal_band_rad = v;
            }
        },
    },
    Tunable {
        name: "preview.aim_samples",
        applies: has_preview,
        get: |p| p.preview.map(|v| f64::from(v.aim_samples)),
        set: |p, v| {
            if let Some(pv) = &mut p.preview {
                // A count: the nearest whole number of samples.
                pv.aim_samples = v.round().clamp(0.0, f64::from(u32::MAX)) as u32;
            }
        },
    },
    Tunable {
        name: "latent_stroke_rad",
        applies: any,
        get: |p| p.latent_stroke_rad,
        set: |p, v| p.latent_stroke_rad = Some(v),
    },
];

/// The names [`Parameter::name`] may take, in the order of the controller file.
pub fn tunable_names() -> impl Iterator<Item = &'static str> {
    TUNABLES.iter().map(|t| t.name)
}

fn tunable(name: &str) -> Option<&'static Tunable> {
    TUNABLES.iter().find(|t| t.name == name)
}

/// Why a search could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TuneError {
    /// A field of the search space is wrong (the field and why).
    #[error("search space: `{field}`: {reason}")]
    Space {
        /// The field.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A run failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The optimizer refused its options.
    #[error("the optimizer: {0}")]
    Optimizer(String),
}

fn space_error(field: impl Into<String>, reason: impl Into<String>) -> TuneError {
    TuneError::Space {
        field: field.into(),
        reason: reason.into(),
    }
}

impl SearchSpace {
    /// The default search of `kind`: its own parameters (the law's gains and,
    /// with a preview, the preview's), bounds wide around the shipped values,
    /// the default training set, the suite's held-out references, 200
    /// evaluations, seed 1.
    pub fn default_for(kind: ControllerKind) -> Self {
        let p = |name: &str, min: f64, max: f64, log: bool| Parameter {
            name: name.to_string(),
            min,
            max,
            log,
        };
        let mut parameters = match kind {
            ControllerKind::Pid | ControllerKind::PidPreview => vec![
                p("kp_a2_per_rad", 0.1, 1000.0, true),
                p("ki_a2_per_rad_s", 0.01, 100.0, true),
                p("kd_a2_s_per_rad", 0.01, 100.0, true),
            ],
            ControllerKind::Dismc
            | ControllerKind::DismcNoDob
            | ControllerKind::DismcThesis
            | ControllerKind::DismcThesisNoDob => vec![p("integral_gain", 0.01, 1.0, true)],
        };
        if matches!(kind, ControllerKind::Dismc) {
            parameters.push(p("dob_weight", 0.0, 1.0, false));
        }
        if matches!(kind, ControllerKind::Dismc | ControllerKind::PidPreview) {
            parameters.push(p("preview.preheat_c", 30.0, 85.0, false));
        }
        Self {
            controller: kind.name().to_string(),
            training: DEFAULT_TRAINING.iter().map(|s| s.to_string()).collect(),
            held_out: crate::scenario_table::THESIS
                .iter()
                .filter(|r| r.held_out)
                .map(|r| r.name.to_string())
                .collect(),
            evaluations: 200,
            seed: 1,
            parameters,
        }
    }

    /// The file's text (`smartjoint params search-space`).
    pub fn to_toml(&self) -> String {
        let mut text = format!(
            "# smartjoint tune: the search space (`smartjoint params search-space`).\n\
             # Names: the controller file's fields {}.\n\
             # `log = true` searches on a log scale.\n",
            tunable_names().collect::<Vec<_>>().join(", ")
        );
        text.push_str(&toml::to_string(self).unwrap_or_default());
        text
    }

    /// Parses and checks a search space file's text.
    pub fn from_toml(text: &str) -> Result<Self, TuneError> {
        let space: Self =
            toml::from_str(text).map_err(|e| space_error("file", e.message().to_string()))?;
        space.check()?;
        Ok(space)
    }

    /// The controller kind, checked.
    pub fn kind(&self) -> Result<ControllerKind, TuneError> {
        ControllerKind::from_name(&self.controller).ok_or_else(|| {
            space_error(
                "controller",
                format!(
                    "`{}` is not one of {}",
                    self.controller,
                    ControllerKind::NAMED.map(ControllerKind::name).join(", ")
                ),
            )
        })
    }

    /// Checks every field against the controller it tunes; the error names the field.
    pub fn check(&self) -> Result<(), TuneError> {
        let kind = self.kind()?;
        let base = base_params(kind, &WireParams::thesis_table1());
        if self.parameters.is_empty() {
            return Err(space_error("parameter", "at least one parameter to tune"));
        }
        if self.training.is_empty() {
            return Err(space_error("training", "at least one training scenario"));
        }
        if !(1..=100_000).contains(&self.evaluations) {
            return Err(space_error("evaluations", "1 to 100,000"));
        }
        for (i, p) in self.parameters.iter().enumerate() {
            let field = format!("parameter[{i}] ({})", p.name);
            let Some(t) = tunable(&p.name) else {
                return Err(space_error(
                    field,
                    format!(
                        "not a tunable field; one of {}",
                        tunable_names().collect::<Vec<_>>().join(", ")
                    ),
                ));
            };
            if !(t.applies)(&base) {
                return Err(space_error(
                    field,
                    format!("`{}` has no such field", self.controller),
                ));
            }
            if !(p.min.is_finite() && p.max.is_finite() && p.min < p.max) {
                return Err(space_error(field, "finite bounds with min < max"));
            }
            if p.log && p.min <= 0.0 {
                return Err(space_error(field, "a log scale needs min > 0"));
            }
            if self.parameters[..i].iter().any(|q| q.name == p.name) {
                return Err(space_error(field, "listed twice"));
            }
        }
        let known = scenario::all()?;
        for (list, names) in [("training", &self.training), ("held_out", &self.held_out)] {
            for name in names {
                if !known.iter().any(|s| &s.name == name) {
                    return Err(space_error(list, format!("no scenario `{name}`")));
                }
            }
        }
        if let Some(name) = self.held_out.iter().find(|h| self.training.contains(h)) {
            return Err(space_error(
                "held_out",
                format!("`{name}` is also a training scenario"),
            ));
        }
        Ok(())
    }
}

/// The controller parameters `kind` starts from on `model`.
fn base_params(kind: ControllerKind, model: &WireParams<f64>) -> ControllerParams<f64> {
    kind.params(ControllerParams::for_wire(model))
}

impl Parameter {
    /// Normalised coordinate (0 to 1) of a value.
    fn normalise(&self, value: f64) -> f64 {
        let u = if self.log {
            (value.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (value - self.min) / (self.max - self.min)
        };
        if u.is_finite() {
            u.clamp(0.0, 1.0)
        } else {
            0.5
        }
    }

    /// The value at a normalised coordinate (clamped to [0, 1]).
    fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.log {
            (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + u * (self.max - self.min)
        }
    }
}

/// One training or held-out run of a setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFigures {
    /// Scenario.
    pub scenario: String,
    /// RMS of reference − true angle, rad.
    pub rms_error_rad: f64,
    /// Faults.
    pub faults: Vec<String>,
    /// True wire temperature over T_max, °C (`None` without a cap).
    pub over_t_max_c: Option<f64>,
}

impl RunFigures {
    /// This run's term of the objective (see the module docs).
    pub fn objective(&self) -> f64 {
        let fault = if self.faults.is_empty() {
            0.0
        } else {
            FAULT_PENALTY_RAD
        };
        let over = self
            .over_t_max_c
            .map_or(0.0, |c| (c - OVER_T_MAX_MARGIN_C).max(0.0));
        self.rms_error_rad + fault + OVER_T_MAX_PENALTY_RAD_PER_C * over
    }
}

/// What a search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneResult {
    /// The controller tuned.
    pub controller: String,
    /// The search space's seed and budget, as run.
    pub seed: u64,
    /// Evaluations made (fewer than the budget when stopped).
    pub evaluations: usize,
    /// Whether a stop request ended the search early.
    pub stopped: bool,
    /// The parameters found (name, value), in the search space's order.
    pub found: Vec<(String, f64)>,
    /// The shipped values of the same parameters, for comparison.
    pub shipped: Vec<(String, Option<f64>)>,
    /// The objective of the best setting, and of the shipped one.
    pub objective: f64,
    /// The shipped setting's objective on the same training runs.
    pub shipped_objective: f64,
    /// Every evaluation's objective, in order (within a generation, sorted).
    pub history: Vec<f64>,
    /// The best setting on the training runs.
    pub training: Vec<RunFigures>,
    /// The best setting on the held-out runs.
    pub held_out: Vec<RunFigures>,
    /// The shipped setting on the held-out runs.
    pub held_out_shipped: Vec<RunFigures>,
    /// The controller parameters found (the file `tune` writes).
    #[serde(skip)]
    pub params: Option<ControllerParams<f64>>,
}

/// One run of `params` on `sc`, seed 1 as the suite.
fn run_figures(sc: &Scenario, params: &ControllerParams<f64>) -> Result<RunFigures, ModelError> {
    let m = metrics(&scenario::run(sc, *params, 1)?);
    Ok(RunFigures {
        scenario: sc.name.clone(),
        rms_error_rad: m.rms_error_rad,
        faults: m.faults,
        over_t_max_c: m.over_t_max_c,
    })
}

/// The runs of `params` on `scenarios`, in parallel.
fn evaluate(
    params: &ControllerParams<f64>,
    scenarios: &[Scenario],
) -> Result<Vec<RunFigures>, ModelError> {
    use rayon::prelude::*;
    scenarios
        .par_iter()
        .map(|sc| run_figures(sc, params))
        .collect()
}

fn mean_objective(runs: &[RunFigures]) -> f64 {
    runs.iter().map(RunFigures::objective).sum::<f64>() / runs.len().max(1) as f64
}

fn named(names: &[String]) -> Result<Vec<Scenario>, TuneError> {
    let all = scenario::all()?;
    names
        .iter()
        .map(|n| {
            all.iter()
                .find(|s| &s.name == n)
                .cloned()
                .ok_or_else(|| space_error("training", format!("no scenario `{n}`")))
        })
        .collect()
}

/// The setting at normalised coordinates `u` on top of `base`.
fn setting(space: &SearchSpace, base: &ControllerParams<f64>, u: &[f64]) -> ControllerParams<f64> {
    let mut p = *base;
    for (param, &x) in space.parameters.iter().zip(u) {
        if let Some(t) = tunable(&param.name) {
            (t.set)(&mut p, param.value(x));
        }
    }
    p
}

/// A checked search space with its scenarios built once: the training and
/// held-out runs, the controller's model and the setting the search starts
/// from. What the search, [`Prepared::evaluate_values`] and a grid share.
pub struct Prepared<'a> {
    space: &'a SearchSpace,
    training: Vec<Scenario>,
    held_out: Vec<Scenario>,
    model: WireParams<f64>,
    base: ControllerParams<f64>,
}

impl<'a> Prepared<'a> {
    /// Checks `space` and builds its scenarios.
    pub fn new(space: &'a SearchSpace) -> Result<Self, TuneError> {
        space.check()?;
        let training = named(&space.training)?;
        let held_out = named(&space.held_out)?;
        let model = training
            .first()
            .map_or_else(WireParams::thesis_table1, |s| s.controller_model);
        let base = base_params(space.kind()?, &model);
        Ok(Self {
            space,
            training,
            held_out,
            model,
            base,
        })
    }

    /// The objective of the setting at normalised coordinates `u` (clamped to
    /// [0, 1]) on the training runs, run one after the other, with the runs
    /// (none for a setting the controller refuses).
    fn score(&self, u: &[f64]) -> Result<(f64, Vec<RunFigures>), ModelError> {
        let p = setting(self.space, &self.base, u);
        if JointConfig::try_new(self.model, p).is_err() {
            return Ok((REFUSED_OBJECTIVE, Vec::new()));
        }
        let runs = self
            .training
            .iter()
            .map(|sc| run_figures(sc, &p))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((mean_objective(&runs), runs))
    }

    /// The objective of one setting (`values` in the search space's units and
    /// order) on the training runs, with the runs: what the search minimises,
    /// for a grid or a hand-made setting to be compared with it.
    pub fn evaluate_values(&self, values: &[f64]) -> Result<(f64, Vec<RunFigures>), TuneError> {
        let parameters = &self.space.parameters;
        if values.len() != parameters.len() {
            return Err(space_error(
                "parameter",
                format!(
                    "{} values for {} parameters",
                    values.len(),
                    parameters.len()
                ),
            ));
        }
        let u: Vec<f64> = parameters
            .iter()
            .zip(values)
            .map(|(p, &v)| p.normalise(v))
            .collect();
        Ok(self.score(&u)?)
    }
}

/// Runs the search. `progress(evaluations_done, best_objective)` is called
/// after each generation; a non-zero `stop` ends the search after the
/// generation under way (the best so far is returned, `stopped` set).
pub fn tune(
    space: &SearchSpace,
    stop: &AtomicUsize,
    mut progress: impl FnMut(usize, f64),
) -> Result<TuneResult, TuneError> {
    let prepared = Prepared::new(space)?;
    let (training, held_out, base) = (&prepared.training, &prepared.held_out, prepared.base);
    let start: Vec<f64> = space
        .parameters
        .iter()
        .map(|p| {
            let shipped = tunable(&p.name).and_then(|t| (t.get)(&base));
            shipped.map_or(0.5, |v| p.normalise(v))
        })
        .collect();
    let shipped_training = evaluate(&base, training)?;
    let shipped_objective = mean_objective(&shipped_training);
    let history = Mutex::new(Vec::<f64>::new());
    let failure = Mutex::new(None::<ModelError>);
    let objective = |x: &DVector<f64>| -> f64 {
        let clamped: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let outside: f64 = x.iter().zip(&clamped).map(|(a, b)| (a - b).powi(2)).sum();
        let value = match prepared.score(&clamped) {
            Ok((value, _)) => value,
            Err(e) => {
                if let Ok(mut f) = failure.lock() {
                    f.get_or_insert(e);
                }
                REFUSED_OBJECTIVE
            }
        } + outside;
        if let Ok(mut h) = history.lock() {
            h.push(value);
        }
        value
    };
    let mut cma = CMAESOptions::new(start.clone(), 0.2)
        .seed(space.seed)
        .max_function_evals(space.evaluations)
        .build(objective)
        .map_err(|e| TuneError::Optimizer(format!("{e:?}")))?;
    let mut stopped = false;
    let mut sorted_to = 0;
    loop {
        let ended = cma.next_parallel();
        // Evaluation order within a generation depends on the threads: sort it.
        if let Ok(mut h) = history.lock() {
            let n = h.len();
            if let Some(generation) = h.get_mut(sorted_to..n) {
                generation.sort_by(f64::total_cmp);
            }
            sorted_to = n;
        }
        let best = cma
            .overall_best_individual()
            .map_or(f64::INFINITY, |b| b.value);
        progress(cma.function_evals(), best);
        if ended.is_some() || cma.function_evals() >= space.evaluations {
            break;
        }
        if stop.load(Ordering::Relaxed) != 0 {
            stopped = true;
            break;
        }
    }
    if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e.into());
    }
    let best_u: Vec<f64> = cma.overall_best_individual().map_or(start.clone(), |b| {
        b.point.iter().map(|v| v.clamp(0.0, 1.0)).collect()
    });
    // The shipped setting is a candidate too: a search that found nothing better keeps it.
    let found_params = setting(space, &base, &best_u);
    let found_training = evaluate(&found_params, training)?;
    let (params, training_runs) = if mean_objective(&found_training) <= shipped_objective {
        (found_params, found_training)
    } else {
        (base, shipped_training)
    };
    let values = |p: &ControllerParams<f64>| -> Vec<Option<f64>> {
        space
            .parameters
            .iter()
            .map(|q| tunable(&q.name).and_then(|t| (t.get)(p)))
            .collect()
    };
    let found: Vec<(String, f64)> = space
        .parameters
        .iter()
        .zip(values(&params))
        .map(|(q, v)| (q.name.clone(), v.unwrap_or(f64::NAN)))
        .collect();
    let shipped: Vec<(String, Option<f64>)> = space
        .parameters
        .iter()
        .zip(values(&base))
        .map(|(q, v)| (q.name.clone(), v))
        .collect();
    let evaluations = cma.function_evals();
    drop(cma);
    Ok(TuneResult {
        controller: space.controller.clone(),
        seed: space.seed,
        evaluations,
        stopped,
        found,
        shipped,
        objective: mean_objective(&training_runs),
        shipped_objective,
        history: history.into_inner().unwrap_or_default(),
        training: training_runs,
        held_out: evaluate(&params, held_out)?,
        held_out_shipped: evaluate(&base, held_out)?,
        params: Some(params),
    })
}

/// The objective of every evaluation and the best so far, as SVG (log scale).
pub fn history_svg(result: &TuneResult) -> Result<String, String> {
    use plotters::prelude::*;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (900, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let values: Vec<f64> = result
            .history
            .iter()
            .map(|v| v.max(1e-6))
            .filter(|v| v.is_finite())
            .collect();
        let hi = values.iter().copied().fold(1e-3f64, f64::max) * 1.5;
        let lo = values.iter().copied().fold(hi, f64::min) / 1.5;
        let n = values.len().max(1) as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "smartjoint tune {} — objective over {} evaluations (seed {}); shipped {:.4}, found {:.4}",
                    result.controller, result.evaluations, result.seed, result.shipped_objective, result.objective
                ),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n, (lo..hi).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc("evaluation")
            .y_desc("objective (rad)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.3}"))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                values
                    .iter()
                    .enumerate()
                    .map(|(i, &v)| Circle::new((i as f64, v), 2, BLUE.mix(0.5).filled())),
            )
            .map_err(|e| e.to_string())?
            .label("each evaluation")
            .legend(|(x, y)| Circle::new((x + 6, y), 3, BLUE.mix(0.5).filled()));
        let mut best = f64::INFINITY;
        let best_line: Vec<(f64, f64)> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                best = best.min(v);
                (i as f64, best)
            })
            .collect();
        chart
            .draw_series(LineSeries::new(best_line, RED.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label("best so far")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 12, y)], RED.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                [
                    (0.0, result.shipped_objective),
                    (n, result.shipped_objective),
                ],
                BLACK.stroke_width(1),
            ))
            .map_err(|e| e.to_string())?
            .label("shipped setting")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 12, y)], BLACK));
        crate::report::legend_box(&mut chart)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}

/// A Markdown report: the parameters found against the shipped ones, the
/// training and held-out figures side by side.
pub fn report_markdown(result: &TuneResult) -> String {
    let mut md =
        format!(
        "# smartjoint tune: {}\n\n{} evaluations (seed {}){}; objective {:.5} (shipped {:.5}).\n\n\
         | parameter | found | shipped |\n|---|---|---|\n",
        result.controller,
        result.evaluations,
        result.seed,
        if result.stopped { ", stopped early" } else { "" },
        result.objective,
        result.shipped_objective
    );
    for ((name, found), (_, shipped)) in result.found.iter().zip(&result.shipped) {
        let shipped = shipped.map_or("—".to_string(), |v| format!("{v:.6}"));
        md.push_str(&format!("| `{name}` | {found:.6} | {shipped} |\n"));
    }
    let table = |md: &mut String,
                 title: &str,
                 runs: &[RunFigures],
                 against: Option<&[RunFigures]>| {
        if runs.is_empty() {
            return;
        }
        md.push_str(&format!(
            "\n## {title}\n\n| scenario | RMS (rad) | faults | over T_max (°C) |{}\n|---|---|---|---|{}\n",
            if against.is_some() { " shipped RMS (rad) |" } else { "" },
            if against.is_some() { "---|" } else { "" }
        ));
        for (i, r) in runs.iter().enumerate() {
            let shipped = against
                .and_then(|a| a.get(i))
                .map_or(String::new(), |s| format!(" {:.4} |", s.rms_error_rad));
            md.push_str(&format!(
                "| {} | {:.4} | {} | {} |{}\n",
                r.scenario,
                r.rms_error_rad,
                if r.faults.is_empty() {
                    "—".to_string()
                } else {
                    r.faults.join(", ")
                },
                r.over_t_max_c
                    .map_or("—".to_string(), |c| format!("{c:.1}")),
                shipped
            ));
        }
    };
    table(&mut md, "Training (tuned on)", &result.training, None);
    table(
        &mut md,
        "Held out (never tuned on)",
        &result.held_out,
        Some(&result.held_out_shipped),
    );
    md
}
