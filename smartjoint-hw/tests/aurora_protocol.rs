//! The Aurora protocol against the test vectors and byte-for-byte examples
//! of NDI's protocol (captured from ndicapi and its tests).

use proptest::prelude::*;
use smartjoint_hw::aurora::*;

#[test]
fn crc_matches_ndi_vectors() {
    assert_eq!(crc16(b"123456789"), 0xBB3D);
    for (text, crc) in [
        ("OKAY", 0xA896),
        ("RESET", 0xBE6F),
        ("ERROR01", 0x6BC2),
        ("ERROR04", 0x6802),
        ("ERROR0C", 0x4E42),
        ("00", 0x1414),
        ("010A001", 0xC1B5),
        ("Testing!", 0xA81C),
        ("Info.Timeout.PINIT=5\n", 0x96A7),
        ("1", 0xD4C1),
        ("INIT:", 0xE3A5),
        ("VER:0", 0x65EE),
        ("GETINFO:Features.Firmware.Version", 0x0492),
        ("COMM:50000", 0x0048),
        ("TX:0801", 0xC19B),
        ("BX:0801", 0x00EC),
        ("040A0010B0010C0010D001", 0xECFB),
        ("040A01F0B01F0C01F0D01F", 0x2DDB),
        ("TSTART:", 0x5423),
        ("TSTOP:", 0x2C14),
        ("BEEP 1", 0xE40F),
    ] {
        assert_eq!(crc16(text.as_bytes()), crc, "{text:?}");
    }
}

#[test]
fn commands_are_framed_as_ndicapi_sends_them() {
    assert_eq!(encode_command("INIT", "", true), b"INIT:E3A5\r");
    assert_eq!(encode_command("VER", "0", true), b"VER:065EE\r");
    assert_eq!(encode_command("COMM", "50000", true), b"COMM:500000048\r");
    assert_eq!(encode_command("TX", "0801", true), b"TX:0801C19B\r");
    assert_eq!(encode_command("BX", "0801", true), b"BX:080100EC\r");
    assert_eq!(encode_command("TSTART", "", true), b"TSTART:5423\r");
    assert_eq!(encode_command("PHSR", "02", true), b"PHSR:02E17E\r");
    // The space form carries no CRC.
    assert_eq!(encode_command("TX", "0801", false), b"TX 0801\r");
    assert_eq!(encode_command("INIT", "", false), b"INIT\r");
}

#[test]
fn the_device_side_checks_the_crc_over_the_exact_bytes() {
    for line in [
        &b"PINIT:0AD5EB"[..],
        b"PINIT:0a0DEA",
        b"PENA:0ADAD1E",
        b"PENA:0aD6D07",
        b"PHSR:0321BF",
    ] {
        let c = parse_command(line).expect("valid CRC");
        assert!(c.had_crc);
        assert!(c.name == "PINIT" || c.name == "PENA" || c.name == "PHSR");
    }
    assert_eq!(parse_command(b"PINIT:0a0DEA").expect("valid").args, "0a");
    assert!(matches!(
        parse_command(b"PINIT:0a0DEB"),
        Err(AuroraError::Crc { .. })
    ));
    let space = parse_command(b"tx 0801").expect("space form");
    assert_eq!(
        (space.name.as_str(), space.args.as_str(), space.had_crc),
        ("TX", "0801", false)
    );
}

#[test]
fn text_replies_and_errors() {
    assert_eq!(frame_reply("OKAY"), b"OKAYA896\r");
    assert_eq!(parse_text_reply(b"OKAYA896\r"), Ok("OKAY".into()));
    assert_eq!(
        parse_text_reply(b"okaya896"),
        Err(AuroraError::Crc {
            received: 0xA896,
            computed: crc16(b"okay")
        })
    );
    assert_eq!(
        parse_text_reply(b"ERROR016BC2\r"),
        Err(AuroraError::Device(0x01))
    );
    assert_eq!(
        parse_text_reply(b"ERROR0C4e42\r"),
        Err(AuroraError::Device(0x0C)),
        "hex in either case"
    );
    assert!(matches!(
        parse_text_reply(b"OKAYA897\r"),
        Err(AuroraError::Crc { .. })
    ));
    assert!(matches!(
        parse_text_reply(b"OK"),
        Err(AuroraError::Malformed(_))
    ));
}

