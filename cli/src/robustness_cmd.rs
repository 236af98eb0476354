//! `smartjoint robustness`: Monte Carlo over plant parameters, and `merge` of shards.

use crate::error::CliError;
use crate::output::{json, warn};
use indicatif::ProgressBar;
use smartjoint::experiments::robustness::{self, Study, MAX_RUNS};
use smartjoint::experiments::{config, files, scenario};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The most worker threads (`--threads`).
const MAX_THREADS: usize = 256;

/// Monte Carlo robustness: plant parameters drawn around nominal, the DISMC and the tuned PID with the preview on each draw.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    merge: Option<Merge>,
    /// Number of draws (1 to 1,000,000).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=MAX_RUNS))]
    runs: u64,
    /// Relative spread of each parameter, 0 ≤ s < 1 (0.1 = ±10 %).
    #[arg(long, default_value_t = 0.1, value_parser = parse_spread)]
    spread: f64,
    /// Scenario.
    #[arg(long, default_value = "sine-0.04")]
    scenario: String,
    /// Seed of the draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads, 1 to 256 (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS as u64))]
    threads: Option<usize>,
    /// Run only shard i of n (1 ≤ i ≤ n ≤ runs), e.g. 2/4. Without it, a Slurm job
    /// array (SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT
    /// or _MAX) or a Kubernetes Indexed Job (JOB_COMPLETION_INDEX with --shard-count)
    /// names the shard.
    #[arg(long)]
    shard: Option<String>,
    /// The number of shards of a Kubernetes Indexed Job (its `completions`).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_RUNS))]
    shard_count: Option<u64>,
    /// Controller parameter file (TOML; `smartjoint params controller` prints
    /// one), the same for every draw; default: the defaults on the nominal model.
    #[arg(long)]
    controller_params: Option<PathBuf>,
    /// The rig's internal step for every draw, s (1e-4 to 0.01; default: the
    /// scenario's 0.001). Coarser is a screening mode: faster and approximate
    /// (0.005: ≈ 4× faster, the statistics within a few per cent, each draw
    /// not; BENCHMARKS-HISTORY.md). The thesis table always runs at 0.001.
    #[arg(long)]
    internal_step_s: Option<f64>,
    /// An oracle reference instead of a robustness study: the controller's
    /// model takes these quantities from each drawn plant (`all`, or a comma
    /// list of convection, resistance, specific-heat, stress-influence,
    /// recoverable-strain, temperatures). Shows what knowing them is worth;
    /// a real controller does not know its plant.
    #[arg(long, value_parser = parse_oracle, conflicts_with = "commission")]
    oracle: Option<Oracle>,
    /// Commission each draw first (`smartjoint commission`'s experiment on
    /// the drawn plant through the emulated bench's sensor models, the room
    /// thermometer ± 0.5 °C), then control it on the identified model with
    /// the defaults for it. A refused commissioning counts as a fault.
    #[arg(long, conflicts_with = "controller_params")]
    commission: bool,
    /// Output directory (robustness.json, robustness.svg).
    #[arg(long, default_value = "out/robustness")]
    out: PathBuf,
}

#[derive(clap::Subcommand)]
enum Merge {
    /// Combine the JSON files of the shards of one study (all of them).
    Merge {
        /// The shards' robustness.json files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out/robustness")]
        out: PathBuf,
    },
}

fn parse_spread(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && (0.0..1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{s} is out of range: allowed 0 ≤ spread < 1"))
    }
}

/// The quantities of `--oracle` (one value holding a list, for clap).
#[derive(Clone)]
struct Oracle(Vec<robustness::Known>);

/// `all` or a comma list of [`robustness::Known`] names.
fn parse_oracle(s: &str) -> Result<Oracle, String> {
    if s.trim() == "all" {
        return Ok(Oracle(robustness::Known::ALL.to_vec()));
    }
    s.split(',')
        .map(|name| {
            robustness::Known::from_name(name.trim()).ok_or_else(|| {
                format!(
                    "`{}` is not a drawn quantity (all, {})",
                    name.trim(),
                    robustness::Known::names(&robustness::Known::ALL)
                )
            })
        })
        .collect::<Result<_, _>>()
        .map(Oracle)
}

