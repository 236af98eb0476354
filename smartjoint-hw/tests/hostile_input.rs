//! Hostile input: every parser and both device state machines take arbitrary
//! bytes (non-ASCII UTF-8, NUL, binary, lying BX lengths behind correct CRCs,
//! megabyte lines) and answer with a value or a typed error, never a panic.
//!
//! Case counts: each property runs `max(25_000, PROPTEST_CASES)` cases, six
//! properties: at least 150,000 cases per CI run; the drivers over a hostile
//! line, 400 (each waits out its deadlines).

use proptest::prelude::*;
use smartjoint_hw::aurora::device::AuroraDevice;
use smartjoint_hw::aurora::{
    crc16, parse_bx, parse_command, parse_phsr, parse_text_reply, parse_tx, BX_START,
};
use smartjoint_hw::cpx::device::CpxDevice;
use smartjoint_hw::cpx::{self, Command, Output};

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(0u32)
        .max(25_000);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

/// Bytes of every kind: raw, UTF-8 text with any character, and the names
/// the devices know followed by junk.
fn hostile() -> impl Strategy<Value = Vec<u8>> {
    let names = prop::sample::select(vec![
        "TX:", "BX:", "PHSR:", "PINIT:", "PENA:", "COMM:", "VER:", "INIT:", "TSTART:", "OP1 ",
        "OPALL ", "I1 ", "V2V ", "*IDN?", "I1O?", "LSR2?", "", "ERROR", "TX ", ":",
    ]);
    prop_oneof![
        prop::collection::vec(any::<u8>(), 0..300),
        "\\PC{0,80}".prop_map(String::into_bytes),
        (names, "[\\x00-\\x7f\\u{80}-\\u{10ffff}]{0,40}")
            .prop_map(|(n, rest)| format!("{n}{rest}").into_bytes()),
    ]
}

/// A BX reply whose header and body CRCs are right but whose contents lie:
/// a handle count or status that the length does not carry.
fn lying_bx() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(any::<u8>(), 0..120).prop_map(|body| {
        let mut out = BX_START.to_le_bytes().to_vec();
        out.extend_from_slice(&(body.len() as u16).to_le_bytes());
        let header_crc = crc16(&out);
        out.extend_from_slice(&header_crc.to_le_bytes());
        out.extend_from_slice(&body);
        out.extend_from_slice(&crc16(&body).to_le_bytes());
        out
    })
}

fn every_command() -> Vec<Command> {
    let mut v = vec![
        Command::SetAllOutputs(true),
        Command::Identify,
        Command::ResetTrips,
        Command::ClearStatus,
        Command::ExecutionError,
        Command::Local,
    ];
    for o in [Output::One, Output::Two] {
        v.extend([
            Command::SetVoltage {
                output: o,
                volts: 12.0,
                verify: true,
            },
            Command::SetCurrent {
                output: o,
                amps: 0.5,
            },
            Command::SetOutput {
                output: o,
                on: true,
            },
            Command::VoltageSetpoint(o),
            Command::CurrentSetpoint(o),
            Command::VoltageOutput(o),
            Command::CurrentOutput(o),
            Command::OutputState(o),
            Command::LimitStatus(o),
        ]);
    }
    v
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn aurora_host_side_parsers_never_panic(bytes in hostile()) {
        let _ = parse_text_reply(&bytes);
        let _ = parse_bx(&bytes);
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_tx(&text);
        let _ = parse_phsr(&text);
    }

    #[test]
    fn aurora_command_parser_never_panics(bytes in hostile()) {
        if let Ok(c) = parse_command(&bytes) {
            // A parsed name is what the line started with, upper-cased.
            prop_assert!(c.name.bytes().all(|b| b.is_ascii_alphanumeric()));
            prop_assert!(!c.name.is_empty());
        }
    }

    #[test]
    fn lying_bx_lengths_are_errors(bytes in lying_bx()) {
        // Both CRCs are right; whatever the body claims, the parser stays inside it.
        if let Ok(frame) = parse_bx(&bytes) {
            prop_assert!(frame.handles.len() <= bytes.len());
        }
    }

    #[test]
    fn cpx_reply_parser_never_panics(bytes in hostile()) {
        let text = String::from_utf8_lossy(&bytes);
        for c in every_command() {
            let _ = cpx::parse_reply(&c, &text);
        }
    }

    #[test]
    fn cpx_device_takes_any_line(lines in prop::collection::vec(hostile(), 1..6)) {
        let mut psu = CpxDevice::new();
        psu.set_load(1, 0.9);
        for line in &lines {
            for reply in psu.handle_line(line) {
                prop_assert!(!reply.contains('\n'));
            }
            for o in &psu.outputs {
                let (v, a) = o.measured();
                prop_assert!(v.is_finite() && a.is_finite());
            }
        }
    }

    #[test]
    fn aurora_device_takes_any_line(lines in prop::collection::vec(hostile(), 1..6)) {
        let mut tracker = AuroraDevice::new(2, "AURORA Rev 015").expect("valid");
        // Tracking on, so TX/BX junk reaches the frame code too.
        tracker.handle_line(b"TSTART:5423");
        for line in &lines {
            let reply = tracker.handle_line(line);
            // Every reply is framed: a text reply ends in CR, a binary one starts with A5C4.
            prop_assert!(
                reply.is_empty()
                    || reply.ends_with(b"\r")
                    || reply.starts_with(&BX_START.to_le_bytes())
            );
        }
    }
}

