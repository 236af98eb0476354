//! `smartjoint thesis`: every scenario with every controller, the ablation,
//! and the files they leave (CSV, SVG, report.md, summary.json). The suite owns
//! its output directory (see [`crate::files`]): stale files of its previous run
//! are removed first and `summary.json` is written last.
//!
//! The runs go in two parallel rounds: `dismc` and `pid` on every scenario,
//! then the others, each reusing the recording of the most similar first-round
//! run ([`scenario::run_reusing`]): an ablation variant or `pid-preview` sets
//! the same currents as its base for a while (often the whole run, when the
//! part taken away never acts there), and those rig steps are not simulated
//! again. The results are identical either way.

use crate::files::{self, OwnedDir};
use crate::metrics::{metrics, Metrics};
use crate::report::{write_csv, write_svg, ScenarioSummary, Summary};
use crate::run::Recording;
use crate::scenario::{self, ControllerKind, Scenario};
use rayon::prelude::*;
use smartjoint_core::ControllerParams;
use smartjoint_model::error::ModelError;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

pub use crate::ablation::{Ablation, ABLATION_SCENARIOS};

/// Everything `smartjoint thesis` measured.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteResult {
    /// The `summary.json` entries.
    pub summary: Summary,
    /// (scenario, ablation, metrics).
    pub ablation: Vec<(String, Ablation, Metrics)>,
    /// The text of report.md.
    pub report_md: String,
    /// Rig steps of all runs (one per joint and controller sample) and how
    /// many of them were taken from a recording instead of simulated.
    pub steps_reused: (usize, usize),
}

enum Job<'a> {
    Main(&'a Scenario, ControllerKind),
    Ablation(&'a Scenario, Ablation),
}

impl<'a> Job<'a> {
    fn scenario(&self) -> &'a Scenario {
        match self {
            Self::Main(s, _) | Self::Ablation(s, _) => s,
        }
    }

    /// The main run of the same scenario whose recording this job reuses
    /// (the kind most like it, so their currents agree the longest): none
    /// for `dismc` and `pid`, which run first.
    fn base(&self) -> Option<ControllerKind> {
        match self {
            Self::Main(_, ControllerKind::Dismc | ControllerKind::Pid) => None,
            Self::Main(_, ControllerKind::PidPreview) => Some(ControllerKind::Pid),
            Self::Main(..) | Self::Ablation(..) => Some(ControllerKind::Dismc),
        }
    }
}

/// Rig steps of a run's recordings and how many were reused (see
/// [`Recording::steps_reused`]).
fn steps_reused(recordings: &[Recording]) -> (usize, usize) {
    recordings
        .iter()
        .map(Recording::steps_reused)
        .fold((0, 0), add_counts)
}

/// (steps, reused) counts summed.
fn add_counts(a: (usize, usize), b: (usize, usize)) -> (usize, usize) {
    (a.0 + b.0, a.1 + b.1)
}

