//! The `smartjoint` command line: the thesis experiments on the simulated rig
//! (`thesis`, `simulate`, `robustness`, `tune`, `params`, `calibration`), the bench over emulated or
//! real devices (`rig --virtual`, `run`, `calibrate-axis`) and the device emulators (`emulate`).
//! Exit codes: 0 success, 1 a run or emulator failed, 2 a bad argument or
//! file, 3 a bench run ended on a fault (outputs confirmed off), 4 the outputs
//! could not be confirmed off, 5 a result, log or stdout could not be
//! written, 128 + N stopped by signal N (outputs confirmed off).

mod axis_cmd;
mod bench;
mod calibration_cmd;
mod commission_cmd;
mod emulate;
mod error;
mod guard_cmd;
mod output;
mod params_cmd;
mod pil_cmd;
mod robustness_cmd;
mod signals;
mod simulate;
mod thesis;
mod tune_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "smartjoint",
    version,
    about = "DISMC control of an antagonistic SMA smart joint"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Thesis(thesis::Args),
    Simulate(simulate::Args),
    Robustness(robustness_cmd::Args),
    Params(params_cmd::Args),
    Tune(tune_cmd::Args),
    /// Commission one joint: an open-loop experiment that fits the controller's model of its wire.
    Commission(commission_cmd::Args),
    /// Processor-in-the-loop: the controller on an emulated Cortex-M4F, the rig here.
    Pil(pil_cmd::Args),
    Calibration(calibration_cmd::Args),
    Rig(bench::RigArgs),
    Run(bench::RunArgs),
    CalibrateAxis(axis_cmd::Args),
    Emulate(emulate::Args),
    #[command(name = guard_cmd::SUBCOMMAND, hide = true)]
    OutputGuard(guard_cmd::Args),
}

fn main() -> ExitCode {
    signals::ignore_file_size_signal();
    if let Err(e) = output::check_stdout_open() {
        output::warn(format!("smartjoint: {e}"));
        return e.exit_code();
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version go to stdout; a closed stdout is exit 5.
            return match (e.exit_code(), e.print()) {
                (0, Err(io)) => {
                    output::warn(format!("smartjoint: stdout: {io}"));
                    ExitCode::from(5)
                }
                (code, _) => ExitCode::from(u8::try_from(code).unwrap_or(2)),
            };
        }
    };
    let result = match cli.command {
        Command::Thesis(a) => thesis::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Robustness(a) => robustness_cmd::run(a),
        Command::Params(a) => params_cmd::run(a),
        Command::Tune(a) => tune_cmd::run(a),
        Command::Commission(a) => commission_cmd::run(a),
        Command::Pil(a) => pil_cmd::run(a),
        Command::Calibration(a) => calibration_cmd::run(a),
        Command::Rig(a) => bench::rig(a),
        Command::Run(a) => bench::run(a),
        Command::CalibrateAxis(a) => axis_cmd::run(a),
        Command::Emulate(a) => emulate::run(a),
        Command::OutputGuard(a) => guard_cmd::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // An interrupted bench run has said its one line already.
            if !matches!(e, error::CliError::Interrupted(_)) {
                output::warn(format!("smartjoint: {e}"));
            }
            e.exit_code()
        }
    }
}
