//! Every injected fault on the virtual rig ends with both outputs off
//! (as the supply emulator itself reports), a clear error, and a complete log.

mod support;

use smartjoint::virtual_rig::VirtualRig;
use smartjoint_hw::bench::{self, Ending, LoopConfig, LoopReport};
use smartjoint_hw::pty::lock;
use std::sync::atomic::AtomicUsize;
use std::time::Duration;

struct Outcome {
    report: LoopReport,
    log_rows: usize,
    psu_on: [bool; 2],
    world: VirtualRig,
}

/// Runs 10 s of a 20° step at 50× and calls `inject` once at sample `at`.
fn run_with(at: usize, inject: impl FnOnce(&mut VirtualRig)) -> Outcome {
    run_at(0.05, at, inject)
}

/// [`run_with`] with the loop at `period_s` (the controller's is 50 ms).
fn run_at(period_s: f64, at: usize, inject: impl FnOnce(&mut VirtualRig)) -> Outcome {
    let support::VirtualJoint {
        mut world,
        mut psu,
        mut sensor,
        mut controller,
        mut reference,
    } = support::virtual_joint();
    let mut log = Vec::new();
    let stop = AtomicUsize::new(0);
    let mut k = 0;
    let mut inject = Some(inject);
    let report = bench::run(
        std::slice::from_mut(&mut controller),
        std::slice::from_mut(&mut reference),
        &mut psu,
        &mut sensor,
        // Lockstep at 50×: the deadline policy is tested at speed 1 in tests/bench_signals.rs.
        LoopConfig::new(period_s, 10.0)
            .with_speed(50.0)
            .with_deadline(None),
        &mut log,
        &stop,
        |_| {
            k += 1;
            if k == at {
                if let Some(f) = inject.take() {
                    f(&mut world);
                }
            }
            world.advance(0.05).map_err(|e| e.to_string())
        },
    );
    let psu_on = {
        let d = lock(world.psus[0].device());
        [d.outputs[0].on, d.outputs[1].on]
    };
    let log_rows = String::from_utf8_lossy(&log)
        .lines()
        .count()
        .saturating_sub(1);
    Outcome {
        report,
        log_rows,
        psu_on,
        world,
    }
}

fn failed(o: &Outcome) -> String {
    match &o.report.ending {
        Ending::Failed(e) => e.to_string(),
        other => panic!("expected a failure, got {other:?}"),
    }
}

#[test]
fn a_clean_run_completes_with_outputs_off() {
    let o = run_with(usize::MAX, |_| {});
    assert_eq!(o.report.ending, Ending::Completed);
    assert_eq!(o.report.samples, 200);
    assert_eq!(o.log_rows, 200);
    assert!(o.report.outputs_confirmed_off && o.psu_on == [false, false]);
}

#[test]
fn tracker_faults_stop_the_loop_with_outputs_off() {
    for (name, inject, expect) in [
        (
            "drop",
            Box::new(|w: &mut VirtualRig| lock(w.tracker.device()).faults.drop_replies = 1)
                as Box<dyn FnOnce(&mut VirtualRig)>,
            "timed out",
        ),
        (
            "crc",
            Box::new(|w: &mut VirtualRig| lock(w.tracker.device()).faults.corrupt_crc = 1),
            "CRC",
        ),
        (
            // Half a frame: a corrupt reply, not a silent device.
            "truncated",
            Box::new(|w: &mut VirtualRig| lock(w.tracker.device()).faults.truncate_replies = 1),
            "corrupt or incomplete reply",
        ),
        (
            "disconnect",
            Box::new(|w: &mut VirtualRig| w.tracker.disconnect()),
            "tracker",
        ),
    ] {
        let o = run_with(30, inject);
        let e = failed(&o);
        assert!(e.contains(expect), "{name}: {e}");
        assert!(o.report.outputs_confirmed_off, "{name}");
        assert_eq!(
            o.psu_on,
            [false, false],
            "{name}: the supply itself says off"
        );
        assert_eq!(o.log_rows, o.report.samples, "{name}: every sample logged");
        assert_eq!(o.report.samples, 30, "{name}: stopped at the faulty sample");
    }
}

