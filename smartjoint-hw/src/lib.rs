//! # smartjoint-hw — the bench (work in progress)
//!
//! Sans-IO protocol code for the Aim-TTi CPX200DP supply ([`cpx`], and the
//! device model its emulator serves, [`cpx_device`]) and the NDI Aurora
//! tracker ([`aurora`]), and joint angles from 5-DOF sensors ([`emt`]).
//! Drivers over any `Read + Write` ([`driver`]) and device emulators on
//! real pseudo-terminals ([`pty`], [`aurora_device`]), the real-time loop
//! with safe shutdown ([`rt`]) and the virtual rig that drives the emulators
//! with the model's physics ([`virtual_rig`]).
#![warn(missing_docs)]

pub mod aurora;
pub mod aurora_device;
pub mod cpx;
pub mod cpx_device;
pub mod driver;
pub mod emt;
pub mod pty;
pub mod rt;
pub mod virtual_rig;

pub use smartjoint_core as core;
