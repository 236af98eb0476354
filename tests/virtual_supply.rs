//! The virtual supply reports what a real one would across a real SMA wire:
//! its voltage readback is I·R(ξ) of the wire it drives, so R changes as the
//! wire transforms (0.8 Ω martensite → 1.0 Ω austenite), read through the
//! real CPX driver over the emulator's pty.

use smartjoint::virtual_rig::{VirtualRig, FREEZE_TAG};
use smartjoint_hw::cpx::{CpxSupply, Output};
use smartjoint_model::PlantParams;
use std::time::Duration;

/// The real CPX driver on the first joint's supply emulator, over its pty.
fn supply(world: &VirtualRig) -> CpxSupply<serialport::TTYPort> {
    let port = serialport::new(world.psus[0].path(), 9600)
        .timeout(Duration::from_millis(20))
        .open_native()
        .expect("pty opens");
    CpxSupply::connect(port, 12.0, Duration::from_millis(500)).expect("supply")
}

#[test]
fn voltage_readback_is_current_times_the_wires_resistance() {
    let mut world = VirtualRig::new(PlantParams::thesis_joint(), FREEZE_TAG).expect("emulators");
    let mut psu = supply(&world);
    psu.set_current(Output::One, 1.0).expect("set");
    let mut seen = Vec::new();
    for k in 0..200 {
        world.advance(0.05).expect("steps");
        if k % 20 == 19 {
            let (v, a) = psu.measured(Output::One).expect("readback");
            let (r_b, _) = world.rigs[0].resistances_ohm();
            assert!((a - 1.0).abs() < 1e-3, "current {a} A");
            // The CPX200 reads back volts to 10 mV (`0.80V`).
            assert!((v - a * r_b).abs() <= 0.0051, "{v} V vs {a} A × {r_b} Ω");
            seen.push(v / a);
        }
        if k == 0 {
            // Cold martensite at the start.
            let (v, a) = psu.measured(Output::One).expect("readback");
            assert!((v / a - 0.8).abs() < 0.01, "cold wire {} Ω", v / a);
        }
    }
    // After 10 s at 1 A SMA_B is austenitic: the resistance rose with it.
    let last = *seen.last().expect("readings");
    assert!(last > 0.97, "hot wire {last} Ω (readings {seen:?})");
    let (v2, a2) = psu.measured(Output::Two).expect("readback");
    assert_eq!((v2, a2), (0.0, 0.0), "output 2 is off");
    psu.all_off().expect("off");
}

/// On the single-wire bench output 2 drives nothing: switched on, it reads
/// back its set voltage and no current (an open circuit), as the rig, which
/// puts no heat anywhere through it — not the resistance of a wire that is not there.
#[test]
fn the_single_wire_benchs_second_output_is_an_open_circuit() {
    let mut world =
        VirtualRig::new(PlantParams::thesis_single_wire(), FREEZE_TAG).expect("emulators");
    let mut psu = supply(&world);
    psu.set_current(Output::Two, 1.0).expect("set");
    psu.set_current(Output::One, 0.5).expect("set");
    for _ in 0..10 {
        world.advance(0.05).expect("steps");
    }
    assert!(psu.is_on(Output::Two).expect("state"), "output 2 is on");
    let (v2, a2) = psu.measured(Output::Two).expect("readback");
    assert_eq!(a2, 0.0, "no current through an open output ({v2} V)");
    assert!(v2 > 1.0, "the set voltage: {v2} V");
    let (_, a1) = psu.measured(Output::One).expect("readback");
    assert!((a1 - 0.5).abs() < 1e-3, "output 1 drives SMA_B: {a1} A");
    psu.all_off().expect("off");
}
