//! Zero allocations: building a `JointController` and stepping it 10,000
//! times, counted by a global allocator (this test binary only).

use smartjoint_core::{JointConfig, JointController, Profile, ReferenceGenerator};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Const-initialized, so reading it never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made on this thread while `f` runs.
fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

#[test]
fn construct_and_step_10000_times_without_allocating() {
    let mut final_angle = 0.0;
    let n = allocations(|| {
        let cfg = JointConfig::<f64>::thesis_default().expect("valid preset");
        let mut ctl = JointController::new(cfg);
        let profile = Profile::staircase(0.0, 0.1, 4, 5.0).expect("valid");
        let mut reference = ReferenceGenerator::new(profile, 0.05).expect("valid");
        let gamma = cfg.dismc().plant().gamma.x;
        let mut theta = 0.0;
        for k in 0..10_000u32 {
            let meas = if k % 97 == 0 { None } else { Some(theta) };
            let out = ctl.step(reference.next_setpoint(), meas);
            theta += gamma * out.u_applied_a2 - 0.002 * theta;
        }
        final_angle = theta;
    });
    assert_eq!(n, 0, "{n} allocations");
    assert!(
        final_angle.abs() < 0.05,
        "the loop really ran: θ = {final_angle}"
    );
    // The full sample with the preview window (a caller-owned array) and the
    // supply's power readings: no allocation either.
    let mut reached = 0.0;
    let n = allocations(|| {
        let cfg = JointConfig::<f64>::thesis_default().expect("valid preset");
        let mut ctl = JointController::new(cfg);
        let profile =
            Profile::sine(0.35, 0.35, 0.04, -core::f64::consts::FRAC_PI_2).expect("valid");
        let mut reference = ReferenceGenerator::new(profile, 0.05).expect("valid");
        let mut window = [0.0f64; smartjoint_core::MAX_PREVIEW_SAMPLES as usize];
        let gamma = cfg.dismc().plant().gamma.x;
        let mut theta = 0.0;
        for _ in 0..10_000u32 {
            let now = reference.preview(&mut window);
            reference.advance();
            let out = ctl.step_preview(now, &window, Some(theta));
            ctl.record_power(
                Some(out.current_b_a * out.current_b_a * 0.85),
                Some(out.current_r_a * out.current_r_a * 0.85),
            );
            theta += gamma * out.u_applied_a2 - 0.002 * theta;
            reached = f64::max(reached, theta);
        }
    });
    assert_eq!(n, 0, "{n} allocations with the preview");
    assert!(reached > 0.3, "the loop really ran: max θ = {reached}");
    // The counter itself works: a Vec allocates once.
    assert_eq!(
        allocations(|| drop(std::hint::black_box(Vec::<u8>::with_capacity(8)))),
        1
    );
}
