//! The joint-axis calibration on the emulated bench: the virtual rig mounted
//! at arbitrary orientations in the tracker's volume, swept open loop through
//! the real drivers over ptys; the fitted axis against the true one, and the
//! control loop then measuring the true angle with it.

use smartjoint::hw::aurora::geometry::{angle_between, quat_about, Quat, Vec3};
use smartjoint::hw::aurora::AuroraTracker;
use smartjoint::hw::bench::{self, EmtJoint, SweepConfig};
use smartjoint::hw::cpx::CpxSupply;
use smartjoint::hw::pty::lock;
use smartjoint::model::PlantParams;
use smartjoint::virtual_rig::{VirtualRig, BASE_HANDLE, FREEZE_TAG, TIP_HANDLE};
use std::sync::atomic::AtomicUsize;
use std::time::Duration;

fn open(path: &str) -> serialport::TTYPort {
    serialport::new(path, 9600)
        .timeout(Duration::from_millis(20))
        .open_native()
        .expect("pty opens")
}

fn unit(v: Vec3) -> Vec3 {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / n)
}

/// The thesis sweep at 200× on `world`, through both drivers; the tracker is handed back.
fn sweep(world: &mut VirtualRig) -> (bench::SweepReport, AuroraTracker<serialport::TTYPort>) {
    let timeout = Duration::from_millis(500);
    let mut psu = CpxSupply::connect(open(world.psus[0].path()), 12.0, timeout).expect("supply");
    let mut tracker =
        AuroraTracker::connect(open(world.tracker.path()), true, timeout).expect("tracker");
    let config = SweepConfig::thesis().with_speed(200.0);
    let report = bench::sweep_axis(
        &mut psu,
        &mut tracker,
        (BASE_HANDLE, TIP_HANDLE),
        config,
        &AtomicUsize::new(0),
        |_| world.advance(config.period_s).map_err(|e| e.to_string()),
    );
    (report, tracker)
}

#[test]
fn the_sweep_finds_the_axis_of_a_joint_mounted_at_any_orientation() {
    let mountings: [(&str, Quat); 3] = [
        ("as the tracker", [1.0, 0.0, 0.0, 0.0]),
        (
            "tilted 37° about (1, 2, 3)",
            quat_about(unit([1.0, 2.0, 3.0]), 37f64.to_radians()),
        ),
        (
            "upside down and turned",
            quat_about(unit([-0.3, 0.9, 0.2]), 160f64.to_radians()),
        ),
    ];
    for (name, mounting) in mountings {
        let plant = PlantParams::thesis_joint();
        let mut world = VirtualRig::mounted(plant, FREEZE_TAG, mounting).expect("emulators");
        let (report, tracker) = sweep(&mut world);
        assert!(
            report.outputs_confirmed_off,
            "{name}: {:?}",
            report.shutdown_error
        );
        {
            let d = lock(world.psus[0].device());
            assert!(
                !d.outputs[0].on && !d.outputs[1].on,
                "{name}: an output left on"
            );
        }
        let fit = report.result.expect("an axis");
        let err = angle_between(fit.axis, world.joint_axis()).to_degrees();
        println!(
            "{name}: fit error {err:.2e}°, plane residual {:.2e}°, max bend {:.1}°, {} samples",
            fit.plane_rms_deg, fit.max_bend_deg, fit.samples
        );
        assert!(err < 0.01, "{name}: axis off by {err}°");
        assert!(fit.max_bend_deg > 30.0, "{name}: {}", fit.max_bend_deg);
        assert!(
            fit.zero_rad.abs() < 1e-6,
            "{name}: straight offset {}",
            fit.zero_rad
        );
        // The loop's sensor with the fitted axis reads the rig's true angle.
        world.rigs[0].step(1.0, 0.0, 2.0).expect("bends");
        world.advance(0.05).expect("publishes");
        let mut sensor =
            EmtJoint::new(tracker, BASE_HANDLE, TIP_HANDLE, fit.axis).with_zero_rad(fit.zero_rad);
        let measured = sensor.read_angle().expect("a frame").expect("both coils");
        let truth = world.rigs[0].angle_rad();
        assert!(
            (measured - truth).abs() < 1e-4,
            "{name}: read {measured} rad, true {truth} rad"
        );
    }
}

/// Swapped wires (output 1 on SMA_R, output 2 on SMA_B) are refused by the
/// sweep, naming the cause, instead of giving an axis whose sign makes the
/// controller heat the wrong wire; both outputs end off.
#[test]
fn the_sweep_refuses_swapped_wires() {
    let plant = PlantParams::thesis_joint();
    let mut world = VirtualRig::new(plant, FREEZE_TAG)
        .expect("emulators")
        .with_swapped_wires();
    let (report, _) = sweep(&mut world);
    assert!(report.outputs_confirmed_off);
    let e = report.result.expect_err("refused").to_string();
    assert!(e.contains("the wires are swapped"), "{e}");
    assert!(!world.any_output_on());
}