#[test]
fn supply_faults_stop_the_loop() {
    // Delay past the driver's timeout (1.2 s per reply, 500 ms timeout): the
    // switch-off is sent, and the shutdown waits out the stale replies for its
    // readback; the supply itself ends up off either way.
    let o = run_with(30, |w| {
        w.psus[0].set_reply_delay(Duration::from_millis(1200))
    });
    assert!(failed(&o).contains("supply"), "{}", failed(&o));
    std::thread::sleep(Duration::from_millis(10_000));
    let off_later = {
        let d = lock(o.world.psus[0].device());
        [d.outputs[0].on, d.outputs[1].on]
    };
    println!(
        "delay: {:?}, confirmed off: {}, supply now: {:?}",
        o.report.ending, o.report.outputs_confirmed_off, off_later
    );
    assert_eq!(off_later, [false, false]);
    // A trip while SMA_B carries current.
    // (The step comes at sample 10; at 12 SMA_B is heating.)
    let o = run_with(12, |w| lock(w.psus[0].device()).trip(1));
    let e = failed(&o);
    // A trip and an output with nothing connected read back alike: both named.
    assert!(
        e.contains("tripped") && e.contains("nothing connected"),
        "{e}"
    );
    assert!(o.report.outputs_confirmed_off && o.psu_on == [false, false]);
    assert_eq!(o.log_rows, o.report.samples);
}

#[test]
fn a_missing_sensor_holds_outputs_off_then_faults() {
    let o = run_with(40, |w| lock(w.tracker.device()).sensors[1].missing = true);
    let e = failed(&o);
    assert!(e.contains("sensor-timeout"), "{e}");
    // Off from the first missing sample; the fault after more than 5 in a row.
    assert_eq!(o.report.samples, 40 + 6);
    assert!(o.report.outputs_confirmed_off && o.psu_on == [false, false]);
}

#[test]
fn a_vanished_supply_is_reported_loudly() {
    let o = run_with(30, |w| w.psus[0].disconnect());
    assert!(failed(&o).contains("supply"));
    assert!(
        !o.report.outputs_confirmed_off,
        "nothing can confirm an unplugged supply off"
    );
    assert!(o.report.shutdown_error.is_some());
}

/// Swapped wires: the controller heats output 1 for SMA_B, which now drives
/// SMA_R against the stop, and the joint never moves its way: the direction
/// check ends the run with outputs off, naming the likely causes.
#[test]
fn swapped_wires_are_a_fault_with_outputs_off() {
    let o = run_with(1, VirtualRig::swap_wires);
    let e = failed(&o);
    assert!(e.contains("swapped SMA_B and SMA_R wires"), "{e}");
    assert!(o.report.outputs_confirmed_off);
    assert_eq!(o.psu_on, [false, false]);
    // 20° step at 0.5 s: the fault within 5 s of heating at full current.
    assert!(o.report.samples <= 100, "{} samples", o.report.samples);
    println!(
        "swapped wires: fault after {} samples: {e}",
        o.report.samples
    );
}

/// A loop whose period is not the controller's sample period is refused
/// before any current (the controller's Φ, Γ and thermal decay are for its own τ).
#[test]
fn a_loop_at_another_period_than_the_controllers_is_refused() {
    let o = run_at(0.1, usize::MAX, |_| {});
    let e = failed(&o);
    assert!(
        e.contains("period_s = 0.1 s is not the controllers' sample period (0.05 s)"),
        "{e}"
    );
    assert_eq!(o.report.samples, 0);
    assert!(o.report.outputs_confirmed_off && o.psu_on == [false, false]);
}
