//! Command lines into the Aurora's command parser and its device model (tracking on).
#![no_main]

use libfuzzer_sys::fuzz_target;
use smartjoint_hw::aurora::parse_command;
use smartjoint_hw::aurora::device::AuroraDevice;

fuzz_target!(|data: &[u8]| {
    let _ = parse_command(data);
    if let Ok(mut tracker) = AuroraDevice::new(2, "AURORA Rev 015") {
        tracker.handle_line(b"TSTART:5423");
        // Several lines in one input: a sequence of commands on one device.
        for line in data.split(|&b| b == b'\r') {
            let _ = tracker.handle_line(line);
        }
    }
});