/// `i/n` with 1 ≤ i ≤ n ≤ runs.
fn parse_shard(s: &str, runs: u64) -> Result<(u64, u64), CliError> {
    let bad = || {
        CliError::Usage(format!(
            "--shard {s}: expected i/n with 1 ≤ i ≤ n ≤ --runs ({runs})"
        ))
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n) = (
        i.trim().parse::<u64>().map_err(|_| bad())?,
        n.trim().parse::<u64>().map_err(|_| bad())?,
    );
    if (1..=n).contains(&i) && n <= runs {
        Ok((i, n))
    } else {
        Err(bad())
    }
}

/// The scheduler variables a job array sets (all read, so a stale one is seen).
const SCHEDULER_VARIABLES: [&str; 6] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX",
];

/// The shard `i/n` a job array gives this task, if it runs in one: Slurm
/// (`SLURM_ARRAY_TASK_ID` from `SLURM_ARRAY_TASK_MIN` in steps of
/// `SLURM_ARRAY_TASK_STEP`, counted by `SLURM_ARRAY_TASK_COUNT` or up to
/// `SLURM_ARRAY_TASK_MAX`), or a Kubernetes Indexed Job
/// (`JOB_COMPLETION_INDEX` from 0, counted by `--shard-count`). A variable
/// that is not a whole number (or not UTF-8), variables that disagree, both
/// schedulers at once, or `--shard-count` without an index are errors naming
/// the variable: never a silent full study.
fn job_array_shard(
    env: &dyn Fn(&str) -> Option<std::ffi::OsString>,
    shard_count: Option<u64>,
) -> Result<Option<String>, CliError> {
    let number = |name: &str| -> Result<Option<u64>, CliError> {
        let Some(raw) = env(name) else {
            return Ok(None);
        };
        let text = raw.to_str().ok_or_else(|| {
            CliError::Usage(format!(
                "{name}={raw:?}: expected a whole number (not UTF-8)"
            ))
        })?;
        text.trim()
            .parse::<u64>()
            .map(Some)
            .map_err(|_| CliError::Usage(format!("{name}={text}: expected a whole number")))
    };
    let values: Vec<Option<u64>> = SCHEDULER_VARIABLES
        .iter()
        .map(|n| number(n))
        .collect::<Result<_, _>>()?;
    let [id, min, max, count, step, k8s_index] = values[..] else {
        return Err(CliError::Failed("scheduler variables".into()));
    };
    if id.is_none() {
        if let Some(name) = SCHEDULER_VARIABLES[1..5]
            .iter()
            .zip(&values[1..5])
            .find_map(|(n, v)| v.map(|_| n))
        {
            return Err(CliError::Usage(format!(
                "{name} is set but SLURM_ARRAY_TASK_ID is not: not a Slurm array task?"
            )));
        }
    }
    if let Some(id) = id {
        if k8s_index.is_some() {
            return Err(CliError::Usage(
                "SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX are both set: one scheduler names the shard".into(),
            ));
        }
        return slurm_shard(id, min, max, count, step).map(Some);
    }
    match (k8s_index, shard_count) {
        (Some(index), Some(count)) => {
            if index >= count {
                return Err(CliError::Usage(format!(
                    "JOB_COMPLETION_INDEX={index} is not below --shard-count {count}"
                )));
            }
            Ok(Some(format!("{}/{count}", index.saturating_add(1))))
        }
        (Some(_), None) => Err(CliError::Usage(
            "JOB_COMPLETION_INDEX is set: give the job's completions as --shard-count".into(),
        )),
        (None, Some(n)) => Err(CliError::Usage(format!(
            "--shard-count {n} without JOB_COMPLETION_INDEX: this is not an Indexed Job task (give --shard i/{n} to run one shard)"
        ))),
        (None, None) => Ok(None),
    }
}

