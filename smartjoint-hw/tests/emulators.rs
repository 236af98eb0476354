//! Drivers against the emulators over real pseudo-terminals.

use smartjoint_hw::aurora::device::AuroraDevice;
use smartjoint_hw::aurora::geometry::{axis, bend_angle, rotate};
use smartjoint_hw::aurora::AuroraTracker;
use smartjoint_hw::aurora::Transform;
use smartjoint_hw::bench::AngleSensor;
use smartjoint_hw::cpx::device::CpxDevice;
use smartjoint_hw::cpx::CpxSupply;
use smartjoint_hw::cpx::Output;
use smartjoint_hw::pty::{lock, Emulator};
use smartjoint_hw::transport::{ErrorKind, TransportError};
use smartjoint_hw::{aurora, cpx};
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_millis(500);

fn open(path: &str) -> serialport::TTYPort {
    serialport::new(path, 9600)
        .timeout(Duration::from_millis(20))
        .open_native()
        .expect("the pty opens like a serial port")
}

#[test]
fn supply_driver_drives_both_outputs_in_constant_current() {
    let emu = Emulator::spawn(CpxDevice::new()).expect("pty");
    {
        let mut d = lock(emu.device());
        d.set_load(1, 0.9);
        d.set_load(2, 0.9);
    }
    let mut psu = CpxSupply::connect(open(emu.path()), 12.0, TIMEOUT).expect("connects");
    assert!(psu.identify().expect("IDN").model.contains("CPX200DP"));
    psu.set_current(Output::One, 0.8).expect("set");
    let (v, a) = psu.measured(Output::One).expect("readback");
    assert!(
        (a - 0.8).abs() < 1e-9 && (v - 0.72).abs() < 0.01,
        "{v} V {a} A: CC into the 0.9 Ω wire"
    );
    assert!(psu.is_on(Output::One).expect("query"));
    assert!(!psu.is_on(Output::Two).expect("query"));
    psu.set_current(Output::One, 0.0).expect("off");
    // Settings get no reply; a query after them sees them done (commands run in order).
    assert!(!psu.is_on(Output::One).expect("query"));
    assert!(!lock(emu.device()).outputs[0].on);
    psu.set_current(Output::Two, 1.1).expect("set");
    psu.all_off().expect("confirmed off");
    let d = lock(emu.device());
    assert!(
        !d.outputs[0].on && !d.outputs[1].on,
        "the emulator's own state says off"
    );
}

#[test]
fn supply_driver_refuses_another_instrument_and_times_out_on_silence() {
    let mut dev = CpxDevice::new();
    dev.identity = "AIM-TTI, PL303QMD-P, 1, 1".into();
    let emu = Emulator::spawn(dev).expect("pty");
    let e = CpxSupply::connect(open(emu.path()), 12.0, TIMEOUT).err();
    assert!(matches!(e, Some(cpx::Error::WrongDevice(_))), "{e:?}");
    assert_eq!(e.map(|e| e.kind()), Some(ErrorKind::WrongDevice));
    let emu = Emulator::spawn(CpxDevice::new()).expect("pty");
    emu.set_reply_delay(Duration::from_millis(800));
    let e = CpxSupply::connect(open(emu.path()), 12.0, TIMEOUT).err();
    assert!(
        matches!(e, Some(cpx::Error::Transport(TransportError::Timeout(_)))),
        "{e:?}"
    );
    assert_eq!(e.map(|e| e.kind()), Some(ErrorKind::Timeout));
}

fn tracker(
    binary: bool,
    tag: &str,
) -> (Emulator<AuroraDevice>, AuroraTracker<serialport::TTYPort>) {
    let emu = Emulator::spawn(AuroraDevice::new(2, tag).expect("valid")).expect("pty");
    let t = AuroraTracker::connect(open(emu.path()), binary, TIMEOUT).expect("connects");
    (emu, t)
}

