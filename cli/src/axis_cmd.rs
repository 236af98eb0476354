//! `smartjoint calibrate-axis`: the joint axis from an open-loop sweep (bend,
//! then reset) recorded by the tracker, written to a file that `run --axis`
//! and `rig --virtual --axis` read. `--virtual` sweeps the emulated bench,
//! mounted at any orientation with `--mount-deg`.

use crate::bench::{connect, guarded, mounting_from_deg, MountArg};
use crate::error::CliError;
use crate::output::json;
use crate::signals;
use serde::{Deserialize, Serialize};
use smartjoint::hw::aurora::geometry::{self, AxisFit, Vec3};
use smartjoint::hw::bench::{self, SupplyBank, SweepConfig, SweepReport};
use smartjoint::model::{files, PlantParams};
use smartjoint::virtual_rig::{self, VirtualRig};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

/// Fit the joint axis from a bend-and-reset sweep (open loop, bounded current and time).
#[derive(clap::Args)]
pub struct Args {
    /// The supply's serial port (output 1 → SMA_B, 2 → SMA_R).
    #[arg(long, required_unless_present = "virtual_rig")]
    psu: Option<String>,
    /// The tracker's serial port.
    #[arg(long, required_unless_present = "virtual_rig")]
    tracker: Option<String>,
    /// The base and tip coils' port handles, hex (e.g. `0B,0C` for the second
    /// joint of a chain); default the tracker's first two.
    #[arg(long, value_delimiter = ',', conflicts_with = "virtual_rig")]
    coils: Option<Vec<String>>,
    /// Sweep the emulated bench instead (the rig's physics at 200× speed).
    #[arg(long = "virtual", conflicts_with_all = ["psu", "tracker"])]
    virtual_rig: bool,
    /// With `--virtual`: an exact tracker. Without it the emulated coils carry
    /// the preset's EMT noise (0.3° per coil) and lost frames (1 % per coil),
    /// as `rig --virtual`; the sweep skips a frame that lacks a coil.
    #[arg(long, requires = "virtual_rig")]
    ideal_sensors: bool,
    /// With `--virtual`: the seed of the emulated tracker's noise and lost frames.
    #[arg(long, default_value_t = 1, requires = "virtual_rig")]
    seed: u64,
    #[command(flatten)]
    mount: MountArg,
    /// Current of either wire, A (0.05 to 1.5).
    #[arg(long, default_value_t = 1.0)]
    current_a: f64,
    /// SMA_B's heating time, s (0.5 to 30).
    #[arg(long, default_value_t = 5.0)]
    bend_s: f64,
    /// SMA_R's heating time, s (0.5 to 30).
    #[arg(long, default_value_t = 5.0)]
    reset_s: f64,
    /// The axis file to write.
    #[arg(long, default_value = "axis.toml")]
    out: PathBuf,
}

/// What `calibrate-axis` writes and `--axis` reads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisFile {
    /// The joint axis in tracker coordinates (unit).
    pub joint_axis: Vec3,
    /// The bend the coils show with the joint straight, rad.
    pub zero_rad: f64,
    /// RMS distance of the tip's axis from the fitted plane, °.
    pub plane_rms_deg: f64,
    /// Largest bend of the sweep, °.
    pub max_bend_deg: f64,
    /// Largest motion of the base coil during the sweep, °.
    pub base_motion_deg: f64,
    /// Samples used.
    pub samples: usize,
}

impl From<AxisFit> for AxisFile {
    fn from(f: AxisFit) -> Self {
        Self {
            joint_axis: f.axis,
            zero_rad: f.zero_rad,
            plane_rms_deg: f.plane_rms_deg,
            max_bend_deg: f.max_bend_deg,
            base_motion_deg: f.base_motion_deg,
            samples: f.samples,
        }
    }
}

/// The largest |`zero_rad`| an axis file may give, rad (45°): the joint bends
/// through about ±40°, so coils that disagree by more with the joint straight
/// are on the wrong joint or the file is not of this setup.
pub const MAX_ZERO_RAD: f64 = std::f64::consts::FRAC_PI_4;