/// The shard `i/n` of Slurm array task `id` (`--array=MIN-MAX:STEP`, COUNT tasks).
fn slurm_shard(
    id: u64,
    min: Option<u64>,
    max: Option<u64>,
    count: Option<u64>,
    step: Option<u64>,
) -> Result<String, CliError> {
    let min = min.unwrap_or(0);
    let step = step.unwrap_or(1);
    if step == 0 {
        return Err(CliError::Usage(
            "SLURM_ARRAY_TASK_STEP=0: expected 1 or more".into(),
        ));
    }
    let from_max = match max {
        Some(max) if max >= min => Some(((max - min) / step).saturating_add(1)),
        Some(max) => {
            return Err(CliError::Usage(format!(
                "SLURM_ARRAY_TASK_MAX={max} is below SLURM_ARRAY_TASK_MIN={min}"
            )))
        }
        None => None,
    };
    let count = match (count, from_max) {
        (Some(c), Some(m)) if c != m => {
            return Err(CliError::Usage(format!(
                "SLURM_ARRAY_TASK_COUNT={c} disagrees with SLURM_ARRAY_TASK_MIN={min}, _MAX and _STEP={step} ({m} tasks)"
            )))
        }
        (Some(c), _) => c,
        (None, Some(m)) => m,
        (None, None) => {
            return Err(CliError::Usage(
                "SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor a SLURM_ARRAY_TASK_MAX ≥ _MIN".into(),
            ))
        }
    };
    let offset = id.checked_sub(min).ok_or_else(|| {
        CliError::Usage(format!(
            "SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}"
        ))
    })?;
    if offset % step != 0 {
        return Err(CliError::Usage(format!(
            "SLURM_ARRAY_TASK_ID={id} is not on the array's steps (from {min} in steps of {step})"
        )));
    }
    let index = offset / step;
    if index >= count {
        return Err(CliError::Usage(format!(
            "SLURM_ARRAY_TASK_ID={id} is task {} of an array of {count}",
            index.saturating_add(1)
        )));
    }
    Ok(format!("{}/{count}", index.saturating_add(1)))
}

/// The draws this task runs and the stem of its files: the whole study, or
/// the shard `--shard` or the job array names.
fn shard_of(args: &Args) -> Result<(std::ops::Range<u64>, String), CliError> {
    let (shard, from_scheduler) = match &args.shard {
        Some(s) => (Some(s.clone()), false),
        None => (
            job_array_shard(&|name| std::env::var_os(name), args.shard_count)?,
            true,
        ),
    };
    Ok(match &shard {
        None => (0..args.runs, "robustness".to_string()),
        Some(s) => {
            let (i, n) = parse_shard(s, args.runs).map_err(|e| {
                if from_scheduler {
                    CliError::Usage(format!(
                        "the job array makes this task shard {s}, but a study of --runs {} has at most {} shards (one draw each)",
                        args.runs, args.runs
                    ))
                } else {
                    e
                }
            })?;
            let range = robustness::shard_range(args.runs, i, n)
                .ok_or_else(|| CliError::Usage(format!("--shard {s}: out of range")))?;
            (range, format!("robustness-shard-{i}-of-{n}"))
        }
    })
}

/// The study's scenario, at `--internal-step-s` when given.
fn study_scenario(args: &Args) -> Result<scenario::Scenario, CliError> {
    let mut sc = scenario::by_name(&args.scenario)?.ok_or_else(|| {
        CliError::Usage(format!(
            "no scenario `{}` (`smartjoint simulate list` lists them)",
            args.scenario
        ))
    })?;
    if let Some(step) = args.internal_step_s {
        sc.plant.internal_step_s = step;
        sc.plant.validate()?;
    }
    Ok(sc)
}

/// A pool of `threads` workers (all cores without).
pub(crate) fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(t);
    }
    pool.build()
        .map_err(|e| CliError::Failed(format!("thread pool: {e}")))
}

