//! Processor-in-the-loop firmware (issue 32): `JointController<f32>` with the
//! shipped defaults (preview, estimators, arbiter, every safeguard) on an
//! emulated Cortex-M4F (qemu `mps2-an386`), the plant simulated on the host
//! (`smartjoint pil`), one framed exchange per sample over UART0.
//!
//! Frames, little-endian, each ending in a CRC-16/CCITT-FALSE of everything
//! after the start byte; `seq` counts the host's frames from 0:
//! - host → chip, start 0xA5: `1` INIT (seq, flags: bit 0 interlock, bit 1
//!   preview; window length u16; that many f32, the reference ahead of
//!   sample 0), `2` SAMPLE (seq, flags: bit 0 angle present, bit 1 power
//!   present; angle, the two powers of the last currents (W), r_k and the
//!   value entering the window r_{k+W}, all f32), `3` END (seq);
//! - chip → host, start 0x5A: `0x81` ready, `0x82` output (seq, the two
//!   currents f32, mode u8, SysTick ticks of the step u32), `0x83` stats
//!   (seq, worst ticks u32, stack bytes u32, samples u32, the SysTick ticks
//!   of 200,000 calibration instructions u32), `0xEE` error
//!   (seq, code u8: 1 CRC, 2 sequence, 3 frame type, 4 length).
//!
//! A corrupt, lost (a sequence number skipped) or unknown frame: both
//! currents are 0 from then on, the error frame is sent and the chip stops.
#![no_std]
#![no_main]

use core::ptr::{read_volatile, write_volatile};
use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use panic_halt as _;
use smartjoint_core::{
    arbiter::Wire, ControllerParams, JointConfig, JointController, Mode, WireParams,
};

/// The CMSDK APB UART0 of the MPS2 boards.
const UART0: usize = 0x4000_4000;
const DATA: usize = UART0;
const STATE: usize = UART0 + 0x04;
const CTRL: usize = UART0 + 0x08;
const BAUDDIV: usize = UART0 + 0x10;
/// The most reference samples a window may hold (the core's preview limit).
const MAX_WINDOW: usize = 400;
/// The pattern the stack is painted with before the run.
const PAINT: u32 = 0x5A5A_A5A5;

fn uart_init() {
    // SAFETY: the UART's registers, this program being their only user.
    unsafe {
        write_volatile(BAUDDIV as *mut u32, 16);
        write_volatile(CTRL as *mut u32, 0b11);
    }
}

fn put(byte: u8) {
    // SAFETY: as in `uart_init`.
    unsafe {
        while read_volatile(STATE as *const u32) & 1 != 0 {}
        write_volatile(DATA as *mut u32, u32::from(byte));
    }
}

fn get() -> u8 {
    // SAFETY: as in `uart_init`.
    unsafe {
        while read_volatile(STATE as *const u32) & 2 == 0 {}
        read_volatile(DATA as *const u32) as u8
    }
}

