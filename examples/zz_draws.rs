use smartjoint::model::{robustness::draw, PlantParams};
fn main() {
    let n = PlantParams::thesis_joint();
    for i in 0..1000u64 {
        let p = draw(&n, 0.3, 1, i);
        let w = p.wire;
        println!(
            "{} {:.4} {:.4} {:.4} {:.4} {:.4} {:.3} {:.3} {:.3} {:.4}",
            i,
            w.convection_w_m2_c / n.wire.convection_w_m2_c,
            w.resistance_ohm / n.wire.resistance_ohm,
            w.specific_heat_j_kg_c / n.wire.specific_heat_j_kg_c,
            w.stress_influence_pa_c / n.wire.stress_influence_pa_c,
            w.max_recoverable_strain / n.wire.max_recoverable_strain,
            w.ambient_c,
            w.austenite_start_c,
            w.austenite_finish_c,
            p.material.latent_heat_j_kg / n.material.latent_heat_j_kg
        );
    }
}
