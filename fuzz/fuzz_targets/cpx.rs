//! Lines into the CPX200DP device model and replies into the host's parser.
#![no_main]

use libfuzzer_sys::fuzz_target;
use smartjoint_hw::cpx::{parse_reply, Command, Output};
use smartjoint_hw::cpx::device::CpxDevice;

fuzz_target!(|data: &[u8]| {
    let mut psu = CpxDevice::new();
    psu.set_load(1, 0.9);
    for line in data.split(|&b| b == b'\n') {
        let _ = psu.handle_line(line);
    }
    let text = String::from_utf8_lossy(data);
    for c in [
        Command::Identify,
        Command::OutputState(Output::One),
        Command::CurrentOutput(Output::Two),
        Command::VoltageSetpoint(Output::One),
        Command::LimitStatus(Output::Two),
        Command::ExecutionError,
    ] {
        let _ = parse_reply(&c, &text);
    }
});
