//! Joints in series on the bench loop: the virtual rig with one emulated
//! CPX200DP per joint and one tracker with a coil chain, through the real
//! drivers over ptys. One deadline for all joints; any fault on any joint
//! stops all of them and every output is switched off, confirmed.

use smartjoint::hw::aurora::AuroraTracker;
use smartjoint::hw::bench::{self, EmtChainReader, Ending, Failure, LoopConfig, SupplyBank};
use smartjoint::hw::cpx::CpxSupply;
use smartjoint::hw::pty::lock;
use smartjoint::model::PlantParams;
use smartjoint::virtual_rig::{VirtualRig, FREEZE_TAG};
use smartjoint_core::{
    ControllerParams, JointConfig, JointController, Profile, ReferenceGenerator,
};
use std::process::Command;
use std::sync::atomic::AtomicUsize;
use std::time::Duration;

fn open(path: &str) -> serialport::TTYPort {
    serialport::new(path, 9600)
        .timeout(Duration::from_millis(20))
        .open_native()
        .expect("pty opens")
}

mod support;

#[test]
fn a_fault_on_the_second_joint_switches_every_output_off() {
    let plant = PlantParams::thesis_joint();
    let mut world =
        VirtualRig::chain(&[plant, plant], FREEZE_TAG, [1.0, 0.0, 0.0, 0.0]).expect("emulators");
    let timeout = Duration::from_millis(500);
    let supplies = world
        .psus
        .iter()
        .map(|p| CpxSupply::connect(open(p.path()), 12.0, timeout).expect("supply"))
        .collect();
    let mut bank = SupplyBank::one_per_joint(supplies).expect("a valid map");
    let tracker =
        AuroraTracker::connect(open(world.tracker.path()), true, timeout).expect("tracker");
    let axis = world.joint_axis();
    let mut sensor =
        EmtChainReader::new(tracker, world.chain_handles(), vec![axis; 2]).expect("chain");
    let cfg =
        JointConfig::try_new(plant.wire, ControllerParams::for_wire(&plant.wire)).expect("valid");
    let mut controllers = [JointController::new(cfg), JointController::new(cfg)];
    let reference = || {
        ReferenceGenerator::new(
            Profile::step(0.0, 20f64.to_radians(), 0.2).expect("valid"),
            0.05,
        )
        .expect("valid")
    };
    let mut setpoints = [reference(), reference()];
    let mut log = Vec::new();
    let stop = AtomicUsize::new(0);
    let mut k = 0;
    let mut heating_when_tripped = [false; 2];
    let report = bench::run(
        &mut controllers,
        &mut setpoints,
        &mut bank,
        &mut sensor,
        LoopConfig::new(0.05, 10.0)
            .with_speed(50.0)
            .with_deadline(None),
        &mut log,
        &stop,
        |_| {
            k += 1;
            if k == 30 {
                for (j, p) in world.psus.iter().enumerate() {
                    heating_when_tripped[j] = lock(p.device()).outputs[0].on;
                }
                // Joint 2's SMA_B output trips (over-current protection).
                lock(world.psus[1].device()).trip(1);
            }
            world.advance(0.05).map_err(|e| e.to_string())
        },
    );
    assert_eq!(
        heating_when_tripped,
        [true, true],
        "both joints were bending"
    );
    match &report.ending {
        Ending::Failed(Failure::Trip {
            joint: 1,
            wire: "SMA_B",
            ..
        }) => {}
        other => panic!("ended {other:?}"),
    }
    assert!(report.outputs_confirmed_off, "{:?}", report.shutdown_error);
    assert!(!world.any_output_on(), "every output of both supplies off");
    // Both joints logged every sample up to the fault.
    let rows = String::from_utf8_lossy(&log).lines().count() - 1;
    assert_eq!(rows, 2 * report.samples);
}

#[test]
fn two_joints_on_the_virtual_bench_track_as_in_simulation() {
    let bin = env!("CARGO_BIN_EXE_smartjoint");
    let out = std::env::temp_dir().join(format!("smartjoint-joints-{}", std::process::id()));
    let o = Command::new(bin)
        .args([
            "rig",
            "--virtual",
            "--ideal-sensors",
            "--scenario",
            "two-joints",
            "--speed",
            "20",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bench: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(bench["ending"], "completed");
    assert_eq!(bench["outputs_confirmed_off"], true);
    assert_eq!(
        bench["emulated_outputs_on"],
        serde_json::json!([false, false, false, false])
    );
    // The same loop in simulation, with the exact EMT the bench was given.
    let plant = support::ideal_emt_plant(bin, &out);
    let o = Command::new(bin)
        .args(["simulate", "two-joints", "--plant-params"])
        .arg(&plant)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    let sim: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    for j in 0..2 {
        let b = bench["joints_rms_error_rad"][j]
            .as_f64()
            .expect("bench RMS");
        let s = sim["joints"][j]["rms_error_rad"]
            .as_f64()
            .expect("simulated RMS");
        println!(
            "joint {}: bench {b:.4} rad, simulate {s:.4} rad ({:+.0} %)",
            j + 1,
            100.0 * (b / s - 1.0)
        );
        assert!((b / s - 1.0).abs() <= 0.05, "joint {}: {b} vs {s}", j + 1);
    }
    let _ = std::fs::remove_dir_all(&out);
}