#[test]
fn tracker_driver_connects_and_reads_tx_and_bx_frames() {
    for binary in [false, true] {
        let (emu, mut t) = tracker(binary, "AURORA Rev 015");
        assert_eq!(t.handles(), &[0x0A, 0x0B]);
        let bend = 25f64.to_radians();
        {
            let mut d = lock(emu.device());
            let base = [0.0, 0.0, 1.0];
            d.sensors[0].point(base);
            d.sensors[1].point(rotate(base, [1.0, 0.0, 0.0], bend));
        }
        let f = t.frame().expect("frame");
        let axis_of = |h: u8| match f.get(h) {
            Transform::Valid { q, .. } => axis(q).expect("unit"),
            other => panic!("{other:?}"),
        };
        let got = bend_angle(axis_of(0x0A), axis_of(0x0B), [1.0, 0.0, 0.0]).expect("in plane");
        // TX carries 4 decimals of the quaternion: about 1e-4 rad.
        assert!(
            (got - bend).abs() < 3e-4,
            "binary={binary}: {got} vs {bend}"
        );
        // A sensor reported missing is a value, not an error.
        lock(emu.device()).sensors[1].missing = true;
        let f = t.frame().expect("frame");
        assert!(matches!(f.get(0x0B), Transform::Missing { .. }));
        t.stop().expect("TSTOP");
        // Out of tracking the device refuses frames with ERROR0C.
        let e = t.frame().err();
        assert!(
            matches!(
                e,
                Some(aurora::Error::Reply(aurora::AuroraError::Device(0x0C)))
            ),
            "{e:?}"
        );
        assert_eq!(e.map(|e| e.kind()), Some(ErrorKind::DeviceReported));
    }
}

#[test]
fn tracker_faults_are_typed_errors() {
    let (emu, mut t) = tracker(true, "AURORA Rev 015");
    lock(emu.device()).faults.corrupt_crc = 1;
    let e = t.frame().err();
    assert!(
        matches!(
            e,
            Some(aurora::Error::Reply(aurora::AuroraError::Crc { .. }))
        ),
        "{e:?}"
    );
    assert_eq!(e.map(|e| e.kind()), Some(ErrorKind::Corrupt));
    // The next frame is fine again.
    t.frame().expect("frame");
    lock(emu.device()).faults.drop_replies = 1;
    let e = t.frame().err();
    assert!(
        matches!(
            e,
            Some(aurora::Error::Transport(TransportError::Timeout(_)))
        ),
        "{e:?}"
    );
    assert_eq!(e.map(|e| e.kind()), Some(ErrorKind::Timeout));
}

#[test]
fn three_sensors_measure_two_joints_in_series() {
    let emu = Emulator::spawn(AuroraDevice::new(3, "AURORA Rev 015").expect("valid")).expect("pty");
    let (j1, j2) = (30f64.to_radians(), -12f64.to_radians());
    {
        let mut d = lock(emu.device());
        let base = [0.0, 0.0, 1.0];
        d.sensors[0].point(base);
        let tip1 = rotate(base, [1.0, 0.0, 0.0], j1);
        d.sensors[1].point(tip1);
        d.sensors[2].point(rotate(tip1, [1.0, 0.0, 0.0], j2));
    }
    let t = AuroraTracker::connect(open(emu.path()), true, TIMEOUT).expect("connects");
    let mut chain = smartjoint_hw::bench::EmtChainReader::new(
        t,
        vec![0x0A, 0x0B, 0x0C],
        vec![[1.0, 0.0, 0.0]; 2],
    )
    .expect("3 sensors, 2 joints");
    assert_eq!(chain.joints(), 2);
    let mut angles = [None; 2];
    chain.read_angles(&mut angles).expect("frame");
    assert!((angles[0].expect("seen") - j1).abs() < 1e-5);
    assert!((angles[1].expect("seen") - j2).abs() < 1e-5);
    // A buffer for another number of joints is refused, not half filled.
    assert!(chain.read_angles(&mut [None; 3]).is_err());
    // The middle sensor lost: neither joint can be measured.
    lock(emu.device()).sensors[1].missing = true;
    chain.read_angles(&mut angles).expect("frame");
    assert_eq!(angles, [None, None]);
}

/// Reads CR LF-terminated lines from `port` until `n` are in or `limit` passes.
fn read_lines(port: &mut serialport::TTYPort, n: usize, limit: Duration) -> Vec<String> {
    use std::io::Read;
    let start = std::time::Instant::now();
    let mut text = Vec::new();
    let mut buf = [0u8; 4096];
    while text.iter().filter(|&&b| b == b'\n').count() < n && start.elapsed() < limit {
        match port.read(&mut buf) {
            Ok(k) => text.extend_from_slice(&buf[..k]),
            Err(_) => continue,
        }
    }
    String::from_utf8_lossy(&text)
        .lines()
        .map(str::to_string)
        .collect()
}

