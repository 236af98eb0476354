//! Commissioning on drawn plants (issue 30): how often each fitted interval
//! holds the drawn value, the fitted h's error, the experiment's hottest true
//! wire and its bench time, and (with `control`) sine-0.04 on each identified
//! model — the figures behind `commission.rs`'s budget factors and
//! DECISIONS.md's commissioning entries. The plant's parameters are read here
//! only to score the fit and the run, never by the experiment.
//!
//!     cargo run --release -p smartjoint-experiments --example commission_study -- \
//!         [draws 200] [seed 1] [budget before the band 1.0] [budget after 0.85] \
//!         [band offset °C 0] [control]

use rayon::prelude::*;
use smartjoint_core::ControllerParams;
use smartjoint_experiments::commission::{self, Design, Plan};
use smartjoint_experiments::metrics::metrics;
use smartjoint_experiments::robustness::{draw, OVER_T_MAX_MARGIN_C};
use smartjoint_experiments::scenario::{self, ControllerKind};

/// What one draw gave: whether each interval held (h, R, τ), h's relative
/// error, the experiment's hottest true wire (°C), its length (s), and the
/// controlled run's RMS (rad) and hottest wire (°C).
type Row = (Option<([bool; 3], f64, f64)>, f64, Option<(f64, f64)>);

fn quantiles(mut v: Vec<f64>) -> String {
    if v.is_empty() {
        return "—".into();
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    format!(
        "p5 {:.3} median {:.3} p95 {:.3} max {:.3}",
        q(0.05),
        q(0.5),
        q(0.95),
        q(1.0)
    )
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, d: f64| a.get(i).and_then(|x| x.parse().ok()).unwrap_or(d);
    let (draws, seed) = (num(0, 200.0) as u64, num(1, 1.0) as u64);
    let control = a.iter().any(|x| x == "control");
    let Ok(Some(sc0)) = scenario::by_name("sine-0.04") else {
        eprintln!("no scenario sine-0.04");
        std::process::exit(2);
    };
    let mut base = match Design::from_nominal(&sc0.plant, &sc0.controller_model) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    base.band_mid_c += num(4, 0.0);
    let plan = Plan {
        budget_h_factor_before_band: num(2, 1.0),
        budget_h_factor: num(3, 0.85),
        ..Plan::for_wire(&sc0.controller_model)
    };
    let rows: Vec<Row> = (0..draws)
        .into_par_iter()
        .map(|i| {
            let plant = draw(&sc0.plant, 0.3, seed, i);
            let mut design = base;
            design.ambient_c = commission::room_thermometer_c(plant.wire.ambient_c, seed, i);
            let (fitted, hottest) =
                commission::run_in_process(&plant, plan, design, seed.wrapping_add(i));
            let Ok(c) = fitted else {
                return (None, hottest, None);
            };
            let w = &plant.wire;
            let tau =
                w.mass_kg * w.specific_heat_j_kg_c / (w.convection_w_m2_c * w.surface_area_m2);
            let held = [
                c.fit.convection_w_m2_c.holds(w.convection_w_m2_c),
                c.fit.resistance_ohm.holds(w.resistance_ohm),
                c.fit.time_constant_s.holds(tau),
            ];
            let h_error = c.wire.convection_w_m2_c / w.convection_w_m2_c - 1.0;
            let run = control.then(|| {
                let mut sc = sc0.clone();
                sc.plant = plant;
                sc.controller_model = c.wire;
                let p = ControllerKind::Dismc.params(ControllerParams::for_wire(&c.wire));
                scenario::run(&sc, p, seed.wrapping_add(i))
                    .map(|r| {
                        let m = metrics(&r);
                        (m.rms_error_rad, m.max_temperature_c)
                    })
                    .unwrap_or((f64::INFINITY, f64::INFINITY))
            });
            (Some((held, h_error, c.fit.experiment_s)), hottest, run)
        })
        .collect();
    let fitted: Vec<_> = rows.iter().filter_map(|r| r.0).collect();
    println!(
        "commissioned {} of {draws} (seed {seed}, plan {plan:?}, band middle {:.1} °C)",
        fitted.len(),
        base.band_mid_c
    );
    for (k, name) in ["h", "R", "tau"].iter().enumerate() {
        let held = fitted.iter().filter(|f| f.0[k]).count();
        println!(
            "{name} interval holds the drawn value in {:.1} %",
            100.0 * held as f64 / fitted.len().max(1) as f64
        );
    }
    println!(
        "h relative error: {}",
        quantiles(fitted.iter().map(|f| f.1).collect())
    );
    println!(
        "bench time (s): {}",
        quantiles(fitted.iter().map(|f| f.2).collect())
    );
    println!(
        "experiment's hottest true wire (°C): {}",
        quantiles(rows.iter().map(|r| r.1).collect())
    );
    if control {
        let runs: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| r.2.map(|(e, t)| (e, t.max(r.1))))
            .collect();
        let t_max = ControllerParams::for_wire(&sc0.controller_model)
            .max_temperature_c
            .unwrap_or(90.0);
        let over = runs
            .iter()
            .filter(|r| r.1 > t_max + OVER_T_MAX_MARGIN_C)
            .count();
        println!(
            "sine-0.04 RMS (rad): {}",
            quantiles(runs.iter().map(|r| r.0).collect())
        );
        println!(
            "over T_max + {OVER_T_MAX_MARGIN_C} °C (experiment or run): {:.1} % of the commissioned, hottest {:.1} °C",
            100.0 * over as f64 / runs.len().max(1) as f64,
            runs.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max)
        );
    }
}
