//! # smartjoint-experiments — the experiment harness
//!
//! Everything that runs the controller of `smartjoint-core` against the rig
//! of `smartjoint-model` and reports on it: the closed-loop runner ([`run`]),
//! the thesis scenarios ([`scenario`]), metrics ([`metrics`]), CSV, SVG and
//! the report ([`report`], [`suite`]: `smartjoint thesis`), the Monte Carlo
//! robustness study ([`robustness`]), the tuner ([`tune`]), and the TOML parameter files
//! ([`config`], [`files`]). The controller only ever sees its own nominal
//! (or given) model, the measurements and the reference.
//!
//! ## Example
//! ```
//! use smartjoint_core::ControllerParams;
//! use smartjoint_experiments::{metrics::metrics, scenario};
//!
//! let sc = scenario::by_name("obstacle")?.expect("a thesis scenario");
//! let run = scenario::run(&sc, ControllerParams::for_wire(&sc.controller_model), 1)?;
//! let m = metrics(&run);
//! assert_eq!(m.faults, ["stall"]); // the hard stop at 20° is detected
//! assert!(m.max_temperature_c <= 90.0);
//! # Ok::<(), smartjoint_model::ModelError>(())
//! ```
#![warn(missing_docs)]

mod ablation;
pub mod commission;
pub mod config;
mod decimal;
pub mod files;
pub mod metrics;
pub mod pil;
pub mod report;
pub mod robustness;
pub mod run;
pub mod scenario;
mod scenario_table;
pub mod simulate;
pub mod suite;
mod suite_report;
pub mod tune;

pub use run::{
    run_loop, run_loop_reusing, JointReference, LoopSpec, Recording, Sample, SensorKind, Trace,
};
pub use smartjoint_model as model;
pub use smartjoint_model::ModelError;

/// The README's example, compiled and run as a doctest so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
