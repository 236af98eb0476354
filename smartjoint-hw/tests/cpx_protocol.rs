//! CPX200DP commands, replies and the emulated device's physics
//! (the facts in the `cpx` module docs).

use proptest::prelude::*;
use smartjoint_hw::cpx::device::{lsr, CpxDevice, ESR_COMMAND_ERROR};
use smartjoint_hw::cpx::*;

#[test]
fn commands_encode_as_the_manual_writes_them() {
    assert_eq!(
        Command::SetVoltage {
            output: Output::One,
            volts: 12.5,
            verify: false
        }
        .encode(),
        "V1 12.50\n"
    );
    assert_eq!(
        Command::SetVoltage {
            output: Output::Two,
            volts: 3.0,
            verify: true
        }
        .encode(),
        "V2V 3.00\n"
    );
    assert_eq!(
        Command::SetCurrent {
            output: Output::One,
            amps: 0.5
        }
        .encode(),
        "I1 0.500\n"
    );
    assert_eq!(
        Command::SetOutput {
            output: Output::Two,
            on: true
        }
        .encode(),
        "OP2 1\n"
    );
    assert_eq!(Command::SetAllOutputs(false).encode(), "OPALL 0\n");
    assert_eq!(Command::VoltageOutput(Output::One).encode(), "V1O?\n");
    assert_eq!(Command::CurrentOutput(Output::Two).encode(), "I2O?\n");
    assert_eq!(Command::Identify.encode(), "*IDN?\n");
    assert!(Command::Identify.expects_reply());
    assert!(!Command::SetOutput {
        output: Output::One,
        on: false
    }
    .expects_reply());
}

#[test]
fn replies_parse_as_real_units_send_them() {
    let v1 = Command::VoltageSetpoint(Output::One);
    assert_eq!(parse_reply(&v1, "V1 12.00\r\n"), Ok(Reply::Setpoint(12.0)));
    assert_eq!(parse_reply(&v1, "V1 5.00"), Ok(Reply::Setpoint(5.0)));
    assert!(parse_reply(&v1, "V2 5.00").is_err(), "wrong output");
    assert_eq!(
        parse_reply(&Command::CurrentSetpoint(Output::One), "I1 0.500\r"),
        Ok(Reply::Setpoint(0.5))
    );
    assert_eq!(
        parse_reply(&Command::VoltageOutput(Output::One), "12.00V\r\n"),
        Ok(Reply::Measured(12.0))
    );
    assert_eq!(
        parse_reply(&Command::VoltageOutput(Output::One), "12.000V"),
        Ok(Reply::Measured(12.0))
    );
    assert_eq!(
        parse_reply(&Command::CurrentOutput(Output::Two), "0.512A"),
        Ok(Reply::Measured(0.512))
    );
    assert_eq!(
        parse_reply(&Command::OutputState(Output::One), "1"),
        Ok(Reply::OutputOn(true))
    );
    assert_eq!(
        parse_reply(&Command::LimitStatus(Output::One), "2"),
        Ok(Reply::Register(2))
    );
    let id = parse_reply(
        &Command::Identify,
        "THURLBY THANDAR, CPX400DP,  354966, 1.01 - 3.00",
    )
    .expect("valid");
    match id {
        Reply::Identity(i) => {
            assert_eq!(i.model, "CPX400DP");
            assert!(i.is_supported());
        }
        other => panic!("{other:?}"),
    }
    match parse_reply(&Command::Identify, "AIM-TTI, PL303QMD-P, 1, 1").expect("valid") {
        Reply::Identity(i) => assert!(!i.is_supported(), "another family"),
        other => panic!("{other:?}"),
    }
    assert!(parse_reply(&Command::CurrentOutput(Output::One), "nanA").is_err());
    assert!(matches!(
        parse_reply(&Command::ResetTrips, "1"),
        Err(ParseError::NoReplyExpected(_))
    ));
}

fn ask(dev: &mut CpxDevice, line: &str) -> Vec<String> {
    dev.handle_line(line.as_bytes())
}

