//! Replies into the host side of the Aurora protocol: text, TX, BX, PHSR.
#![no_main]

use libfuzzer_sys::fuzz_target;
use smartjoint_hw::aurora::{parse_bx, parse_phsr, parse_text_reply, parse_tx};

fuzz_target!(|data: &[u8]| {
    let _ = parse_text_reply(data);
    let _ = parse_bx(data);
    let text = String::from_utf8_lossy(data);
    let _ = parse_tx(&text);
    let _ = parse_phsr(&text);
});
