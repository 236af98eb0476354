//! # smartjoint
//!
//! Facade of the workspace. [`core`] (always) is the `no_std` controller; the
//! rest is behind features:
//!
//! | feature | adds |
//! |---|---|
//! | `model` | [`model`]: the simulated rig (Liang-Rogers wires, joint mechanics, sensors) and the thesis experiments |
//! | `aurora`, `cpx` | [`hw`] with one device's protocol and driver |
//! | `hw` | [`hw`] whole: both drivers, the emulators, the real-time loop |
//! | `model` + `hw` | [`virtual_rig`]: the emulators driven by the simulated joint |
//! | `cli` (default) | the `smartjoint` binary (all of the above) |
//!
//! A Rust program that embeds the controller wants
//! `smartjoint = { version = "0.1", default-features = false }` (or
//! `smartjoint-core` itself); see the README for the commands.

pub use smartjoint_core as core;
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
