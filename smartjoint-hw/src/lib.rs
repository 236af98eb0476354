//! # smartjoint-hw — the bench
//!
//! - Sans-IO protocols: the Aim-TTi CPX200DP supply ([`cpx`]) and the NDI Aurora
//!   tracker ([`aurora`]: CRC-16/ARC, both command forms, PHSR, TX, BX); joint
//!   angles from 5-DOF sensor axes ([`emt`]).
//! - The devices as state machines ([`cpx_device`], [`aurora_device`]) served on real
//!   pseudo-terminals ([`pty`]) with fault injection; `smartjoint emulate psu|aurora`.
//! - Drivers over any `Read + Write` with a deadline on every read ([`driver`]).
//! - The real-time loop with safe shutdown ([`rt`]) and the virtual rig that drives the
//!   emulators with the model's physics ([`virtual_rig`]); `smartjoint rig --virtual`
//!   and `smartjoint run --psu PORT --tracker PORT`.
//!
//! ```
//! use smartjoint_hw::{aurora, cpx};
//!
//! // What goes on the wire, without a port in sight.
//! assert_eq!(aurora::encode_command("TX", "0801", true), b"TX:0801C19B\r");
//! assert_eq!(aurora::parse_text_reply(b"OKAYA896\r"), Ok("OKAY".to_string()));
//! let cmd = cpx::Command::CurrentOutput(cpx::Output::One);
//! assert_eq!(cmd.encode(), "I1O?\n");
//! assert_eq!(cpx::parse_reply(&cmd, "0.512A\r\n"), Ok(cpx::Reply::Measured(0.512)));
//! ```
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
