//! The dense grid `smartjoint tune` is measured against (issue 31): the
//! default search space of a controller (`pid-preview` unless named), every
//! parameter at `LEVELS` points across its bounds (log or linear as the space
//! says), each point scored by the tuner's own objective on the default
//! training set. Prints the best point and its objective; run once and
//! recorded in BENCHMARKS.md (minutes on 2 cores).
//!
//!     cargo run --release -p smartjoint-experiments --example tune_grid [controller] [levels]

use rayon::prelude::*;
use smartjoint_experiments::scenario::ControllerKind;
use smartjoint_experiments::tune::{Prepared, SearchSpace};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = args
        .get(1)
        .and_then(|n| ControllerKind::from_name(n))
        .unwrap_or(ControllerKind::PidPreview);
    let levels: usize = args.get(2).and_then(|l| l.parse().ok()).unwrap_or(8).max(2);
    let space = SearchSpace::default_for(kind);
    // The scenarios are built once, not per grid point.
    let prepared = match Prepared::new(&space) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let axes: Vec<Vec<f64>> = space
        .parameters
        .iter()
        .map(|p| {
            (0..levels)
                .map(|i| {
                    let u = i as f64 / (levels - 1) as f64;
                    if p.log {
                        (p.min.ln() + u * (p.max.ln() - p.min.ln())).exp()
                    } else {
                        p.min + u * (p.max - p.min)
                    }
                })
                .collect()
        })
        .collect();
    let points = levels.pow(axes.len() as u32);
    let start = Instant::now();
    let best = (0..points)
        .into_par_iter()
        .filter_map(|mut k| {
            let values: Vec<f64> = axes
                .iter()
                .map(|axis| {
                    let v = axis[k % levels];
                    k /= levels;
                    v
                })
                .collect();
            let (objective, _) = prepared.evaluate_values(&values).ok()?;
            Some((objective, values))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((objective, values)) => {
            let named: Vec<String> = space
                .parameters
                .iter()
                .zip(&values)
                .map(|(p, v)| format!("{} = {v:.6}", p.name))
                .collect();
            println!(
                "{}: {points} grid points ({levels} per parameter) in {:.1} s; best objective {objective:.5} at {}",
                kind.name(),
                start.elapsed().as_secs_f64(),
                named.join(", ")
            );
        }
        None => println!("no grid point could be evaluated"),
    }
}
