//! `smartjoint params plant|controller`: a complete parameter file to edit.

use crate::error::CliError;
use crate::output::say;
use smartjoint::core::ControllerParams;
use smartjoint::experiments::config;
use smartjoint::model::PlantParams;

/// Print a complete parameter file with the defaults, to edit.
#[derive(clap::Args)]
pub struct Args {
    /// Which file.
    #[arg(value_enum)]
    which: Which,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Which {
    Plant,
    Controller,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let plant = PlantParams::thesis_joint();
    let text = match args.which {
        Which::Plant => config::plant_toml(&plant),
        Which::Controller => config::controller_toml(&ControllerParams::for_wire(&plant.wire)),
    };
    say(text.trim_end())
}
