//! The crates against the Python port (`benches/reference/sim.py`): the
//! trajectories of `examples/reference_trajectories.rs` must match the port's
//! stored output sample for sample. The CSVs print 9 decimals, so the bound is
//! their rounding (5e-10 rad) plus a margin: 1e-9 rad. A failure means the rig
//! or the controller's defaults changed without the port (regenerate the CSVs
//! with `python3 benches/reference/sim.py CASE benches/reference/python-CASE.csv`
//! after porting the change), or the example no longer builds the ported
//! controller.

#[path = "../examples/reference_trajectories.rs"]
mod example;

fn python(case: &str) -> Vec<f64> {
    let path = format!(
        "{}/benches/reference/python-{case}.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .map(|line| {
            let (_, angle) = line.split_once(',').expect("sample,angle_rad");
            angle.parse().expect("an angle in rad")
        })
        .collect()
}

#[test]
fn both_cases_match_the_python_port_sample_for_sample() {
    for case in example::CASES {
        let ours = example::trajectory(case).expect("the example runs");
        let theirs = python(case);
        assert_eq!(ours.len(), theirs.len(), "{case}: sample count");
        let (worst_i, worst) = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| (a - b).abs())
            .enumerate()
            .fold((0, 0.0), |m, (i, d)| if d > m.1 { (i, d) } else { m });
        assert!(
            worst <= 1e-9,
            "{case}: sample {worst_i} differs from the Python port by {worst:.3e} rad"
        );
        // The case moves the joint (a comparison of two flat lines proves nothing).
        let travel = ours.iter().cloned().fold(0.0f64, f64::max);
        assert!(travel > 0.1, "{case}: the joint only reached {travel} rad");
    }
}
