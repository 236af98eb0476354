//! `smartjoint tune`: a controller's parameters tuned by CMA-ES on training
//! scenarios (`smartjoint::experiments::tune`), reported beside the shipped
//! setting on the training and held-out scenarios. Writes the tuned
//! controller file, the result (JSON), the objective over the evaluations
//! (SVG) and a report (Markdown); a stop request (Ctrl-C) ends the search
//! after the generation under way and writes the best so far.

use crate::error::CliError;
use crate::output::{json, warn};
use indicatif::{ProgressBar, ProgressStyle};
use smartjoint::experiments::scenario::ControllerKind;
use smartjoint::experiments::tune::{self, SearchSpace};
use smartjoint::experiments::{config, files};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// Tune a controller's parameters on training scenarios (CMA-ES), report them on held-out ones.
#[derive(clap::Args)]
pub struct Args {
    /// The controller to tune (its default search space; `smartjoint params
    /// search-space` prints it). Ignored with --search-space.
    #[arg(long, default_value = "pid-preview", value_parser = crate::simulate::controller_kind())]
    controller: ControllerKind,
    /// A search space file (TOML): the controller, the parameters and their
    /// bounds, the training and held-out scenarios, the budget and the seed.
    #[arg(long)]
    search_space: Option<PathBuf>,
    /// Objective evaluations (each runs every training scenario), 1 to 100,000
    /// (default: the search space's).
    #[arg(long)]
    evaluations: Option<usize>,
    /// Seed of the search (default: the search space's).
    #[arg(long)]
    seed: Option<u64>,
    /// Training scenarios, comma-separated (default: the search space's).
    #[arg(long, value_delimiter = ',')]
    training: Option<Vec<String>>,
    /// Held-out scenarios, comma-separated, never tuned on (default: the search space's).
    #[arg(long, value_delimiter = ',')]
    held_out: Option<Vec<String>>,
    /// Worker threads, 1 to 256 (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "out/tune")]
    out: PathBuf,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mut space = match &args.search_space {
        Some(path) => {
            let text = files::read_text(path, files::MAX_PARAMETER_FILE_BYTES)
                .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
            SearchSpace::from_toml(&text)
                .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?
        }
        None => SearchSpace::default_for(args.controller),
    };
    if let Some(n) = args.evaluations {
        space.evaluations = n;
    }
    if let Some(s) = args.seed {
        space.seed = s;
    }
    if let Some(t) = args.training.clone() {
        space.training = t;
    }
    if let Some(h) = args.held_out.clone() {
        space.held_out = h;
    }
    space.check().map_err(|e| CliError::Usage(e.to_string()))?;
    let stem = format!("tune-{}", space.controller);
    let tuned_file = format!("controller-{}-tuned.toml", space.controller);
    files::prepare_dir(
        &args.out,
        &[
            &format!("{stem}.json"),
            &format!("{stem}.svg"),
            &format!("{stem}.md"),
            &tuned_file,
        ],
    )?;
    let pool = crate::robustness_cmd::thread_pool(args.threads)?;
    let stop = crate::signals::interrupt_flag()?;
    let bar = ProgressBar::new(space.evaluations as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} evaluations, best {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let result = pool.install(|| {
        tune::tune(&space, &stop, |done, best| {
            bar.set_position(done as u64);
            bar.set_message(format!("{best:.5}"));
        })
    });
    bar.finish_and_clear();
    let result = result.map_err(|e| CliError::Failed(format!("tune: {e}")))?;
    let params = result
        .params
        .ok_or_else(|| CliError::Failed("tune: no setting found".into()))?;
    files::write_atomic(
        &args.out.join(&tuned_file),
        config::controller_toml(&params).as_bytes(),
    )?;
    let text = serde_json::to_string_pretty(&result)
        .map_err(|e| CliError::Failed(format!("JSON: {e}")))?;
    files::write_atomic(&args.out.join(format!("{stem}.json")), text.as_bytes())?;
    let svg = tune::history_svg(&result).map_err(CliError::Output)?;
    files::write_atomic(&args.out.join(format!("{stem}.svg")), svg.as_bytes())?;
    files::write_atomic(
        &args.out.join(format!("{stem}.md")),
        tune::report_markdown(&result).as_bytes(),
    )?;
    let wall_s = start.elapsed().as_secs_f64();
    json(&serde_json::json!({
        "controller": result.controller,
        "evaluations": result.evaluations,
        "stopped": result.stopped,
        "objective": result.objective,
        "shipped_objective": result.shipped_objective,
        "found": result.found,
        "controller_file": args.out.join(&tuned_file).display().to_string(),
        "wall_s": wall_s,
    }))?;
    if result.stopped {
        let sig = crate::signals::from_flag(stop.load(Ordering::Relaxed));
        warn(format!(
            "smartjoint: tune stopped by {} after {} evaluations: the best so far is written",
            crate::signals::name(sig),
            result.evaluations
        ));
        return Err(CliError::Interrupted(sig));
    }
    Ok(())
}