/// Runs the whole suite into `out_dir`; `progress(done, total)` is called after each run.
/// Once `stop()` is true no further run starts and the result is
/// [`ModelError::Stopped`]: the files of the runs done stay, `summary.json`
/// is not written.
pub fn run_suite(
    out_dir: &Path,
    seed: u64,
    progress: &(dyn Fn(usize, usize) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<SuiteResult, ModelError> {
    let scenarios = scenario::all()?;
    let mut jobs = Vec::new();
    let mut files = vec!["report.md".to_string(), files::COMPLETION_FILE.to_string()];
    for s in &scenarios {
        for k in ControllerKind::ALL {
            jobs.push(Job::Main(s, k));
            files.push(format!("{}-{}.csv", s.name, k.name()));
            files.push(format!("{}-{}.svg", s.name, k.name()));
        }
    }
    // Checked before any work: a read-only or unusable directory fails at once.
    let names: Vec<&str> = files.iter().map(String::as_str).collect();
    let mut dir = OwnedDir::take(out_dir, &names)?;
    let dir_ref = &dir;
    for s in scenarios
        .iter()
        .filter(|s| ABLATION_SCENARIOS.contains(&s.name.as_str()))
    {
        for a in Ablation::ALL {
            jobs.push(Job::Ablation(s, a));
        }
    }
    // An ablation variant whose parameters are those of a main run on the
    // same scenario (every safeguard = `dismc`, − observer = `dismc-no-dob`)
    // is that run: its metrics are taken from it instead of running it again.
    let params = |job: &Job| match job {
        Job::Main(s, k) => k.params(ControllerParams::for_wire(&s.controller_model)),
        Job::Ablation(s, a) => a.apply(ControllerParams::for_wire(&s.controller_model)),
    };
    let same_as: Vec<Option<usize>> = jobs
        .iter()
        .map(|job| match job {
            Job::Main(..) => None,
            Job::Ablation(s, _) => {
                let own = params(job);
                jobs.iter().position(|other| {
                    matches!(other, Job::Main(o, _) if o.name == s.name) && params(other) == own
                })
            }
        })
        .collect();
    let total = same_as.iter().filter(|alias| alias.is_none()).count();
    let done = AtomicUsize::new(0);
    let execute = |job: &Job, base: Option<&[Recording]>| {
        if stop() {
            return Err(ModelError::Stopped);
        }
        let (run, recording) = scenario::run_reusing(job.scenario(), params(job), seed, base)?;
        if let Job::Main(s, k) = job {
            let stem = format!("{}-{}", s.name, k.name());
            write_csv(&dir_ref.path(&format!("{stem}.csv")), &run)?;
            write_svg(
                &dir_ref.path(&format!("{stem}.svg")),
                &format!("{} — {}", s.name, k.name()),
                &run,
            )
            .map_err(|e| ModelError::Io(format!("{stem}.svg: {e}")))?;
        }
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
        Ok::<_, ModelError>((metrics(&run), recording))
    };
    // Two rounds: the runs others reuse, then the others, each taking the
    // rig's steps from its base's recording while their currents agree
    // (identical results, `scenario::run_reusing`).
    let first: Vec<Option<(Metrics, Vec<Recording>)>> = jobs
        .par_iter()
        .zip(same_as.par_iter())
        .map(|(job, alias)| {
            if alias.is_some() || job.base().is_some() {
                return Ok(None);
            }
            execute(job, None).map(Some)
        })
        .collect::<Result<_, ModelError>>()?;
    let recording_of = |job: &Job, kind: ControllerKind| {
        jobs.iter()
            .zip(&first)
            .find_map(|(other, done)| match (other, done) {
                (Job::Main(s, k), Some((_, rec)))
                    if s.name == job.scenario().name && *k == kind =>
                {
                    Some(rec.as_slice())
                }
                _ => None,
            })
    };
    let second: Vec<Option<(Metrics, (usize, usize))>> =
        jobs.par_iter()
            .zip(same_as.par_iter())
            .map(|(job, alias)| match (alias, job.base()) {
                (None, Some(kind)) => execute(job, recording_of(job, kind))
                    .map(|(m, rec)| Some((m, steps_reused(&rec)))),
                _ => Ok(None),
            })
            .collect::<Result<_, ModelError>>()?;
    let reused_total = first
        .iter()
        .flatten()
        .map(|(_, recordings)| steps_reused(recordings))
        .chain(second.iter().flatten().map(|&(_, steps)| steps))
        .fold((0, 0), add_counts);
    let metrics_of: Vec<Option<Metrics>> = first
        .into_iter()
        .zip(second)
        .map(|(a, b)| a.map(|(m, _)| m).or(b.map(|(m, _)| m)))
        .collect();
    let mut summary = Summary {
        scenarios: Vec::new(),
    };
    let mut ablation = Vec::new();
    for (i, job) in jobs.iter().enumerate() {
        let Some(m) = metrics_of[same_as[i].unwrap_or(i)].clone() else {
            return Err(ModelError::Io("a suite run left no metrics".into()));
        };
        match job {
            Job::Main(s, k) => summary
                .scenarios
                .push(ScenarioSummary::new(s, k.name(), &m)),
            Job::Ablation(s, a) => ablation.push((s.name.clone(), *a, m)),
        }
    }
    let report_md = crate::suite_report::markdown(&scenarios, &summary, &ablation)?;
    let json = serde_json::to_string_pretty(&summary).map_err(|e| ModelError::Io(e.to_string()))?;
    for name in files
        .iter()
        .filter(|f| f.ends_with(".csv") || f.ends_with(".svg"))
    {
        dir.record(name);
    }
    dir.write("report.md", report_md.as_bytes())?;
    // Last: its presence marks a complete run.
    dir.finish(json.as_bytes())?;
    Ok(SuiteResult {
        summary,
        ablation,
        report_md,
        steps_reused: reused_total,
    })
}
