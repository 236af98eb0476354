//! ZOH discretization against scipy.signal.cont2discrete(..., 'zoh').
//! Vectors: tests/data/zoh_vectors.json, made by scripts/gen_zoh_vectors.py.

use nalgebra::SMatrix;
use serde_json::Value;
use smartjoint_core::zoh;

/// Normwise relative tolerance: |ours − scipy| ≤ TOL · max(|scipy entry|, max |scipy|).
const TOL: f64 = 1e-10;

fn matrix<const R: usize, const C: usize>(v: &Value) -> SMatrix<f64, R, C> {
    let rows = v.as_array().expect("rows");
    assert_eq!(rows.len(), R);
    SMatrix::from_fn(|i, j| rows[i][j].as_f64().expect("number"))
}

fn worst_error<const R: usize, const C: usize>(
    ours: &SMatrix<f64, R, C>,
    theirs: &SMatrix<f64, R, C>,
) -> f64 {
    let scale = theirs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    ours.iter()
        .zip(theirs.iter())
        .map(|(a, b)| (a - b).abs() / b.abs().max(scale).max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max)
}

fn check<const N: usize, const M: usize>(case: &Value) -> f64 {
    let a = matrix::<N, N>(&case["a"]);
    let b = matrix::<N, M>(&case["b"]);
    let tau = case["tau"].as_f64().expect("tau");
    let d = zoh(&a, &b, tau).expect("valid system");
    let e_phi = worst_error(&d.phi, &matrix::<N, N>(&case["phi"]));
    let e_gamma = worst_error(&d.gamma, &matrix::<N, M>(&case["gamma"]));
    e_phi.max(e_gamma)
}

#[test]
fn matches_scipy_on_every_committed_system() {
    let data: Value = serde_json::from_str(include_str!("data/zoh_vectors.json")).expect("json");
    let cases = data["cases"].as_array().expect("cases");
    assert!(cases.len() >= 20, "need at least 20 systems");
    let mut stable = 0;
    let mut unstable = 0;
    let mut worst = 0.0f64;
    for case in cases {
        let n = case["n"].as_u64().expect("n");
        let m = case["m"].as_u64().expect("m");
        let err = match (n, m) {
            (1, 1) => check::<1, 1>(case),
            (1, 2) => check::<1, 2>(case),
            (2, 1) => check::<2, 1>(case),
            (2, 2) => check::<2, 2>(case),
            (3, 1) => check::<3, 1>(case),
            (3, 2) => check::<3, 2>(case),
            (4, 1) => check::<4, 1>(case),
            (4, 2) => check::<4, 2>(case),
            other => panic!("unexpected dimensions {other:?}"),
        };
        assert!(err <= TOL, "n={n} m={m} tau={} error {err:e}", case["tau"]);
        worst = worst.max(err);
        if case["stable"].as_bool().expect("stable") {
            stable += 1;
        } else {
            unstable += 1;
        }
    }
    assert!(
        stable >= 5 && unstable >= 5,
        "stable {stable}, unstable {unstable}"
    );
    println!(
        "{} systems, worst normwise relative error {worst:e}",
        cases.len()
    );
}

#[test]
fn zero_state_matrix_gives_identity_and_b_tau_exactly() {
    let b = SMatrix::<f64, 1, 1>::new(3.228);
    let d = zoh(&SMatrix::zeros(), &b, 0.05).expect("valid");
    assert_eq!(d.phi.x, 1.0);
    assert_eq!(d.gamma.x, 3.228 * 0.05);
    let b2 = SMatrix::<f64, 2, 1>::new(1.5, -0.25);
    let d2 = zoh(&SMatrix::<f64, 2, 2>::zeros(), &b2, 0.3).expect("valid");
    assert_eq!(d2.phi, SMatrix::<f64, 2, 2>::identity());
    assert_eq!(d2.gamma, b2 * 0.3);
}

#[test]
fn bad_inputs_name_the_field() {
    let a = SMatrix::<f64, 1, 1>::new(-1.0);
    let b = SMatrix::<f64, 1, 1>::new(1.0);
    assert_eq!(zoh(&a, &b, 0.0).unwrap_err().field(), "tau_s");
    assert_eq!(zoh(&a, &b, f64::NAN).unwrap_err().field(), "tau_s");
    assert_eq!(
        zoh(&SMatrix::<f64, 1, 1>::new(f64::INFINITY), &b, 0.1)
            .unwrap_err()
            .field(),
        "a"
    );
    assert_eq!(
        zoh(&a, &SMatrix::<f64, 1, 1>::new(f64::NAN), 0.1)
            .unwrap_err()
            .field(),
        "b"
    );
    assert_eq!(
        zoh(&SMatrix::<f64, 1, 1>::new(1e300), &b, 1e10)
            .unwrap_err()
            .field(),
        "a"
    );
}
