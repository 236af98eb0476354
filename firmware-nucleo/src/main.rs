//! A firmware template for an STM32 Nucleo-F401RE: the joint controller on
//! a real HAL (stm32f4xx-hal), why this board: a common, cheap Cortex-M4F
//! (the FPU the f32 controller wants) whose HAL implements embedded-hal 1.0.
//!
//! Wiring: SMA_B's MOSFET gate on PA6 (TIM3 CH1), SMA_R's on PA7 (TIM3 CH2),
//! each gate with a pull-down resistor so that a reset (the watchdog's
//! included) leaves both wires off; the encoder on PA0/PA1 (TIM2 in
//! quadrature mode). Each 50 ms TIM5's interrupt runs one period of
//! [`joint_loop::JointLoop`] and feeds the independent watchdog (200 ms): a
//! stuck loop resets the chip with the gates pulled low. The panic and
//! HardFault handlers drive both gate pins low before halting.
#![no_std]
#![no_main]

mod joint_loop;

use core::cell::RefCell;
use cortex_m::interrupt::Mutex;
use cortex_m_rt::{entry, exception, ExceptionFrame};
use defmt_rtt as _;
use joint_loop::{AngleSource, Drive, JointLoop};
use smartjoint_core::{
    JointConfig, JointController, Profile, ReferenceGenerator, MAX_PREVIEW_SAMPLES,
};
use stm32f4xx_hal::{
    pac::{self, interrupt, Interrupt, TIM2, TIM3, TIM5},
    prelude::*,
    qei::Qei,
    timer::{CounterUs, Event, PwmChannel},
    watchdog::IndependentWatchdog,
};

/// Encoder counts per revolution (quadrature, 4× a 600-line encoder: 0.6°).
const COUNTS_PER_REV: f32 = 2400.0;

struct Encoder(Qei<TIM2>);

impl AngleSource for Encoder {
    fn angle_rad(&mut self) -> Option<f32> {
        // The counter wraps at 2^32; the joint moves far less than that.
        let counts = self.0.count() as i32;
        Some(counts as f32 * core::f32::consts::TAU / COUNTS_PER_REV)
    }
}

type Loop = JointLoop<PwmChannel<TIM3, 0>, PwmChannel<TIM3, 1>, Encoder>;

struct Control {
    joint: Loop,
    reference: ReferenceGenerator<f32>,
    ahead: [f32; MAX_PREVIEW_SAMPLES as usize],
    window: usize,
    timer: CounterUs<TIM5>,
    watchdog: IndependentWatchdog,
}

static CONTROL: Mutex<RefCell<Option<Control>>> = Mutex::new(RefCell::new(None));

/// Both gate pins low, whatever the timers are doing: the last word of the
/// panic and HardFault handlers.
fn outputs_off() {
    // SAFETY: GPIOA's mode and set/reset registers, written once on the way
    // to a halt; PA6 and PA7 become push-pull outputs driven low.
    unsafe {
        let gpioa = &*pac::GPIOA::ptr();
        gpioa
            .bsrr()
            .write(|w| w.bits((1 << (6 + 16)) | (1 << (7 + 16))));
        gpioa
            .moder()
            .modify(|r, w| w.bits((r.bits() & !(0b1111 << 12)) | (0b0101 << 12)));
    }
}

#[entry]
fn main() -> ! {
    let Some(dp) = pac::Peripherals::take() else {
        outputs_off();
        loop {
            cortex_m::asm::wfi();
        }
    };
    let rcc = dp.RCC.constrain();
    let clocks = rcc.cfgr.sysclk(84.MHz()).freeze();
    let gpioa = dp.GPIOA.split();
    let (_, (ch1, ch2, ..)) = dp.TIM3.pwm_hz(1.kHz(), &clocks);
    let mut sma_b = ch1.with(gpioa.pa6);
    let mut sma_r = ch2.with(gpioa.pa7);
    sma_b.enable();
    sma_r.enable();
    let encoder = Encoder(Qei::new(dp.TIM2, (gpioa.pa0, gpioa.pa1)));
    let Ok(cfg) = JointConfig::<f32>::thesis_default() else {
        defmt::error!("invalid controller preset: outputs off");
        outputs_off();
        loop {
            cortex_m::asm::wfi();
        }
    };
    let window = cfg
        .params()
        .preview
        .map_or(1, |p| p.window_samples as usize);
    let period_s = cfg.sample_period_s();
    let drive = Drive {
        supply_v: 5.0,
        resistance_ohm: cfg.wire().resistance_ohm,
    };
    let joint = JointLoop::new(JointController::new(cfg), sma_b, sma_r, encoder, drive);
    // The template's reference: thesis Fig. 19's sine, 20° ± 20° at 0.04 Hz.
    let deg = core::f32::consts::PI / 180.0;
    let Ok(reference) = Profile::sine(20.0 * deg, 20.0 * deg, 0.04, -core::f32::consts::FRAC_PI_2)
        .and_then(|p| ReferenceGenerator::new(p, period_s))
    else {
        outputs_off();
        loop {
            cortex_m::asm::wfi();
        }
    };
    let mut watchdog = IndependentWatchdog::new(dp.IWDG);
    watchdog.start(200.millis());
    let mut timer = dp.TIM5.counter_us(&clocks);
    if timer.start(50.millis()).is_err() {
        outputs_off();
    }
    timer.listen(Event::Update);
    cortex_m::interrupt::free(|cs| {
        CONTROL.borrow(cs).replace(Some(Control {
            joint,
            reference,
            ahead: [0.0; MAX_PREVIEW_SAMPLES as usize],
            window,
            timer,
            watchdog,
        }))
    });
    defmt::info!(
        "smartjoint: controller running, {} samples of preview",
        window
    );
    // SAFETY: the handler only touches CONTROL, inside a critical section.
    unsafe { cortex_m::peripheral::NVIC::unmask(Interrupt::TIM5) };
    loop {
        cortex_m::asm::wfi();
    }
}

#[interrupt]
fn TIM5() {
    cortex_m::interrupt::free(|cs| {
        let mut slot = CONTROL.borrow(cs).borrow_mut();
        let Some(c) = slot.as_mut() else { return };
        c.timer.clear_all_flags();
        let window = c.window;
        let now = c.reference.preview(&mut c.ahead[..window]);
        c.reference.advance();
        match c.joint.period(now, &c.ahead[..window]) {
            Ok(out) => {
                if let smartjoint_core::Mode::Fault(reason) = out.mode {
                    defmt::warn!("fault {}: outputs off", reason);
                }
                c.watchdog.feed();
            }
            // No feeding: the watchdog resets the chip, the gates' pull-downs hold the wires off.
            Err(()) => defmt::error!("PWM failed: outputs off"),
        }
    });
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    outputs_off();
    loop {
        cortex_m::asm::wfi();
    }
}

#[exception]
unsafe fn HardFault(_: &ExceptionFrame) -> ! {
    outputs_off();
    loop {
        cortex_m::asm::wfi();
    }
}