impl AxisFile {
    /// Every field checked: a unit axis, |`zero_rad`| ≤ [`MAX_ZERO_RAD`],
    /// finite non-negative figures, at least one sample. The error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.joint_axis.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !(n.is_finite() && (n - 1.0).abs() < 1e-6) {
            return Err(format!(
                "`joint_axis` must be a unit vector, not {:?} (length {n})",
                self.joint_axis
            ));
        }
        if !(self.zero_rad.is_finite() && self.zero_rad.abs() <= MAX_ZERO_RAD) {
            return Err(format!(
                "`zero_rad` = {:?}: allowed within ±{MAX_ZERO_RAD:.4} rad (45°; the joint's stroke is about ±40°)",
                self.zero_rad
            ));
        }
        for (name, v) in [
            ("plane_rms_deg", self.plane_rms_deg),
            ("max_bend_deg", self.max_bend_deg),
            ("base_motion_deg", self.base_motion_deg),
        ] {
            if !(v.is_finite() && (0.0..=180.0).contains(&v)) {
                return Err(format!("`{name}` = {v:?}: allowed 0 to 180°"));
            }
        }
        if self.samples == 0 {
            return Err("`samples` = 0: an axis is fitted from at least one sample".into());
        }
        Ok(())
    }
}

/// Reads and checks an axis file ([`AxisFile::validate`]).
pub fn read_axis(path: &Path) -> Result<AxisFile, CliError> {
    let text = files::read_text(path, files::MAX_PARAMETER_FILE_BYTES)
        .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
    let a: AxisFile =
        toml::from_str(&text).map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
    a.validate()
        .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
    Ok(a)
}

pub fn run(args: Args) -> Result<(), CliError> {
    let stop = signals::stop_flag()?;
    let mut config = SweepConfig {
        current_a: args.current_a,
        bend_s: args.bend_s,
        reset_s: args.reset_s,
        ..SweepConfig::thesis()
    };
    if args.virtual_rig {
        config.speed = 200.0;
    }
    config
        .validate()
        .map_err(|e| CliError::Usage(format!("--{e}")))?;
    // Before the sweep: an unwritable --out fails now, not after heating the wires.
    let dir = args
        .out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    smartjoint::model::files::prepare_dir(dir, &[])?;
    let (report, truth) = if args.virtual_rig {
        sweep_virtual(&args, config, &stop)?
    } else {
        (sweep_bench(&args, config, &stop)?, None)
    };
    finish(report, truth, &args.out)
}

/// The sweep on the emulated bench, and the true axis with whether the tracker was exact.
fn sweep_virtual(
    args: &Args,
    config: SweepConfig,
    stop: &AtomicUsize,
) -> Result<(SweepReport, Option<(Vec3, bool)>), CliError> {
    let mounting = mounting_from_deg(&args.mount)?;
    let plant = PlantParams::thesis_joint();
    let mut world =
        VirtualRig::mounted(plant, virtual_rig::FREEZE_TAG, mounting).map_err(CliError::Failed)?;
    if !args.ideal_sensors {
        world = world
            .with_sensor_noise(&plant.sensors, args.seed)
            .map_err(CliError::Failed)?;
    }
    let (mut psu, mut tracker) = connect(world.psus[0].path(), world.tracker.path())?;
    let report = bench::sweep_axis(
        &mut psu,
        &mut tracker,
        (virtual_rig::BASE_HANDLE, virtual_rig::TIP_HANDLE),
        config,
        stop,
        |_| world.advance(config.period_s).map_err(|e| e.to_string()),
    );
    Ok((report, Some((world.joint_axis(), args.ideal_sensors))))
}

/// The sweep on real ports, the output guard over the supply.
fn sweep_bench(
    args: &Args,
    config: SweepConfig,
    stop: &AtomicUsize,
) -> Result<SweepReport, CliError> {
    let (psu, tracker) = (
        args.psu.clone().unwrap_or_default(),
        args.tracker.clone().unwrap_or_default(),
    );
    signals::check_before_start(stop, "reading the arguments")?;
    let (supply, mut tracker) = connect(&psu, &tracker)?;
    signals::check_before_start(stop, "connecting the devices")?;
    let bank =
        SupplyBank::one_per_joint(vec![supply]).map_err(|e| CliError::Failed(e.to_string()))?;
    let mut psu = guarded(bank, &[psu])?;
    let coils = sweep_coils(args.coils.as_deref(), tracker.handles())?;
    Ok(bench::sweep_axis(
        &mut psu,
        &mut tracker,
        coils,
        config,
        stop,
        |_| Ok(()),
    ))
}

