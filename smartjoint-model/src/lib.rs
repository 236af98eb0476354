//! # smartjoint-model (not built yet)
//!
//! Will hold the simulated rig of SPEC §4: the full Liang-Rogers wire model,
//! the antagonistic joint mechanics, sensor models and the thesis scenarios.
//! Nothing of that exists yet; this crate only re-exports the core so the
//! workspace layout is in place.

pub use smartjoint_core as core;