#[test]
fn the_device_answers_what_the_clients_send() {
    let mut d = CpxDevice::new();
    assert!(ask(&mut d, "*IDN?")[0].contains("CPX200DP"));
    // Settings get no reply; a trailing CR (PyMeasure) and the verify form are fine.
    assert!(ask(&mut d, "V1 12.5").is_empty());
    assert!(ask(&mut d, "V1V 12\r").is_empty());
    assert!(ask(&mut d, "I1 0.5").is_empty());
    assert_eq!(ask(&mut d, "V1?"), ["V1 12.00"]);
    assert_eq!(ask(&mut d, "i1?"), ["I1 0.500"], "case-insensitive");
    // Compound line.
    assert!(ask(&mut d, "V2 3;I2 1;OP2 1").is_empty());
    d.set_load(2, 20.0);
    assert_eq!(
        ask(&mut d, "V2O?;I2O?"),
        ["3.00V", "0.150A"],
        "CV into 20 Ω"
    );
    // CC into 20 Ω: 12 V would need 0.6 A, the limit is 0.5 A.
    d.set_load(1, 20.0);
    ask(&mut d, "OP1 1");
    assert_eq!(ask(&mut d, "V1O?;I1O?"), ["10.00V", "0.500A"]);
    assert_eq!(ask(&mut d, "LSR1?"), [lsr::CC.to_string()]);
    assert_eq!(ask(&mut d, "LSR1?"), ["0"], "read clears");
    // A malformed command: no reply, ESR bit 5; the next query still works.
    assert!(ask(&mut d, "BOGUS").is_empty());
    assert_eq!(
        ask(&mut d, "*ESR?")[0].parse::<u8>().expect("number") & ESR_COMMAND_ERROR,
        ESR_COMMAND_ERROR
    );
    // Out of range: rejected, old setpoint kept, EER 100.
    assert!(ask(&mut d, "V1 99").is_empty());
    assert_eq!(ask(&mut d, "V1?"), ["V1 12.00"]);
    assert_eq!(ask(&mut d, "EER?"), ["100"]);
    // OPALL and the off state.
    ask(&mut d, "OPALL 0");
    assert_eq!(ask(&mut d, "OP1?;OP2?;I1O?"), ["0", "0", "0.000A"]);
}

#[test]
fn over_current_trips_the_output_off() {
    let mut d = CpxDevice::new();
    d.set_load(1, 1.0);
    ask(&mut d, "V1 5;I1 3;OCP1 2;OP1 1");
    assert_eq!(ask(&mut d, "OP1?"), ["0"]);
    assert_eq!(
        ask(&mut d, "LSR1?")[0].parse::<u8>().expect("number") & lsr::OCP,
        lsr::OCP
    );
    // A tripped output stays off until TRIPRST.
    ask(&mut d, "OCP1 5;OP1 1");
    assert_eq!(ask(&mut d, "OP1?"), ["0"]);
    ask(&mut d, "TRIPRST;OP1 1");
    assert_eq!(ask(&mut d, "OP1?"), ["1"]);
    // Fault injection does the same.
    d.trip(1);
    assert_eq!(ask(&mut d, "OP1?;I1O?"), ["0", "0.000A"]);
}

#[test]
fn the_power_envelope_limits_the_output() {
    let mut d = CpxDevice::new();
    d.set_load(1, 10.0);
    ask(&mut d, "V1 60;I1 10;OP1 1");
    let v: f64 = ask(&mut d, "V1O?")[0]
        .trim_end_matches('V')
        .parse()
        .expect("number");
    let i: f64 = ask(&mut d, "I1O?")[0]
        .trim_end_matches('A')
        .parse()
        .expect("number");
    assert!(v * i <= 180.5, "{v} V × {i} A");
    assert_eq!(
        ask(&mut d, "LSR1?")[0].parse::<u8>().expect("number") & lsr::UNREGULATED,
        lsr::UNREGULATED
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Any bytes: the device answers or stays silent, never panics, and its
    /// outputs stay inside the envelope.
    #[test]
    fn the_device_never_panics(lines in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..40), 0..20), load in 0.0f64..100.0) {
        let mut d = CpxDevice::new();
        d.set_load(1, load);
        for l in &lines {
            let _ = d.handle_line(l);
        }
        let (v, i) = d.outputs[0].measured();
        prop_assert!(v.is_finite() && i.is_finite() && v * i <= 180.0 + 1e-6);
    }

    /// Reply parsers never panic on arbitrary text.
    #[test]
    fn reply_parsers_never_panic(text in ".{0,40}") {
        for c in [Command::Identify, Command::VoltageSetpoint(Output::One), Command::CurrentOutput(Output::Two), Command::OutputState(Output::One), Command::LimitStatus(Output::Two)] {
            let _ = parse_reply(&c, &text);
        }
    }
}
