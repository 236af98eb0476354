//! # smartjoint-hw — the bench
//!
//! Each part is a feature, so a user who wants one driver gets that driver:
//!
//! | feature | what it adds | dependencies |
//! |---|---|---|
//! | `aurora` | the NDI Aurora protocol (sans-IO: CRC-16/ARC, both command forms, typed commands, PHSR, TX, BX), its driver, 5-DOF geometry ([`aurora`]) | `crc`, `thiserror` |
//! | `cpx` | the Aim-TTi CPX200DP protocol (sans-IO) and its driver ([`cpx`]) | `thiserror` |
//! | `emulators` | both devices as state machines (`aurora::device`, `cpx::device`) served on real pseudo-terminals with fault injection (`pty`) | + `serialport` |
//! | `bench` | the real-time loop with a deadline policy and safe shutdown (`bench`) | + `smartjoint-core` |
//!
//! All four are on by default. The drivers work over any `Read + Write` with
//! a deadline on every read ([`transport`]). The virtual rig (these emulators
//! driven by the simulated joint) lives in the `smartjoint` facade, where both
//! this crate and `smartjoint-model` are enabled.
//!
//! ```
//! use smartjoint_hw::{aurora, cpx};
//!
//! // What goes on the wire, without a port in sight.
//! assert_eq!(aurora::Command::Tx(0x0801).encode(true), b"TX:0801C19B\r");
//! assert_eq!(aurora::parse_text_reply(b"OKAYA896\r"), Ok("OKAY".to_string()));
//! let cmd = cpx::Command::CurrentOutput(cpx::Output::One);
//! assert_eq!(cmd.encode(), "I1O?\n");
//! assert_eq!(cpx::parse_reply(&cmd, "0.512A\r\n"), Ok(cpx::Reply::Measured(0.512)));
//! ```
#![warn(missing_docs)]

#[cfg(feature = "aurora")]
pub mod aurora;
#[cfg(feature = "bench")]
pub mod bench;
#[cfg(feature = "cpx")]
pub mod cpx;
#[cfg(feature = "emulators")]
pub mod pty;
#[cfg(any(feature = "aurora", feature = "cpx"))]
pub mod transport;

#[cfg(feature = "bench")]
pub use smartjoint_core as core;
