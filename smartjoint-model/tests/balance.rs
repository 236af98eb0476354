//! The rig's moment balance (one unknown, σ_B) against the reference nested
//! solver (θ with both wires' stresses solved at every trial angle): from the
//! same committed state, along random heating and cooling histories, both
//! must find the same angle and the same wire states.

use proptest::prelude::*;
use smartjoint_model::{JointMechanics, MechanicsState, PlantParams, Rig};

/// Both solvers from `prev`; panics (fails the property) if they disagree.
fn agree(
    joint: &JointMechanics,
    prev: &MechanicsState,
    t_b: f64,
    t_r: f64,
) -> Result<MechanicsState, TestCaseError> {
    let fast = joint.balance(prev, t_b, t_r);
    let slow = joint.balance_nested(prev, t_b, t_r);
    let (fast, slow) = match (fast, slow) {
        (Ok(f), Ok(s)) => (f, s),
        (Err(_), Err(_)) => return Err(TestCaseError::reject("no balance for either")),
        (f, s) => {
            return Err(TestCaseError::fail(format!(
                "one solver failed: {f:?} vs {s:?}"
            )))
        }
    };
    // Both solve each wire's stress to 1e-4 Pa; the nested one brackets θ to 1e-12 rad.
    prop_assert!(
        (fast.theta_rad - slow.theta_rad).abs() <= 1e-10,
        "θ {} vs {} (T_B {t_b}, T_R {t_r})",
        fast.theta_rad,
        slow.theta_rad
    );
    for (f, s) in [(fast.wire_b, slow.wire_b), (fast.wire_r, slow.wire_r)] {
        prop_assert!(
            (f.stress_pa - s.stress_pa).abs() <= 1.0,
            "σ {} vs {}",
            f.stress_pa,
            s.stress_pa
        );
        prop_assert!((f.xi - s.xi).abs() <= 1e-10, "ξ {} vs {}", f.xi, s.xi);
        prop_assert!(
            (f.eps_tr - s.eps_tr).abs() <= 1e-12,
            "ε_tr {} vs {}",
            f.eps_tr,
            s.eps_tr
        );
    }
    Ok(fast)
}

/// Runs a history of (SMA_B current, SMA_R current, duration) segments,
/// checking both solvers at every 1 ms step.
fn history(params: PlantParams, segments: &[(f64, f64, f64)]) -> Result<(), TestCaseError> {
    let rig = Rig::new(params).expect("valid plant");
    let joint = *rig.joint();
    let wire = joint.wire;
    let dt = params.internal_step_s;
    let exchange = params.joint.heat_exchange_w_c;
    let mut state = joint.rest_state();
    for &(i_b, i_r, duration) in segments {
        for _ in 0..(duration / dt) as usize {
            let t_b = wire.heat(&state.wire_b, i_b, dt, exchange, state.wire_r.temp_c);
            let t_r = wire.heat(&state.wire_r, i_r, dt, exchange, state.wire_b.temp_c);
            state = agree(&joint, &state, t_b, t_r)?;
        }
    }
    Ok(())
}

fn segments() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    // One wire at a time (as the arbiter drives it) or both; up to 1.4 A.
    prop::collection::vec(
        (0.0..1.4f64, 0.0..1.4f64, 0.05..1.5f64, 0..3u8).prop_map(|(b, r, d, which)| match which {
            0 => (b, 0.0, d),
            1 => (0.0, r, d),
            _ => (b, r, d),
        }),
        1..8,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn the_joint(segs in segments()) {
        history(PlantParams::thesis_joint(), &segs)?;
    }

    #[test]
    fn against_an_obstacle_and_a_load(segs in segments(), stop in 0.1..0.8f64, load in 0.0..2e-3f64) {
        let mut p = PlantParams::thesis_joint();
        p.joint.hard_stop_rad = Some(stop);
        p.joint.external_moment_nm = load;
        history(p, &segs)?;
    }

    #[test]
    fn the_single_wire_bench(segs in segments()) {
        history(PlantParams::thesis_single_wire(), &segs)?;
    }
}

#[test]
fn non_finite_temperatures_are_errors() {
    let joint = *Rig::new(PlantParams::thesis_joint())
        .expect("valid")
        .joint();
    let rest = joint.rest_state();
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(joint.balance(&rest, t, 20.0).is_err());
        assert!(joint.balance(&rest, 20.0, t).is_err());
    }
}
