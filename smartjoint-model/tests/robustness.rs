//! The Monte Carlo study is deterministic for a seed, whatever the thread
//! count, and shards merge into the same study.

use smartjoint_model::robustness::{draw, merge, run, shard_range};
use smartjoint_model::{scenario, PlantParams};

#[test]
fn draws_are_independent_of_threads_and_shards() {
    let sc = scenario::by_name("obstacle")
        .expect("builds")
        .expect("exists");
    let study = |threads: usize, range: std::ops::Range<u64>| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| run(&sc, 0.2, 9, 6, range, &|| {}))
            .expect("runs")
    };
    let one = study(1, 0..6);
    let two = study(2, 0..6);
    assert_eq!(one, two);
    let parts: Vec<_> = (1..=3)
        .map(|i| study(2, shard_range(6, i, 3).expect("valid")))
        .collect();
    assert_eq!(merge(parts.clone()).expect("disjoint"), one);
    // Overlapping shards are refused.
    assert!(merge(vec![parts[0].clone(), parts[0].clone()]).is_err());
    assert_eq!(one.draws.len(), 12, "6 draws × 2 controllers");
    assert!(one.stats.iter().all(|(_, s)| s.runs == 6));
}

#[test]
fn draws_spread_the_parameters_and_stay_valid() {
    let nominal = PlantParams::thesis_joint();
    let a = draw(&nominal, 0.3, 1, 0);
    let b = draw(&nominal, 0.3, 1, 1);
    assert_ne!(a, b);
    assert_eq!(
        a,
        draw(&nominal, 0.3, 1, 0),
        "the same index gives the same draw"
    );
    assert_eq!(draw(&nominal, 0.0, 1, 5), nominal, "no spread, no change");
    for i in 0..200 {
        let p = draw(&nominal, 0.3, 7, i);
        p.validate().expect("every draw is a valid plant");
        let rel = p.wire.convection_w_m2_c / nominal.wire.convection_w_m2_c - 1.0;
        assert!(rel.abs() <= 0.3 + 1e-12);
    }
    assert_eq!(shard_range(10, 1, 3), Some(0..3));
    assert_eq!(shard_range(10, 3, 3), Some(6..10));
    assert_eq!(shard_range(10, 4, 3), None);
}