/// A client that writes 10,000 queries before reading any answer gets all
/// 10,000: the emulator waits for the client as a line with flow control
/// would, instead of dropping replies.
#[test]
fn the_supply_emulator_applies_back_pressure_instead_of_dropping_replies() {
    use serialport::SerialPort;
    use std::io::Write;
    let emu = Emulator::spawn(CpxDevice::new()).expect("pty");
    // One open port (a serial port is opened exclusively), a second handle to write.
    let mut r = open(emu.path());
    let mut w = r.try_clone_native().expect("clone");
    w.set_timeout(Duration::from_secs(60)).expect("timeout");
    let writer = std::thread::spawn(move || {
        for _ in 0..10_000 {
            w.write_all(b"*IDN?\n")
                .expect("the line takes every query, in time");
        }
        w.flush().expect("flush");
        w
    });
    // Start reading only once the writer has filled every buffer on the way.
    std::thread::sleep(Duration::from_millis(500));
    let lines = read_lines(&mut r, 10_000, Duration::from_secs(60));
    let _w = writer.join().expect("writer");
    let answered = lines.iter().filter(|l| l.contains("CPX200DP")).count();
    assert_eq!(answered, 10_000, "every *IDN? answered");
}

/// A line longer than the device takes is rejected whole, never cut into a
/// shorter command that happens to be valid.
#[test]
fn over_long_lines_are_rejected_whole() {
    use std::io::Write;
    let emu = Emulator::spawn(CpxDevice::new()).expect("pty");
    let mut port = open(emu.path());
    let long = format!("OP1 1{}junk\n", " ".repeat(5_000));
    port.write_all(long.as_bytes()).expect("write");
    // Even a valid command padded past the limit is refused.
    let padded = format!("OP2 1{}\n", " ".repeat(5_000));
    port.write_all(padded.as_bytes()).expect("write");
    port.write_all(b"OP1?\nOP2?\n*ESR?\n").expect("write");
    let lines = read_lines(&mut port, 3, Duration::from_secs(5));
    assert_eq!(
        lines,
        ["0", "0", "160"],
        "both off; ESR: power-on + command error"
    );
    assert!(!lock(emu.device()).outputs[0].on && !lock(emu.device()).outputs[1].on);

    let emu = Emulator::spawn(AuroraDevice::new(2, "AURORA Rev 015").expect("valid")).expect("pty");
    let mut port = open(emu.path());
    let long = format!("BEEP:{}\r", "1".repeat(5_000));
    port.write_all(long.as_bytes()).expect("write");
    let reply = read_until_cr(&mut port);
    assert_eq!(reply, b"ERROR02", "command too long, framed with its CRC");
}

fn read_until_cr(port: &mut serialport::TTYPort) -> Vec<u8> {
    use std::io::Read;
    let start = std::time::Instant::now();
    let mut out = Vec::new();
    let mut b = [0u8; 1];
    while !out.ends_with(b"\r") && start.elapsed() < Duration::from_secs(5) {
        if let Ok(1) = port.read(&mut b) {
            out.push(b[0]);
        }
    }
    smartjoint_hw::aurora::parse_text_reply(&out)
        .map(String::into_bytes)
        .unwrap_or_else(|e| match e {
            smartjoint_hw::aurora::AuroraError::Device(code) => {
                format!("ERROR{code:02X}").into_bytes()
            }
            other => panic!("{other}: {:?}", String::from_utf8_lossy(&out)),
        })
}

/// A client killed between its query and the reply leaves that reply in the
/// line; the next client's connect clears it instead of reading it as its
/// own answer (it used to fail with "malformed reply").
#[test]
fn a_stale_reply_left_by_a_killed_client_does_not_break_the_next_connect() {
    use std::io::Write;
    let (emu, t) = tracker(true, "AURORA Rev 015");
    drop(t);
    let mut dead = open(emu.path());
    dead.write_all(b"BX 0801\r").expect("write");
    std::thread::sleep(Duration::from_millis(100));
    drop(dead);
    let mut t = AuroraTracker::connect(open(emu.path()), true, TIMEOUT).expect("connects");
    t.frame().expect("frame");
    let psu = Emulator::spawn(CpxDevice::new()).expect("pty");
    let mut dead = open(psu.path());
    dead.write_all(b"*IDN?\nOP1?\n").expect("write");
    std::thread::sleep(Duration::from_millis(100));
    drop(dead);
    CpxSupply::connect(open(psu.path()), 12.0, TIMEOUT).expect("connects");
}