fn crc16(bytes: &[u8]) -> u16 {
    let mut crc = 0xFFFFu16;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// A frame being written: start byte, body, CRC.
struct Out {
    buf: [u8; 32],
    len: usize,
}

impl Out {
    fn new(kind: u8, seq: u16) -> Self {
        let mut o = Self {
            buf: [0; 32],
            len: 0,
        };
        o.push(&[kind]);
        o.push(&seq.to_le_bytes());
        o
    }
    fn push(&mut self, bytes: &[u8]) {
        self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }
    fn send(self) {
        put(0x5A);
        let body = &self.buf[..self.len];
        for &b in body {
            put(b);
        }
        for b in crc16(body).to_le_bytes() {
            put(b);
        }
    }
}

/// Reads `n` body bytes into `buf` after `head` (already read), then the CRC;
/// whether the CRC holds.
fn read_body(head: &[u8], buf: &mut [u8], n: usize) -> bool {
    buf[..head.len()].copy_from_slice(head);
    for b in &mut buf[head.len()..head.len() + n] {
        *b = get();
    }
    let crc = u16::from_le_bytes([get(), get()]);
    crc16(&buf[..head.len() + n]) == crc
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn mode_code(mode: Mode) -> u8 {
    match mode {
        Mode::Idle => 0,
        Mode::Bending => 1,
        Mode::Resetting => 2,
        Mode::Waiting(Wire::Bending) => 3,
        Mode::Waiting(Wire::Resetting) => 4,
        Mode::Preheating(Wire::Bending) => 5,
        Mode::Preheating(Wire::Resetting) => 6,
        Mode::MissingSample => 7,
        Mode::Fault(_) => 8,
        _ => 255,
    }
}

/// Ends the run: outputs off (this program's currents are only ever sent in
/// frames, so "off" is the error frame the host acts on), then halts.
fn fail(seq: u16, code: u8) -> ! {
    let mut o = Out::new(0xEE, seq);
    o.push(&[code]);
    o.send();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

extern "C" {
    static mut __sheap: u32;
}

/// Paints the stack below the current stack pointer (less a margin for this
/// function) down to the end of the static data.
fn paint_stack() {
    let sp = cortex_m::register::msp::read() as usize - 64;
    // SAFETY: the words between the heap start (end of .bss) and the stack
    // pointer are unused: no heap, and the stack grows down from above.
    unsafe {
        let mut p = core::ptr::addr_of_mut!(__sheap) as usize;
        while p < sp {
            write_volatile(p as *mut u32, PAINT);
            p += 4;
        }
    }
}

/// The deepest the stack went, bytes: from its top down to the lowest word
/// no longer holding the paint.
fn stack_used(top: usize) -> u32 {
    // SAFETY: reads the painted words only.
    unsafe {
        let mut p = core::ptr::addr_of_mut!(__sheap) as usize;
        while p < top && read_volatile(p as *const u32) == PAINT {
            p += 4;
        }
        (top - p) as u32
    }
}

#[entry]
fn main() -> ! {
    let top = cortex_m::register::msp::read() as usize;
    paint_stack();
    uart_init();
    let Some(mut syst) = cortex_m::Peripherals::take().map(|p| p.SYST) else {
        fail(0, 5);
    };
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
    let calibration = calibrate();
    run(&mut syst, top, calibration)
}

/// Instructions of the calibration loop: `subs` and `bne`, 2 per pass.
const CALIBRATION_INSTRUCTIONS: u32 = 2 * 100_000;

/// SysTick ticks of a loop of [`CALIBRATION_INSTRUCTIONS`]: under qemu's
/// `-icount` the ticks follow the instructions executed, and this gives
/// the host the ratio.
fn calibrate() -> u32 {
    let t0 = SYST::get_current();
    // SAFETY: a register-only countdown loop.
    unsafe {
        core::arch::asm!("2:", "subs {0}, {0}, #1", "bne 2b", inout(reg) CALIBRATION_INSTRUCTIONS / 2 => _);
    }
    let t1 = SYST::get_current();
    t0.wrapping_sub(t1) & 0x00FF_FFFF
}

/// The frame buffer and the reference window: statics, so that the stack's
/// high-water mark is the step's and the loop's, not these 3.2 kB.
static mut BUF: [u8; 8 + 4 * MAX_WINDOW] = [0; 8 + 4 * MAX_WINDOW];
static mut AHEAD: [f32; MAX_WINDOW] = [0.0; MAX_WINDOW];

fn run(syst: &mut SYST, top: usize, calibration: u32) -> ! {
    let mut head = [0u8; 4];
    // SAFETY: the only references to the two statics, taken once, in the
    // only thread (no interrupt handler touches them).
    let (buf, ahead) = unsafe {
        (
            &mut *core::ptr::addr_of_mut!(BUF),
            &mut *core::ptr::addr_of_mut!(AHEAD),
        )
    };
    // INIT.
    while get() != 0xA5 {}
    head[0] = get();
    head[1] = get();
    head[2] = get();
    head[3] = get();
    if head[0] != 1 || u16::from_le_bytes([head[1], head[2]]) != 0 {
        fail(0, 3);
    }
    let flags = head[3];
    let len_bytes = [get(), get()];
    let window = usize::from(u16::from_le_bytes(len_bytes));
    if window == 0 || window > MAX_WINDOW {
        fail(0, 4);
    }
    let mut init_head = [0u8; 6];
    init_head[..4].copy_from_slice(&head);
    init_head[4..].copy_from_slice(&len_bytes);
    if !read_body(&init_head, buf, 4 * window) {
        fail(0, 1);
    }
    for (i, slot) in ahead.iter_mut().take(window).enumerate() {
        *slot = f32_at(buf, 6 + 4 * i);
    }
    let wire = WireParams::<f32>::thesis_table1();
    let defaults = ControllerParams::for_wire(&wire);
    let params = ControllerParams {
        interlock_threshold_c: defaults.interlock_threshold_c.filter(|_| flags & 1 != 0),
        preview: defaults.preview.filter(|_| flags & 2 != 0),
        ..defaults
    };
    let Ok(cfg) = JointConfig::try_new(wire, params) else {
        fail(0, 6);
    };
    let mut ctl = JointController::new(cfg);
    Out::new(0x81, 0).send();
    let (mut worst, mut samples, mut expected) = (0u32, 0u32, 1u16);
    loop {
        while get() != 0xA5 {}
        head[0] = get();
        head[1] = get();
        head[2] = get();
        let seq = u16::from_le_bytes([head[1], head[2]]);
        match head[0] {
            2 => {
                head[3] = get();
                if !read_body(&head, buf, 20) {
                    fail(seq, 1);
                }
                if seq != expected {
                    fail(seq, 2);
                }
                let flags = buf[3];
                let angle = (flags & 1 != 0).then(|| f32_at(buf, 4));
                if samples > 0 && flags & 2 != 0 {
                    ctl.record_power(Some(f32_at(buf, 8)), Some(f32_at(buf, 12)));
                }
                let now = f32_at(buf, 16);
                if samples > 0 {
                    ahead.copy_within(1..window, 0);
                    ahead[window - 1] = f32_at(buf, 20);
                }
                let t0 = SYST::get_current();
                let out = ctl.step_preview(now, &ahead[..window], angle);
                let t1 = SYST::get_current();
                // SysTick counts down; the step is far shorter than its 2^24 period.
                let ticks = t0.wrapping_sub(t1) & 0x00FF_FFFF;
                worst = worst.max(ticks);
                samples += 1;
                let mut o = Out::new(0x82, seq);
                o.push(&out.current_b_a.to_le_bytes());
                o.push(&out.current_r_a.to_le_bytes());
                o.push(&[mode_code(out.mode)]);
                o.push(&ticks.to_le_bytes());
                o.send();
                expected = expected.wrapping_add(1);
            }
            3 => {
                if !read_body(&head[..3], buf, 0) {
                    fail(seq, 1);
                }
                let mut o = Out::new(0x83, seq);
                o.push(&worst.to_le_bytes());
                o.push(&stack_used(top).to_le_bytes());
                o.push(&samples.to_le_bytes());
                o.push(&calibration.to_le_bytes());
                o.send();
                let _ = syst;
                debug::exit(debug::EXIT_SUCCESS);
                loop {
                    cortex_m::asm::wfi();
                }
            }
            _ => fail(seq, 3),
        }
    }
}
