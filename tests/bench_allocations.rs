//! The bench loop allocates nothing per period once running: a counting
//! allocator over a run of the real loop against the emulated bench (the
//! supply and tracker emulators on pseudo-terminals, the rig's physics).
//! Only the control thread's allocations between periods are counted; the
//! emulators' threads and the rig's own step (in the after-period hook) are not.

mod support;

use smartjoint_hw::bench::{self, Ending, LoopConfig};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // `const`: reading it never allocates (no lazy initialisation).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is passed to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_bench_loop_allocates_nothing_per_period() {
    let support::VirtualJoint {
        mut world,
        mut psu,
        mut sensor,
        mut controller,
        mut reference,
    } = support::virtual_joint();
    // A log that never grows past its capacity: its rows are not the loop's allocations.
    let mut log = Vec::with_capacity(4 << 20);
    let stop = AtomicUsize::new(0);
    // Allocations counted over each period (from the end of one hook call to the next).
    let mut per_period = Vec::with_capacity(1000);
    let mut last = 0;
    let report = bench::run(
        std::slice::from_mut(&mut controller),
        std::slice::from_mut(&mut reference),
        &mut psu,
        &mut sensor,
        LoopConfig::new(0.05, 8.0)
            .with_speed(50.0)
            .with_deadline(None),
        &mut log,
        &stop,
        |_| {
            COUNTING.with(|c| c.set(false));
            let now = ALLOCATIONS.load(Ordering::Relaxed);
            per_period.push(now - last);
            let r = world.advance(0.05).map_err(|e| e.to_string());
            last = ALLOCATIONS.load(Ordering::Relaxed);
            COUNTING.with(|c| c.set(true));
            r
        },
    );
    COUNTING.with(|c| c.set(false));
    assert_eq!(report.ending, Ending::Completed, "{:?}", report.ending);
    assert!(per_period.len() >= 150, "{} periods", per_period.len());
    // Counting starts at the end of the first period (the set-up and the
    // first period size every buffer); from then on, none.
    let total: usize = per_period.iter().sum();
    assert_eq!(
        total,
        0,
        "allocations per period after the first: {:?}",
        &per_period[..per_period.len().min(20)]
    );
}