/// The (base, tip) handles: `--coils`, or the tracker's first two.
fn sweep_coils(coils: Option<&[String]>, handles: &[u8]) -> Result<(u8, u8), CliError> {
    let Some(c) = coils else {
        return match handles {
            [base, tip, ..] => Ok((*base, *tip)),
            _ => Err(CliError::Failed(format!(
                "the tracker reports {} enabled sensors; a joint needs a base and a tip",
                handles.len()
            ))),
        };
    };
    let hex = |h: &String| u8::from_str_radix(h.trim(), 16).ok();
    match c {
        [b, t] => match (hex(b), hex(t)) {
            (Some(b), Some(t)) if b != t && handles.contains(&b) && handles.contains(&t) => {
                Ok((b, t))
            }
            _ => Err(CliError::Usage(format!(
                "--coils {c:?}: two different hex handles the tracker reports ({handles:02X?})"
            ))),
        },
        _ => Err(CliError::Usage(
            "--coils takes BASE,TIP (hex handles)".into(),
        )),
    }
}

/// `truth`: on the virtual bench, the true axis and whether the tracker was exact.
fn finish(report: SweepReport, truth: Option<(Vec3, bool)>, out: &Path) -> Result<(), CliError> {
    if !report.outputs_confirmed_off {
        return Err(CliError::Danger(format!(
            "calibrate-axis: could not confirm both outputs off: {}",
            report.shutdown_error.unwrap_or_default()
        )));
    }
    let fit = match report.result {
        Ok(f) => f,
        Err(bench::SweepError::Interrupted(flag)) => {
            let sig = signals::from_flag(flag);
            if signals::is_terminal_stop(sig) {
                crate::output::warn(format!(
                    "smartjoint: calibrate-axis: {}: both outputs off (confirmed); it ends when continued",
                    signals::name(sig)
                ));
                signals::suspend()?;
            }
            crate::output::warn(format!(
                "smartjoint: calibrate-axis stopped by {}: both outputs off (confirmed), no axis file written",
                signals::name(sig)
            ));
            return Err(CliError::Interrupted(sig));
        }
        Err(e) => {
            return Err(CliError::Failed(format!(
                "calibrate-axis: {e} (outputs confirmed off)"
            )))
        }
    };
    let file = AxisFile::from(fit);
    file.validate().map_err(|e| {
        CliError::Failed(format!(
            "calibrate-axis: the sweep gave an unusable axis ({e}); no axis file written (outputs confirmed off)"
        ))
    })?;
    let text = toml::to_string(&file).map_err(|e| CliError::Failed(format!("axis file: {e}")))?;
    smartjoint::model::files::write_atomic(out, text.as_bytes())?;
    let error_deg = truth.map(|(t, _)| geometry::angle_between(file.joint_axis, t).to_degrees());
    json(&serde_json::json!({
        "axis_file": out.display().to_string(),
        "joint_axis": file.joint_axis,
        "zero_rad": file.zero_rad,
        "plane_rms_deg": file.plane_rms_deg,
        "max_bend_deg": file.max_bend_deg,
        "base_motion_deg": file.base_motion_deg,
        "samples": file.samples,
        "fit_error_deg": error_deg,
        "ideal_sensors": truth.map(|(_, ideal)| ideal),
        "outputs_confirmed_off": true,
    }))
}

#[cfg(test)]
mod tests {
    use super::{AxisFile, MAX_ZERO_RAD};
    use proptest::prelude::*;

    fn number() -> impl Strategy<Value = f64> {
        prop_oneof![
            6 => -400.0f64..400.0,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
            1 => Just(f64::MAX),
            1 => Just(0.0),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..Default::default() })]

        /// Any axis file's numbers: accepted only when usable, never a panic.
        #[test]
        fn an_axis_file_is_accepted_only_when_usable(
            axis in [number(), number(), number()],
            zero in number(),
            figures in [number(), number(), number()],
            samples in prop_oneof![Just(0usize), 1usize..10_000],
            as_text in any::<bool>(),
        ) {
            let file = AxisFile {
                joint_axis: axis,
                zero_rad: zero,
                plane_rms_deg: figures[0],
                max_bend_deg: figures[1],
                base_motion_deg: figures[2],
                samples,
            };
            // Through the file's own text (NaN and inf spelled as TOML spells them).
            let checked = if as_text {
                toml::to_string(&file)
                    .map_err(|e| e.to_string())
                    .and_then(|t| toml::from_str::<AxisFile>(&t).map_err(|e| e.to_string()))
                    .and_then(|f| f.validate())
            } else {
                file.validate()
            };
            if checked.is_ok() {
                let n = axis.iter().map(|c| c * c).sum::<f64>().sqrt();
                prop_assert!((n - 1.0).abs() < 1e-6);
                prop_assert!(zero.abs() <= MAX_ZERO_RAD);
                prop_assert!(figures.iter().all(|v| v.is_finite() && *v >= 0.0));
                prop_assert!(samples > 0);
            }
        }
    }
}
