//! The NDI Aurora as a device (sans-IO): command lines in, framed replies out,
//! with what ndicapi and scikit-surgerynditracker need:
//! INIT, COMM, VER (with a `Freeze Tag:` line), GETINFO (→ ERROR01), PHSR filtered by
//! option, idempotent PINIT, PENA, TSTART/TSTOP, TX and BX (option 0x0001), BEEP.
//! Sensor axes come from outside (the virtual rig's physics); faults can be injected.

use super::geometry::{quaternion_for_axis, Quat, Vec3};
use super::{
    encode_bx, encode_phsr, encode_tx, frame_reply, parse_command, AuroraError, Frame, PortHandle,
    Transform,
};

/// Error codes the device answers with.
pub mod code {
    /// Invalid command.
    pub const INVALID: u8 = 0x01;
    /// Command too long (longer than the emulator's line limit; code 0x02 as
    /// ndicapi's error table lists it, not confirmed on a device).
    pub const TOO_LONG: u8 = 0x02;
    /// Bad CRC on the command.
    pub const BAD_CRC: u8 = 0x04;
    /// Invalid in the current mode (e.g. TX before TSTART).
    pub const WRONG_MODE: u8 = 0x0C;
    /// Port handle not initialised.
    pub const NOT_INITIALISED: u8 = 0x0E;
    /// Port handle not allocated.
    pub const NO_HANDLE: u8 = 0x2B;
}

/// One emulated 5-DOF sensor on a port handle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// Handle number (0x0A, 0x0B, …).
    pub handle: u8,
    /// Orientation in tracker coordinates (unit quaternion, scalar first),
    /// reported as it is: any roll about the coil, any mounting.
    pub orientation: Quat,
    /// Position, mm.
    pub position_mm: Vec3,
    /// Reported as MISSING while set (fault injection, out of volume).
    pub missing: bool,
    initialised: bool,
    enabled: bool,
}

impl Sensor {
    /// A sensor at `handle` with its axis along +z at the origin.
    pub fn new(handle: u8) -> Self {
        Self {
            handle,
            orientation: [1.0, 0.0, 0.0, 0.0],
            position_mm: [0.0, 0.0, -150.0],
            missing: false,
            initialised: false,
            enabled: false,
        }
    }

    /// Points the coil along `axis` (tracker coordinates) with zero roll.
    pub fn point(&mut self, axis: Vec3) {
        self.orientation = quaternion_for_axis(axis);
    }
}

/// What the next replies should suffer (fault injection).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Faults {
    /// Send nothing for the next this-many commands.
    pub drop_replies: u32,
    /// Corrupt the CRC of the next this-many replies.
    pub corrupt_crc: u32,
    /// Send only the first half of the next this-many replies.
    pub truncate_replies: u32,
}

/// The emulated tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct AuroraDevice {
    /// The sensors, one per port handle.
    pub sensors: Vec<Sensor>,
    /// Tracking started.
    pub tracking: bool,
    /// The `Freeze Tag:` of VER 0; "AURORA Rev 007"/"008" make scikit-surgery use TX, others BX.
    pub freeze_tag: String,
    /// Frame counter (40 Hz on the real device; advanced per frame request here unless set).
    pub frame: u32,
    /// Pending fault injections.
    pub faults: Faults,
    /// Baud rate the host asked for with COMM (the pty ignores it).
    pub requested_baud: u32,
}

/// The most sensors an emulated tracker carries (an Aurora system control unit
/// has four tool ports; a splitter puts two 5-DOF sensors on each).
pub const MAX_SENSORS: usize = 8;
/// The longest `Freeze Tag:` accepted, characters.
pub const MAX_FREEZE_TAG: usize = 64;

/// Why an emulated tracker cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DeviceConfigError {
    /// Too many sensors.
    #[error("sensors: {0} is out of range (0 to {MAX_SENSORS})")]
    Sensors(usize),
    /// A freeze tag that would break the reply's framing.
    #[error("freeze tag: must be 1 to {MAX_FREEZE_TAG} printable ASCII characters")]
    FreezeTag,
}

impl AuroraDevice {
    /// A tracker with `sensors` (0 to [`MAX_SENSORS`]) 5-DOF sensors on handles
    /// 0x0A, 0x0B, …, answering VER 0 with `freeze_tag` (printable ASCII).
    pub fn new(sensors: usize, freeze_tag: &str) -> Result<Self, DeviceConfigError> {
        if sensors > MAX_SENSORS {
            return Err(DeviceConfigError::Sensors(sensors));
        }
        let printable = freeze_tag
            .bytes()
            .all(|b| b == b' ' || b.is_ascii_graphic());
        if freeze_tag.is_empty() || freeze_tag.len() > MAX_FREEZE_TAG || !printable {
            return Err(DeviceConfigError::FreezeTag);
        }
        Ok(Self {
            sensors: (0x0A..).take(sensors).map(Sensor::new).collect(),
            tracking: false,
            freeze_tag: freeze_tag.to_string(),
            frame: 0,
            faults: Faults::default(),
            requested_baud: 9600,
        })
    }