pub fn run(args: Args) -> Result<(), CliError> {
    if let Some(Merge::Merge { files, out }) = args.merge {
        return merge(&files, &out);
    }
    let sc = study_scenario(&args)?;
    let model = sc.controller_model;
    let controller = args
        .controller_params
        .as_ref()
        .map(|path| {
            config::read(&path.to_string_lossy(), |p, t| {
                config::parse_controller(p, t, &model)
            })
        })
        .transpose()?;
    // Each draw runs the file as the DISMC and with the baseline's PID gains:
    // a PID file would run under the DISMC's label.
    if let (Some(p), Some(path)) = (&controller, &args.controller_params) {
        if !robustness::CONTROLLERS.iter().all(|k| k.fits(p)) {
            return Err(CliError::Usage(format!(
                "--controller-params {}: its law is the PID; robustness runs a DISMC file (and the PID baseline beside it)",
                path.display()
            )));
        }
    }
    let (range, stem) = shard_of(&args)?;
    files::prepare_dir(
        &args.out,
        &[&format!("{stem}.json"), &format!("{stem}.svg")],
    )?;
    let pool = thread_pool(args.threads)?;
    let bar = ProgressBar::new(range.end - range.start);
    let start = Instant::now();
    let oracle = args.oracle.map(|o| o.0).unwrap_or_default();
    if !oracle.is_empty() {
        warn(format!(
            "oracle reference, not a robustness result: the controller's model knows each draw's {}",
            robustness::Known::names(&oracle)
        ));
    }
    let stop = crate::signals::interrupt_flag()?;
    let stopped = || stop.load(std::sync::atomic::Ordering::Relaxed) != 0;
    let source = if args.commission {
        robustness::ModelSource::Commissioned
    } else {
        robustness::ModelSource::Oracle(&oracle)
    };
    let drawn = pool.install(|| {
        robustness::run_stoppable(
            &sc,
            controller,
            source,
            args.spread,
            args.seed,
            args.runs,
            range,
            &|| bar.inc(1),
            &stopped,
        )
    });
    bar.finish_and_clear();
    let study = match drawn {
        Err(smartjoint::model::ModelError::Stopped) => {
            let sig = crate::signals::from_flag(stop.load(std::sync::atomic::Ordering::Relaxed));
            warn(format!(
                "smartjoint: robustness stopped by {} after {} of {} draws: no study written",
                crate::signals::name(sig),
                bar.position(),
                bar.length().unwrap_or(0)
            ));
            return Err(CliError::Interrupted(sig));
        }
        other => other?,
    };
    write_study(&study, &args.out, &stem)?;
    warn(format!(
        "{} draws in {:.1} s",
        study.draws.len() / robustness::CONTROLLERS.len(),
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}

fn write_study(study: &Study, out: &Path, stem: &str) -> Result<(), CliError> {
    let text =
        serde_json::to_string_pretty(study).map_err(|e| CliError::Failed(format!("JSON: {e}")))?;
    files::write_atomic(&out.join(format!("{stem}.json")), text.as_bytes())?;
    robustness::histogram_svg(&out.join(format!("{stem}.svg")), study)
        .map_err(|e| CliError::Output(e.to_string()))?;
    let stats: serde_json::Map<String, serde_json::Value> = study
        .stats
        .iter()
        .map(|(k, s)| (k.clone(), serde_json::to_value(s).unwrap_or_default()))
        .collect();
    json(&serde_json::json!({
        "scenario": study.scenario, "spread": study.spread, "seed": study.seed,
        "draws": study.draws.len() / robustness::CONTROLLERS.len(),
        "total_runs": study.total_runs, "internal_step_s": study.internal_step_s,
        "oracle": study.oracle, "commissioned": study.commissioned,
        "stats": stats, "hottest": study.hottest,
    }))
}

/// The most a shard's robustness.json may hold, bytes (1 GiB; a study of
/// the 1,000,000 draws `--runs` allows writes ≈ 350 MB).
const MAX_STUDY_FILE_BYTES: u64 = 1 << 30;

fn merge(paths: &[PathBuf], out: &Path) -> Result<(), CliError> {
    let parts = paths
        .iter()
        .map(|f| {
            let text = files::read_text(f, MAX_STUDY_FILE_BYTES)
                .map_err(|e| CliError::Usage(format!("{}: {e}", f.display())))?;
            let study = serde_json::from_str::<Study>(&text)
                .map_err(|e| CliError::Usage(format!("{}: {e}", f.display())))?;
            Ok::<_, CliError>((f.display().to_string(), study))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let study = robustness::merge(parts).map_err(|e| CliError::Usage(e.to_string()))?;
    files::prepare_dir(out, &["robustness.json", "robustness.svg"])?;
    write_study(&study, out, "robustness")
}

#[cfg(test)]
mod tests {
    use super::job_array_shard;
    use std::ffi::OsString;
    use std::os::unix::ffi::OsStringExt;

    /// The shard (or the error) these variables give.
    fn shard(vars: &[(&str, &str)], count: Option<u64>) -> Result<Option<String>, String> {
        let env = |name: &str| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| OsString::from(v))
        };
        job_array_shard(&env, count).map_err(|e| e.to_string())
    }

    #[test]
    fn a_stepped_slurm_array_names_each_task_once() {
        // `--array=0-14:2`: tasks 0, 2, …, 14 are shards 1 to 8 of 8.
        let shards: Vec<_> = (0..=14)
            .step_by(2)
            .map(|id| {
                let id = id.to_string();
                shard(
                    &[
                        ("SLURM_ARRAY_TASK_ID", &id),
                        ("SLURM_ARRAY_TASK_MIN", "0"),
                        ("SLURM_ARRAY_TASK_MAX", "14"),
                        ("SLURM_ARRAY_TASK_STEP", "2"),
                        ("SLURM_ARRAY_TASK_COUNT", "8"),
                    ],
                    None,
                )
                .expect("a shard")
                .expect("in an array")
            })
            .collect();
        let expected: Vec<String> = (1..=8).map(|i| format!("{i}/8")).collect();
        assert_eq!(shards, expected);
        // Without _COUNT the count comes from _MIN, _MAX and _STEP.
        let s = shard(
            &[
                ("SLURM_ARRAY_TASK_ID", "7"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_MAX", "9"),
                ("SLURM_ARRAY_TASK_STEP", "3"),
            ],
            None,
        );
        assert_eq!(s, Ok(Some("3/3".into())));
    }

    #[test]
    fn junk_or_conflicting_scheduler_variables_are_errors_naming_the_variable() {
        let base = [
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "14"),
        ];
        for (vars, count, says) in [
            (
                vec![("SLURM_ARRAY_TASK_ID", "x")],
                None,
                "SLURM_ARRAY_TASK_ID=x",
            ),
            (
                vec![("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_STEP", "2")],
                None,
                "not on the array's steps",
            ),
            (
                vec![("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_STEP", "0")],
                None,
                "SLURM_ARRAY_TASK_STEP=0",
            ),
            (
                vec![
                    ("SLURM_ARRAY_TASK_ID", "2"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                None,
                "SLURM_ARRAY_TASK_COUNT=4 disagrees",
            ),
            (
                vec![("SLURM_ARRAY_TASK_ID", "2"), ("JOB_COMPLETION_INDEX", "1")],
                None,
                "both set",
            ),
            (
                vec![("SLURM_ARRAY_TASK_MIN", "1")],
                None,
                "SLURM_ARRAY_TASK_ID is not",
            ),
            (
                vec![("JOB_COMPLETION_INDEX", "4")],
                Some(4),
                "not below --shard-count 4",
            ),
            (
                vec![],
                Some(4),
                "--shard-count 4 without JOB_COMPLETION_INDEX",
            ),
        ] {
            let mut all: Vec<(&str, &str)> = vars.clone();
            if vars.iter().any(|(k, _)| *k == "SLURM_ARRAY_TASK_ID") {
                all.extend(base);
            }
            let e = shard(&all, count).expect_err("an error");
            assert!(e.contains(says), "{vars:?}: {e}");
        }
        // Not UTF-8: named, never ignored.
        let env = |name: &str| {
            (name == "SLURM_ARRAY_TASK_ID").then(|| OsString::from_vec(vec![0x31, 0xff]))
        };
        let e = job_array_shard(&env, None)
            .expect_err("an error")
            .to_string();
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID") && e.contains("not UTF-8"),
            "{e}"
        );
        // No scheduler: the whole study.
        assert_eq!(shard(&[], None), Ok(None));
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1000, ..Default::default() })]

        /// Any values of the scheduler variables, bytes included: a shard
        /// within the array, or an error; never a panic.
        #[test]
        fn any_scheduler_variables_give_a_shard_or_an_error(
            values in prop::collection::vec(
                prop::option::of(prop_oneof![
                    (0u64..20).prop_map(|v| v.to_string().into_bytes()),
                    prop::collection::vec(any::<u8>(), 0..6),
                    Just(u64::MAX.to_string().into_bytes()),
                ]),
                6,
            ),
            count in prop::option::of(0u64..20),
        ) {
            let names = super::SCHEDULER_VARIABLES;
            let env = |name: &str| {
                names.iter().position(|n| *n == name)
                    .and_then(|i| values[i].clone())
                    .map(OsString::from_vec)
            };
            if let Ok(Some(s)) = job_array_shard(&env, count) {
                let (i, n) = s.split_once('/').expect("i/n");
                let (i, n): (u64, u64) = (i.parse().expect("i"), n.parse().expect("n"));
                prop_assert!(1 <= i && i <= n, "{s}");
            }
        }
    }
}
