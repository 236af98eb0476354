//! The Aim-TTi CPX200DP dual-output bench supply: its remote protocol,
//! sans-IO, the driver, and the emulated device.
//!
//! Facts the code relies on (the CPX200D/DP and CPX400DP manuals; one
//! interface firmware serves the CPX200DP, CPX400SP and CPX400DP):
//! - RS-232 at 9600 baud, 8N1, XON/XOFF; a 256-byte input queue.
//! - Commands end in LF (several may share a line, separated by `;`),
//!   replies in CR LF. Case is ignored; so are bytes 0x00–0x20 outside a
//!   command header, and the high bit of every byte.
//! - Commands run strictly in order and there is no output queue: a query's
//!   reply comes at once. A malformed command gets **no reply**; the unit sets
//!   ESR bit 5 (command error), so a client waiting for one times out. A
//!   value out of range sets ESR bit 4 and EER 100.
//! - `V<n> v` / `I<n> a` set the voltage and current limit (`V<n>V v` waits
//!   until the output settles); `OP<n> 0|1`, `OPALL 0|1` switch outputs;
//!   `V<n>O?` → `12.00V` and `I<n>O?` → `0.512A` read back what is measured;
//!   `OP<n>?` → `1`/`0`. `*IDN?` → `THURLBY THANDAR, CPX200DP, <serial>, <fw>`.
//! - A trip (over-voltage, over-current) switches the output off and keeps it
//!   off until `TRIPRST`.

mod protocol;

pub mod driver;

#[cfg(feature = "emulators")]
pub mod device;

pub use driver::{CpxSupply, Error};
pub use protocol::*;
