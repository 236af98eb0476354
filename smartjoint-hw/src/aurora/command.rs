//! Commands: the typed set the driver sends, their framing, and the
//! device side's parse of any received line.

use super::{crc16, hex_u16, AuroraError};

/// Encodes a command. With `crc`, `NAME:ARGS` + CRC + CR (what ndicapi sends);
/// without, the space form `NAME ARGS` + CR.
pub fn encode_command(name: &str, args: &str, crc: bool) -> Vec<u8> {
    let mut out = Vec::new();
    encode_command_into(name, args.as_bytes(), crc, &mut out);
    out
}

/// [`encode_command`] into `out` (cleared first; its capacity is kept, so a
/// driver that reuses it allocates nothing per command).
pub fn encode_command_into(name: &str, args: &[u8], crc: bool, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(name.as_bytes());
    if crc {
        out.push(b':');
    } else if !args.is_empty() {
        out.push(b' ');
    }
    out.extend_from_slice(args);
    if crc {
        let c = crc16(out);
        out.extend_from_slice(&hex_digits(c));
    }
    out.push(b'\r');
}

/// `value` as 4 upper-case hex digits.
fn hex_digits(value: u16) -> [u8; 4] {
    const HEX: &[u8; 16] = b"0123456789ABCDEF";
    let digit = |shift: u16| HEX[usize::from((value >> shift) & 0xF)];
    [digit(12), digit(8), digit(4), digit(0)]
}

/// A received command, as the device sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReceivedCommand {
    /// Upper-cased name (`INIT`, `TX`, …).
    pub name: String,
    /// Arguments as sent (hex may be lower case).
    pub args: String,
    /// Whether it came with a (valid) CRC.
    pub had_crc: bool,
}

/// Parses one command line (without its CR), checking the CRC over the
/// exact bytes when the separator is `:` (device side). Works on bytes, so
/// any input (non-ASCII, NUL, binary) is an error or a command, never a panic.
pub fn parse_command(line: &[u8]) -> Result<ReceivedCommand, AuroraError> {
    if std::str::from_utf8(line).is_err() {
        return Err(AuroraError::Malformed("not text"));
    }
    let name_len = line
        .iter()
        .position(|b| !b.is_ascii_alphanumeric())
        .unwrap_or(line.len());
    let (name, rest) = line.split_at(name_len);
    if name.is_empty() {
        return Err(AuroraError::Malformed("no command name"));
    }
    // `name` is ASCII, so both halves stay valid UTF-8.
    let name = String::from_utf8_lossy(name).to_ascii_uppercase();
    if let Some(after) = rest.strip_prefix(b":") {
        let split = after
            .len()
            .checked_sub(4)
            .ok_or(AuroraError::Malformed("missing CRC"))?;
        let (args, crc) = after.split_at(split);
        let received = hex_u16(crc).ok_or(AuroraError::Malformed("CRC is not hex"))?;
        let computed = crc16(&line[..line.len() - 4]);
        if received != computed {
            return Err(AuroraError::Crc { received, computed });
        }
        let args = std::str::from_utf8(args).map_err(|_| AuroraError::Malformed("not text"))?;
        Ok(ReceivedCommand {
            name,
            args: args.to_string(),
            had_crc: true,
        })
    } else {
        Ok(ReceivedCommand {
            name,
            args: String::from_utf8_lossy(rest).trim().to_string(),
            had_crc: false,
        })
    }
}

/// Which handles `PHSR` lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum PhsrFilter {
    /// Every handle (option 00).
    All,
    /// Handles to be freed (01).
    ToBeFreed,
    /// Occupied, not initialised (02).
    NotInitialised,
    /// Initialised, not enabled (03).
    NotEnabled,
    /// Enabled (04).
    Enabled,
}

impl PhsrFilter {
    /// The option byte.
    pub fn code(self) -> u8 {
        match self {
            Self::All => 0x00,
            Self::ToBeFreed => 0x01,
            Self::NotInitialised => 0x02,
            Self::NotEnabled => 0x03,
            Self::Enabled => 0x04,
        }
    }
}

/// How a tool port is tracked (`PENA`'s priority letter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Priority {
    /// `S`: static.
    Static,
    /// `D`: dynamic (what scikit-surgerynditracker uses).
    Dynamic,
    /// `B`: button box.
    ButtonBox,
}

/// The serial rates `COMM` can set (8 data bits, no parity, 1 stop bit, no handshake).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Baud {
    /// 9600 (code 0, the power-on rate).
    B9600,
    /// 19200 (code 2).
    B19200,
    /// 38400 (code 3).
    B38400,
    /// 57600 (code 4).
    B57600,
    /// 115200 (code 5, what scikit-surgerynditracker sets).
    B115200,
    /// 230400 (code A).
    B230400,
    /// 921600 (code 6).
    B921600,
}