#[test]
fn phsr_round_trips() {
    let handles = parse_phsr("020A0010B001").expect("valid");
    assert_eq!(
        handles,
        vec![
            PortHandle {
                handle: 0x0A,
                status: 0x001
            },
            PortHandle {
                handle: 0x0B,
                status: 0x001
            }
        ]
    );
    assert_eq!(encode_phsr(&handles), "020A0010B001");
    assert_eq!(frame_reply("020A0010B001"), b"020A0010B001C53E\r");
    assert_eq!(parse_phsr("00").expect("valid"), vec![]);
    assert!(parse_phsr("020A001").is_err());
}

const TX_EXAMPLE: &str = "020A+09659+02588+00000+00000+001234-000567-012345+001230000003100000101\n0BMISSING0000003100000101\n0000";

fn example_frame() -> Frame {
    Frame {
        handles: vec![
            (
                0x0A,
                Transform::Valid {
                    q: [0.9659, 0.2588, 0.0, 0.0],
                    t_mm: [12.34, -5.67, -123.45],
                    rms_mm: 0.0123,
                    port_status: 0x31,
                    frame: 0x101,
                },
            ),
            (
                0x0B,
                Transform::Missing {
                    port_status: 0x31,
                    frame: 0x101,
                },
            ),
        ],
        system_status: 0,
    }
}

