//! `smartjoint thesis`: every thesis experiment on the simulated rig.

use crate::error::CliError;
use crate::output::{say, warn};
use crate::signals;
use indicatif::{ProgressBar, ProgressStyle};
use smartjoint::experiments::suite;
use smartjoint::model::ModelError;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Re-run every thesis experiment on the simulated rig (CSV, SVG, report.md, summary.json).
///
/// The output directory is owned by this command: the files of its previous
/// run there are removed first and summary.json is written last, so a
/// directory with a summary.json holds one complete run. SIGINT, SIGTERM,
/// SIGHUP or SIGQUIT stops it between runs (exit 128 + N, no summary.json).
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let start = Instant::now();
    let bar = ProgressBar::new(0);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} runs {elapsed}") {
        bar.set_style(style);
    }
    let stop = signals::interrupt_flag()?;
    // (runs done, runs in all), kept here: a cleared bar counts every run as
    // done, and threads may report their counts out of order (hence the max).
    let counts = (AtomicUsize::new(0), AtomicUsize::new(0));
    let result = suite::run_suite(
        &args.out,
        args.seed,
        &|done, total| {
            counts.0.fetch_max(done, Ordering::Relaxed);
            counts.1.store(total, Ordering::Relaxed);
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
        &|| stop.load(Ordering::Relaxed) != 0,
    );
    bar.finish_and_clear();
    let result = match result {
        Err(ModelError::Stopped) => {
            // The runs under way finished; the directory has no summary.json.
            let sig = signals::from_flag(stop.load(Ordering::Relaxed));
            warn(format!(
                "smartjoint: stopped by {} after {} of {} runs: {} holds their files and no summary.json",
                signals::name(sig),
                counts.0.load(Ordering::Relaxed),
                counts.1.load(Ordering::Relaxed),
                args.out.display()
            ));
            return Err(CliError::Interrupted(sig));
        }
        other => other?,
    };
    say(&result.report_md)?;
    let (steps, reused) = result.steps_reused;
    say(format!(
        "wrote {} runs to {} (CSV, SVG, report.md, summary.json) and ran {} more for the ablation in {:.1} s; \
         the rig's state taken from a recorded run at {:.1} % of {steps} joint samples",
        result.summary.scenarios.len(),
        args.out.display(),
        result.ablation.len(),
        start.elapsed().as_secs_f64(),
        100.0 * reused as f64 / steps.max(1) as f64,
    ))
}
