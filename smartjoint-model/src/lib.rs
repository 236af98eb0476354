//! # smartjoint-model
//!
//! The simulated rig (work in progress): Liang-Rogers / Brinson wires and
//! the antagonistic joint mechanics.

pub mod calibration;
pub mod config;
pub mod error;
pub mod joint;
pub mod material;
pub mod metrics;
pub mod report;
pub mod rig;
pub mod run;
pub mod scenario;
pub mod sensors;
pub mod suite;
pub mod wire;

pub use error::ModelError;
pub use joint::{Joint, JointParams, JointState};
pub use material::Material;
pub use rig::{DamageParams, PlantParams, Rig};
pub use run::{run_loop, JointReference, LoopSpec, Sample, SensorKind, Trace};
pub use sensors::{EmtChain, Encoder, SensorParams};
pub use wire::{Wire, WireState};

pub use smartjoint_core as core;