/// The line that used to panic (a `str` sliced inside a multi-byte character).
#[test]
fn a_non_ascii_crc_field_is_an_error() {
    assert!(parse_command("TX:é123".as_bytes()).is_err());
    assert!(parse_command("TX:12é".as_bytes()).is_err());
    assert!(
        parse_command("TX:+ABC".as_bytes()).is_err(),
        "a sign is not hex"
    );
    let mut tracker = AuroraDevice::new(2, "AURORA Rev 015").expect("valid");
    assert_eq!(tracker.handle_line("TX:é123".as_bytes()), b"ERROR016BC2\r");
}

/// Megabyte lines of each kind through every parser and both devices.
#[test]
fn megabyte_lines_are_answered() {
    let mb = 1 << 20;
    let lines: [Vec<u8>; 4] = [
        vec![b'A'; mb],
        vec![0u8; mb],
        "é".repeat(mb / 2).into_bytes(),
        [b"TX:".as_slice(), &vec![b'9'; mb]].concat(),
    ];
    let mut psu = CpxDevice::new();
    let mut tracker = AuroraDevice::new(2, "AURORA Rev 015").expect("valid");
    for line in &lines {
        let _ = parse_command(line);
        let _ = parse_text_reply(line);
        let _ = parse_bx(line);
        let _ = parse_tx(&String::from_utf8_lossy(line));
        let _ = cpx::parse_reply(&Command::Identify, &String::from_utf8_lossy(line));
        assert!(psu.handle_line(line).is_empty());
        assert!(!tracker.handle_line(line).is_empty());
    }
}

/// A line that answers with `bytes` (in small chunks) and then nothing:
/// what a broken, noisy or hostile device sends, which no emulator produces.
struct HostileLine {
    bytes: std::collections::VecDeque<u8>,
}

impl std::io::Read for HostileLine {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.bytes.is_empty() {
            return Err(std::io::ErrorKind::TimedOut.into());
        }
        let n = buf.len().min(self.bytes.len()).min(7);
        for b in buf.iter_mut().take(n) {
            *b = self.bytes.pop_front().unwrap_or(0);
        }
        Ok(n)
    }
}

impl std::io::Write for HostileLine {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn line(parts: &[Vec<u8>]) -> HostileLine {
    HostileLine {
        bytes: parts.concat().into(),
    }
}

proptest! {
    // Each case waits out the drivers' deadlines (1 ms, 5 ms for a switch-off).
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Both drivers over a line that sends anything (half replies, lying BX
    /// lengths, binary junk, then silence): every call ends in a value or a
    /// typed error within its deadline, never a panic, and the output guard's
    /// switch-off over such a line reports an error rather than "confirmed".
    #[test]
    fn drivers_over_a_hostile_line_end_in_a_value_or_an_error(
        parts in prop::collection::vec(prop_oneof![hostile(), lying_bx()], 0..6),
    ) {
        use smartjoint_hw::aurora::AuroraTracker;
        use smartjoint_hw::cpx::CpxSupply;
        use std::time::{Duration, Instant};
        let timeout = Duration::from_millis(1);
        let start = Instant::now();
        if let Ok(mut t) = AuroraTracker::connect(line(&parts), true, timeout) {
            let _ = t.frame();
        }
        let _ = CpxSupply::connect(line(&parts), 12.0, timeout);
        let mut s = CpxSupply::attach(line(&parts), timeout);
        let _ = s.measured(Output::One);
        let _ = s.is_on(Output::Two);
        let off = CpxSupply::attach(line(&parts), timeout).take_over_off();
        // "Confirmed off" needs two replies that say 0: junk rarely does.
        if off.is_ok() {
            let text = String::from_utf8_lossy(&parts.concat()).into_owned();
            prop_assert!(text.matches('0').count() >= 2, "{text:?}");
        }
        prop_assert!(start.elapsed() < Duration::from_secs(5));
    }
}
