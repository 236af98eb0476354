//! `smartjoint params plant|controller|search-space`: a complete parameter file to edit.

use crate::error::CliError;
use crate::output::say;
use smartjoint::core::ControllerParams;
use smartjoint::experiments::config;
use smartjoint::experiments::scenario::ControllerKind;
use smartjoint::experiments::tune::SearchSpace;
use smartjoint::model::PlantParams;

/// Print a complete parameter file with the defaults, to edit.
#[derive(clap::Args)]
pub struct Args {
    /// Which file.
    #[arg(value_enum)]
    which: Which,
    /// For `search-space`: the controller whose default search space to print.
    #[arg(long, default_value = "pid-preview", value_parser = crate::simulate::controller_kind())]
    controller: ControllerKind,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Which {
    Plant,
    Controller,
    /// The search space of `smartjoint tune`.
    SearchSpace,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let plant = PlantParams::thesis_joint();
    let text = match args.which {
        Which::Plant => config::plant_toml(&plant),
        Which::Controller => config::controller_toml(&ControllerParams::for_wire(&plant.wire)),
        Which::SearchSpace => SearchSpace::default_for(args.controller).to_toml(),
    };
    say(text.trim_end())
}
