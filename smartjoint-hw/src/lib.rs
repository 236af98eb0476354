//! # smartjoint-hw — the bench (work in progress)
//!
//! Sans-IO protocol code for the Aim-TTi CPX200DP supply ([`cpx`], and the
//! device model its emulator serves, [`cpx_device`]) and the NDI Aurora
//! tracker ([`aurora`]), and joint angles from 5-DOF sensors ([`emt`]).
//! Drivers over serial ports, the emulators on pseudo-terminals and the
//! real-time loop are not built yet.
#![warn(missing_docs)]

pub mod aurora;
pub mod cpx;
pub mod cpx_device;
pub mod emt;

pub use smartjoint_core as core;
