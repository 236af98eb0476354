//! # smartjoint
//!
//! Facade of the workspace: [`core`] is the `no_std` controller, [`model`]
//! the simulated rig and [`hw`] the bench drivers (the last two are not
//! built yet). See the README for what works today.

pub use smartjoint_core as core;
pub use smartjoint_hw as hw;
pub use smartjoint_model as model;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
