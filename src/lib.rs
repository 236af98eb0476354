//! # smartjoint
//!
//! Facade of the workspace. [`core`] (always) is the `no_std` controller; the
//! rest is behind features, none on by default:
//!
//! | feature | adds |
//! |---|---|
//! | `model` | `model`: the simulated rig's physics (Liang-Rogers wires, joint mechanics, sensors) |
//! | `experiments` | `experiments` (and `model`): closed-loop runs, the thesis scenarios, reports, robustness studies, parameter files |
//! | `aurora`, `cpx` | `hw` with one device's protocol and driver |
//! | `hw` | `hw` whole: both drivers, the emulators, the bench (description, setup, real-time loop, guard) |
//! | `model` + `hw` | `virtual_rig`: the emulators driven by the simulated joint |
//!
//! A Rust program that embeds the controller takes `smartjoint` as it is (or
//! `smartjoint-core` itself); the `smartjoint` command line is the package
//! `smartjoint-cli`; see the README for the commands.

pub use smartjoint_core as core;
#[cfg(feature = "experiments")]
pub use smartjoint_experiments as experiments;
#[cfg(any(feature = "aurora", feature = "cpx"))]
pub use smartjoint_hw as hw;
#[cfg(feature = "model")]
pub use smartjoint_model as model;

#[cfg(all(feature = "model", feature = "hw"))]
pub mod virtual_rig;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