impl Baud {
    fn code(self) -> char {
        match self {
            Self::B9600 => '0',
            Self::B19200 => '2',
            Self::B38400 => '3',
            Self::B57600 => '4',
            Self::B115200 => '5',
            Self::B230400 => 'A',
            Self::B921600 => '6',
        }
    }
}

/// A command to the tracker, with typed arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Command {
    /// `INIT`: initialise the system.
    Init,
    /// `VER n`: version information (0: the system, with its `Freeze Tag:` line).
    Ver(u8),
    /// `COMM`: change the serial rate (the reply comes at the old rate).
    Comm(Baud),
    /// `BEEP n`: beep n times (1 to 9).
    Beep(u8),
    /// `PHSR`: port handles by status.
    Phsr(PhsrFilter),
    /// `PINIT hh`: initialise a port handle.
    Pinit(u8),
    /// `PENA hhP`: enable a port handle with a tracking priority.
    Pena(u8, Priority),
    /// `PDIS hh`: disable a port handle.
    Pdis(u8),
    /// `TSTART`: start tracking.
    Tstart,
    /// `TSTOP`: stop tracking.
    Tstop,
    /// `TX oooo`: a frame in text, reply option bits (0x0001: transforms).
    Tx(u16),
    /// `BX oooo`: a frame in binary, reply option bits.
    Bx(u16),
}

impl Command {
    /// The command's name on the wire.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Init => "INIT",
            Self::Ver(_) => "VER",
            Self::Comm(_) => "COMM",
            Self::Beep(_) => "BEEP",
            Self::Phsr(_) => "PHSR",
            Self::Pinit(_) => "PINIT",
            Self::Pena(..) => "PENA",
            Self::Pdis(_) => "PDIS",
            Self::Tstart => "TSTART",
            Self::Tstop => "TSTOP",
            Self::Tx(_) => "TX",
            Self::Bx(_) => "BX",
        }
    }

    /// The arguments as sent (`0801` for TX with options 0x0801, …).
    pub fn args(&self) -> String {
        let mut out = ArgBuf::default();
        self.write_args(&mut out);
        String::from_utf8_lossy(out.bytes()).into_owned()
    }

    /// The arguments into a fixed buffer (no allocation).
    fn write_args(&self, out: &mut ArgBuf) {
        use std::fmt::Write as _;
        // ArgBuf's 16 bytes hold the longest arguments (`COMM` 5, `VER` 3, `TX` 4).
        let _ = match *self {
            Self::Init | Self::Tstart | Self::Tstop => Ok(()),
            Self::Ver(n) => write!(out, "{n}"),
            Self::Comm(baud) => write!(out, "{}0000", baud.code()),
            Self::Beep(n) => write!(out, "{}", n.clamp(1, 9)),
            Self::Phsr(filter) => write!(out, "{:02X}", filter.code()),
            Self::Pinit(h) | Self::Pdis(h) => write!(out, "{h:02X}"),
            Self::Pena(h, p) => write!(
                out,
                "{h:02X}{}",
                match p {
                    Priority::Static => 'S',
                    Priority::Dynamic => 'D',
                    Priority::ButtonBox => 'B',
                }
            ),
            // 4 hex digits: `TX:0801` asks for transforms (0x0001) of every handle,
            // out-of-volume ones included (0x0800).
            Self::Tx(options) | Self::Bx(options) => write!(out, "{options:04X}"),
        };
    }

    /// The bytes to send: `NAME:ARGS` + CRC + CR with `crc`, else `NAME ARGS` + CR.
    pub fn encode(&self, crc: bool) -> Vec<u8> {
        let mut out = Vec::new();
        self.encode_into(crc, &mut out);
        out
    }

    /// [`Self::encode`] into `out` (cleared first; no allocation once its
    /// capacity holds the command).
    pub fn encode_into(&self, crc: bool, out: &mut Vec<u8>) {
        let mut args = ArgBuf::default();
        self.write_args(&mut args);
        encode_command_into(self.name(), args.bytes(), crc, out);
    }
}

/// A command's arguments, formatted without allocating.
#[derive(Default)]
struct ArgBuf {
    bytes: [u8; 16],
    len: usize,
}

impl ArgBuf {
    fn bytes(&self) -> &[u8] {
        self.bytes.get(..self.len).unwrap_or_default()
    }
}

impl std::fmt::Write for ArgBuf {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        let dest = self.bytes.get_mut(self.len..end).ok_or(std::fmt::Error)?;
        dest.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}
