//! The rig's solver against stored trajectories: the currents of closed-loop
//! runs (recorded by `examples/record_replay.rs`) replayed open loop through
//! the rig must give the recorded angles within 1e-7 rad at every sample. A
//! solver change meant to be exact (speed only) must pass this unchanged; a
//! model change regenerates the data and says so.

use smartjoint_experiments::scenario;
use smartjoint_model::Rig;

fn replay(file: &str, scenario_name: &str) -> f64 {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(file);
    let text = std::fs::read_to_string(&path).expect("stored trajectory");
    let sc = scenario::by_name(scenario_name)
        .expect("builds")
        .expect("exists");
    let tau = smartjoint_core::ControllerParams::for_wire(&sc.controller_model).sample_period_s;
    let mut rig = Rig::new(sc.plant).expect("valid plant");
    let mut worst = 0.0f64;
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().expect("a number"))
            .collect();
        let [ib, ir, theta] = v[..] else {
            panic!("bad row {line}")
        };
        worst = worst.max((rig.angle_rad() - theta).abs());
        rig.step(ib, ir, tau).expect("the rig steps");
        rows += 1;
    }
    assert!(rows > 1000, "{file}: {rows} rows");
    println!("{file}: {rows} samples, worst |Δθ| {worst:.2e} rad");
    worst
}

#[test]
fn recorded_currents_replay_to_the_recorded_angles() {
    for (file, sc) in [
        ("replay-sine-0.04-dismc.csv", "sine-0.04"),
        ("replay-large-steps-dismc.csv", "large-steps"),
        ("replay-joint-steps-pid.csv", "joint-steps"),
    ] {
        let worst = replay(file, sc);
        assert!(worst <= 1e-7, "{file}: {worst:e} rad");
    }
}
