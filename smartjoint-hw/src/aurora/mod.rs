//! The NDI Aurora electromagnetic tracker: its serial protocol (the
//! Combined-API subset that NDI's ndicapi library speaks), sans-IO, and the
//! driver, the emulated device and the 5-DOF geometry built on it.
//!
//! Facts the code relies on:
//! - **Commands**: `NAME:ARGS` + CRC (4 upper-case hex digits) + CR — what
//!   ndicapi sends — or the space form `NAME ARGS` + CR, without CRC.
//! - **Text replies**: body + CRC + CR; the CRC covers every byte of the body
//!   (line feeds of multi-line replies included) and its hex digits are read
//!   in either case. A body `ERRORxx` is a device error with code xx (hex):
//!   01 invalid command, 02 command too long, 04 bad CRC on the command,
//!   0C invalid in the current mode (e.g. TX before TSTART), 0E port handle
//!   not initialised, 2B handle not allocated.
//! - **CRC**: CRC-16/ARC (polynomial 0x8005 reflected, init 0, no final
//!   xor); the check value of `123456789` is 0xBB3D, `BEEP 1` gives 0xE40F.
//! - **Binary (BX) replies**, little-endian: start 0xA5C4, body length (u16),
//!   header CRC (u16 over the first 4 bytes), body, body CRC (u16). Because
//!   the CRC is reflected with zero init, CRC(data ‖ CRC_le(data)) = 0.
//! - **Connect sequence** (as scikit-surgerynditracker does it): INIT, then
//!   PHSR 02 / PINIT for every handle waiting, PHSR 03 / PENA (priority `D`,
//!   dynamic) for every initialised handle, PHSR 04 lists the enabled ones,
//!   TSTART; frames with TX or BX (reply option 0x0001: transforms).

mod command;
mod frame;
mod reply;

pub mod driver;
pub mod geometry;

#[cfg(feature = "emulators")]
pub mod device;

pub use command::{
    encode_command, parse_command, Baud, Command, PhsrFilter, Priority, ReceivedCommand,
};
pub use driver::{AuroraTracker, Error};
pub use frame::{
    encode_bx, encode_tx, parse_bx, parse_bx_into, parse_tx, Frame, Transform, BX_START,
};
pub use reply::{encode_phsr, frame_reply, parse_phsr, parse_text_reply, PortHandle};

use crc::{Crc, CRC_16_ARC};

const CRC16: Crc<u16> = Crc::<u16>::new(&CRC_16_ARC);

/// CRC-16/ARC of `bytes`, as NDI computes it.
pub fn crc16(bytes: &[u8]) -> u16 {
    CRC16.checksum(bytes)
}

/// Why a reply or command was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum AuroraError {
    /// The device answered `ERRORxx`.
    #[error("device error 0x{0:02X}")]
    Device(u8),
    /// The CRC did not match.
    #[error("CRC mismatch: received {received:04X}, computed {computed:04X}")]
    Crc {
        /// As received.
        received: u16,
        /// As computed.
        computed: u16,
    },
    /// Too short, unterminated, or a field that does not parse.
    #[error("malformed reply: {0}")]
    Malformed(&'static str),
}

/// Four hex digits, either case; nothing else (`from_str_radix` alone would take a `+`).
pub(crate) fn hex_u16(digits: &[u8]) -> Option<u16> {
    if digits.len() != 4 || !digits.iter().all(u8::is_ascii_hexdigit) {
        return None;
    }
    std::str::from_utf8(digits)
        .ok()
        .and_then(|s| u16::from_str_radix(s, 16).ok())
}