#[test]
fn tx_matches_the_two_handle_example() {
    let f = parse_tx(TX_EXAMPLE).expect("valid");
    assert_eq!(f.handles.len(), 2);
    match f.handles[0].1 {
        Transform::Valid {
            q,
            t_mm,
            rms_mm,
            port_status,
            frame,
        } => {
            for (a, b) in q.iter().zip([0.9659, 0.2588, 0.0, 0.0]) {
                assert!((a - b).abs() < 1e-12);
            }
            for (a, b) in t_mm.iter().zip([12.34, -5.67, -123.45]) {
                assert!((a - b).abs() < 1e-9);
            }
            assert!((rms_mm - 0.0123).abs() < 1e-12);
            assert_eq!((port_status, frame), (0x31, 0x101));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        f.get(0x0B),
        Transform::Missing {
            port_status: 0x31,
            frame: 0x101
        }
    );
    assert_eq!(f.get(0x0C), Transform::Disabled);
    assert_eq!(encode_tx(&example_frame()), TX_EXAMPLE);
    // The whole reply with its CRC, as on the wire.
    let wire = frame_reply(TX_EXAMPLE);
    assert!(
        wire.ends_with(b"FE2D\r"),
        "{}",
        String::from_utf8_lossy(&wire)
    );
    assert_eq!(
        parse_tx(&parse_text_reply(&wire).expect("valid")).expect("valid"),
        f
    );
}

const BX_EXAMPLE: [u8; 63] = [
    0xc4, 0xa5, 0x37, 0x00, 0x3b, 0x23, 0x02, 0x0a, 0x01, 0xea, 0x46, 0x77, 0x3f, 0xee, 0x83, 0x84,
    0x3e, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xa4, 0x70, 0x45, 0x41, 0xa4, 0x70, 0xb5,
    0xc0, 0x66, 0xe6, 0xf6, 0xc2, 0xf0, 0x85, 0x49, 0x3c, 0x31, 0x00, 0x00, 0x00, 0x01, 0x01, 0x00,
    0x00, 0x0b, 0x02, 0x31, 0x00, 0x00, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0xe5, 0x54,
];

#[test]
fn bx_matches_the_two_handle_example_byte_for_byte() {
    let frame = Frame {
        handles: vec![
            (
                0x0A,
                Transform::Valid {
                    // Rotated 30° about x: (cos 15°, sin 15°, 0, 0).
                    q: [15f64.to_radians().cos(), 15f64.to_radians().sin(), 0.0, 0.0],
                    t_mm: [12.34, -5.67, -123.45],
                    rms_mm: 0.0123,
                    port_status: 0x31,
                    frame: 0x101,
                },
            ),
            (
                0x0B,
                Transform::Missing {
                    port_status: 0x31,
                    frame: 0x101,
                },
            ),
        ],
        system_status: 0,
    };
    assert_eq!(encode_bx(&frame), BX_EXAMPLE.to_vec());
    let parsed = parse_bx(&BX_EXAMPLE).expect("valid");
    assert_eq!(parsed.handles.len(), 2);
    assert_eq!(
        parsed.get(0x0B),
        Transform::Missing {
            port_status: 0x31,
            frame: 0x101
        }
    );
    // A flipped body byte is a CRC error; a flipped header byte too.
    let mut bad = BX_EXAMPLE;
    bad[20] ^= 1;
    assert!(matches!(parse_bx(&bad), Err(AuroraError::Crc { .. })));
    let mut bad = BX_EXAMPLE;
    bad[2] ^= 1;
    assert!(parse_bx(&bad).is_err());
    // Outside tracking the device answers BX in text.
    assert_eq!(parse_bx(b"ERROR0C4E42\r"), Err(AuroraError::Device(0x0C)));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Random and truncated bytes: every parser answers with a value or a typed error, never a panic.
    #[test]
    fn parsers_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200), cut in 0usize..63) {
        let _ = parse_text_reply(&bytes);
        let _ = parse_command(&bytes);
        let _ = parse_bx(&bytes);
        let _ = parse_bx(&BX_EXAMPLE[..cut]);
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_tx(&text);
        let _ = parse_tx(&TX_EXAMPLE[..cut.min(TX_EXAMPLE.len())]);
        let _ = parse_phsr(&text);
    }

    /// TX and BX encoders and parsers agree on any frame.
    #[test]
    fn frames_round_trip(
        n in 0usize..4,
        q in proptest::array::uniform4(-1.0f64..1.0),
        t in proptest::array::uniform3(-500.0f64..500.0),
        missing in any::<bool>(),
        frame_no in any::<u32>(),
    ) {
        let handles = (0..n).map(|i| {
            let h = 0x0A + i as u8;
            let data = if missing && i == 0 {
                Transform::Missing { port_status: 0x31, frame: frame_no }
            } else {
                Transform::Valid { q, t_mm: t, rms_mm: 0.01, port_status: 0x31, frame: frame_no }
            };
            (h, data)
        }).collect();
        let f = Frame { handles, system_status: 0x0040 };
        let tx = parse_tx(&encode_tx(&f)).expect("TX parses");
        let bx = parse_bx(&encode_bx(&f)).expect("BX parses");
        prop_assert_eq!(tx.handles.len(), n);
        prop_assert_eq!(bx.handles.len(), n);
        for ((_, a), (_, b)) in tx.handles.iter().zip(bx.handles.iter()) {
            match (a, b) {
                (Transform::Valid { q: qa, t_mm: ta, .. }, Transform::Valid { q: qb, t_mm: tb, .. }) => {
                    for (x, y) in qa.iter().zip(qb) { prop_assert!((x - y).abs() < 1e-4); }
                    for (x, y) in ta.iter().zip(tb) { prop_assert!((x - y).abs() < 0.01); }
                }
                (Transform::Missing { frame: fa, .. }, Transform::Missing { frame: fb, .. }) => prop_assert_eq!(fa, fb),
                other => prop_assert!(false, "{:?}", other),
            }
        }
    }
}
