//! Both drivers against a device that answers anything: the fuzzer's bytes
//! come back in small chunks, then silence. Every call must end in a value or
//! a typed error within its deadline (connect's line-clearing, half replies,
//! lying BX lengths, the guard's switch-off over a broken line).
#![no_main]

use libfuzzer_sys::fuzz_target;
use smartjoint_hw::aurora::AuroraTracker;
use smartjoint_hw::cpx::{CpxSupply, Output};
use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Result, Write};
use std::time::Duration;

struct Line(VecDeque<u8>);

impl Read for Line {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize> {
        if self.0.is_empty() {
            return Err(ErrorKind::TimedOut.into());
        }
        let n = buf.len().min(self.0.len()).min(5);
        for b in buf.iter_mut().take(n) {
            *b = self.0.pop_front().unwrap_or(0);
        }
        Ok(n)
    }
}

impl Write for Line {
    fn write(&mut self, buf: &[u8]) -> Result<usize> {
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<()> {
        Ok(())
    }
}

fuzz_target!(|data: &[u8]| {
    let line = || Line(data.iter().copied().collect());
    let timeout = Duration::from_millis(1);
    if let Ok(mut t) = AuroraTracker::connect(line(), data.first() != Some(&0), timeout) {
        let _ = t.frame();
    }
    let _ = CpxSupply::connect(line(), 12.0, timeout);
    let mut s = CpxSupply::attach(line(), timeout);
    let _ = s.measured(Output::One);
    let _ = CpxSupply::attach(line(), timeout).take_over_off();
});
