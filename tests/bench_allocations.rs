//! The bench loop allocates nothing per period once running: a counting
//! allocator over a run of the real loop against the emulated bench (the
//! supply and tracker emulators on pseudo-terminals, the rig's physics).
//! Only the control thread's allocations between periods are counted; the
//! emulators' threads and the rig's own step (in the after-period hook) are not.

use smartjoint::virtual_rig::{VirtualRig, JOINT_AXIS};
use smartjoint_core::{ControllerParams, JointConfig, JointController};
use smartjoint_core::{Profile, ReferenceGenerator};
use smartjoint_hw::aurora::AuroraTracker;
use smartjoint_hw::bench::{self, EmtJoint, Ending, LoopConfig};
use smartjoint_hw::cpx::CpxSupply;
use smartjoint_model::PlantParams;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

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

fn open(path: &str) -> serialport::TTYPort {
    serialport::new(path, 9600)
        .timeout(Duration::from_millis(20))
        .open_native()
        .expect("pty opens")
}

#[test]
fn the_bench_loop_allocates_nothing_per_period() {
    let plant = PlantParams::thesis_joint();
    let mut world = VirtualRig::new(plant, "AURORA Rev 015").expect("emulators start");
    let timeout = Duration::from_millis(500);
    let mut psu = CpxSupply::connect(open(world.psus[0].path()), 12.0, timeout).expect("supply");
    let tracker =
        AuroraTracker::connect(open(world.tracker.path()), true, timeout).expect("tracker");
    let mut sensor = EmtJoint::new(tracker, 0x0A, 0x0B, JOINT_AXIS);
    let cfg =
        JointConfig::try_new(plant.wire, ControllerParams::for_wire(&plant.wire)).expect("valid");
    let mut controller = JointController::new(cfg);
    let mut reference = ReferenceGenerator::new(
        Profile::step(0.0, 20f64.to_radians(), 0.5).expect("valid"),
        0.05,
    )
    .expect("valid");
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
