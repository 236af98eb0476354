use smartjoint::model::{PlantParams, Rig};
fn main() {
    let mut rig = Rig::new(PlantParams::thesis_joint()).unwrap();
    for k in 0..120 {
        rig.step(0.9, 0.0, 0.05).unwrap();
        let s = rig.state();
        if k % 6 == 0 {
            println!(
                "t {:.2} th {:.1} xiB {:.3} xiR {:.3} TB {:.1} sB {:.0}MPa",
                rig.time_s(),
                rig.angle_rad().to_degrees(),
                s.wire_b.xi,
                s.wire_r.xi,
                s.wire_b.temp_c,
                s.wire_b.stress_pa / 1e6
            );
        }
    }
    for k in 0..200 {
        rig.step(0.0, if k < 100 { 0.0 } else { 0.9 }, 0.05)
            .unwrap();
        let s = rig.state();
        if k % 10 == 0 {
            println!(
                "t {:.2} th {:.1} xiB {:.3} xiR {:.3} TB {:.1} TR {:.1} sR {:.0}MPa",
                rig.time_s(),
                rig.angle_rad().to_degrees(),
                s.wire_b.xi,
                s.wire_r.xi,
                s.wire_b.temp_c,
                s.wire_r.temp_c,
                s.wire_r.stress_pa / 1e6
            );
        }
    }
}