    /// One command line (without its CR): the bytes to send back (empty when a reply is dropped).
    pub fn handle_line(&mut self, line: &[u8]) -> Vec<u8> {
        let reply = self.respond(line);
        if self.faults.drop_replies > 0 {
            self.faults.drop_replies -= 1;
            return Vec::new();
        }
        let mut bytes = match reply {
            Reply::Text(body) => frame_reply(&body),
            Reply::Binary(b) => b,
        };
        if self.faults.truncate_replies > 0 {
            self.faults.truncate_replies -= 1;
            bytes.truncate(bytes.len() / 2);
            return bytes;
        }
        if self.faults.corrupt_crc > 0 {
            self.faults.corrupt_crc -= 1;
            // Flip a bit of the first CRC digit (text) or of the last byte (binary).
            let i = if bytes.last() == Some(&b'\r') {
                bytes.len().saturating_sub(5)
            } else {
                bytes.len().saturating_sub(1)
            };
            if let Some(b) = bytes.get_mut(i) {
                *b = if b.is_ascii_hexdigit() {
                    if *b == b'0' {
                        b'1'
                    } else {
                        b'0'
                    }
                } else {
                    *b ^ 1
                };
            }
        }
        bytes
    }

    fn error(code: u8) -> Reply {
        Reply::Text(format!("ERROR{code:02X}"))
    }

    fn sensor_mut(&mut self, handle_hex: &str) -> Option<&mut Sensor> {
        let h = u8::from_str_radix(handle_hex.get(..2)?, 16).ok()?;
        self.sensors.iter_mut().find(|s| s.handle == h)
    }

    fn respond(&mut self, line: &[u8]) -> Reply {
        let cmd = match parse_command(line) {
            Ok(c) => c,
            Err(AuroraError::Crc { .. }) => return Self::error(code::BAD_CRC),
            Err(_) => return Self::error(code::INVALID),
        };
        let args = cmd.args.as_str();
        match cmd.name.as_str() {
            "INIT" => {
                self.tracking = false;
                Reply::Text("OKAY".into())
            }
            "COMM" => {
                self.requested_baud = match args.as_bytes().first() {
                    Some(b'0') => 9600,
                    Some(b'1') => 14400,
                    Some(b'2') => 19200,
                    Some(b'3') => 38400,
                    Some(b'4') => 57600,
                    Some(b'5') => 115200,
                    Some(b'6') => 921600,
                    Some(b'7') => 1228739,
                    Some(b'A' | b'a') => 230400,
                    _ => return Self::error(code::INVALID),
                };
                Reply::Text("OKAY".into())
            }
            "VER" => Reply::Text(format!(
                "Aurora Control Firmware (smartjoint emulator)\nFreeze Tag: {}\nCombined Firmware Revision: 010\n",
                self.freeze_tag
            )),
            // ndicapi's probe accepts ERROR here and falls back to VER.
            "GETINFO" => Self::error(code::INVALID),
            "BEEP" => Reply::Text("1".into()),
            "PHSR" => {
                let option = u8::from_str_radix(args.get(..2).unwrap_or("00"), 16).unwrap_or(0);
                let handles: Vec<PortHandle> = self
                    .sensors
                    .iter()
                    .filter(|s| match option {
                        0x01 => false,
                        0x02 => !s.initialised,
                        0x03 => s.initialised && !s.enabled,
                        0x04 => s.enabled,
                        _ => true,
                    })
                    .map(|s| PortHandle { handle: s.handle, status: port_status(s) as u16 })
                    .collect();
                Reply::Text(encode_phsr(&handles))
            }
            "PINIT" => match self.sensor_mut(args) {
                Some(s) => {
                    s.initialised = true;
                    Reply::Text("OKAY".into())
                }
                None => Self::error(code::NO_HANDLE),
            },
            "PENA" => match self.sensor_mut(args) {
                Some(s) if !s.initialised => Self::error(code::NOT_INITIALISED),
                Some(s) => {
                    s.enabled = true;
                    Reply::Text("OKAY".into())
                }
                None => Self::error(code::NO_HANDLE),
            },
            "PDIS" => match self.sensor_mut(args) {
                Some(s) => {
                    s.enabled = false;
                    Reply::Text("OKAY".into())
                }
                None => Self::error(code::NO_HANDLE),
            },
            "TSTART" => {
                self.tracking = true;
                Reply::Text("OKAY".into())
            }
            "TSTOP" => {
                self.tracking = false;
                Reply::Text("OKAY".into())
            }
            "TX" | "BX" => {
                if !self.tracking {
                    return Self::error(code::WRONG_MODE);
                }
                self.frame = self.frame.wrapping_add(1);
                let frame = self.tracking_frame();
                if cmd.name == "TX" {
                    Reply::Text(encode_tx(&frame))
                } else {
                    Reply::Binary(encode_bx(&frame))
                }
            }
            _ => Self::error(code::INVALID),
        }
    }

    /// The current frame of every enabled sensor (MISSING where injected).
    pub fn tracking_frame(&self) -> Frame {
        let handles = self
            .sensors
            .iter()
            .filter(|s| s.enabled)
            .map(|s| {
                let port_status = port_status(s);
                let t = if s.missing {
                    Transform::Missing {
                        port_status,
                        frame: self.frame,
                    }
                } else {
                    Transform::Valid {
                        q: s.orientation,
                        t_mm: s.position_mm,
                        rms_mm: 0.01,
                        port_status,
                        frame: self.frame,
                    }
                };
                (s.handle, t)
            })
            .collect();
        Frame {
            handles,
            system_status: 0,
        }
    }
}

/// Port status bits: 0x01 occupied, 0x10 initialised, 0x20 enabled.
fn port_status(s: &Sensor) -> u32 {
    0x01 | if s.initialised { 0x10 } else { 0 } | if s.enabled { 0x20 } else { 0 }
}

enum Reply {
    Text(String),
    Binary(Vec<u8>),
}
