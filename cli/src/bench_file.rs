//! The bench file of `smartjoint run --bench`: which ports hold the supplies
//! and the tracker, the coil chain, and every joint's two wires on the
//! supplies' outputs — the mapping is data, not code. Two CPX200DP give the
//! four outputs two joints need:
//!
//! ```toml
//! supplies = ["/dev/ttyUSB0", "/dev/ttyUSB2"]
//! tracker = "/dev/ttyUSB1"
//! chain = [10, 11, 12]            # port handles 0x0A (base), 0x0B, 0x0C
//!
//! [[joint]]
//! sma_b = { supply = 0, output = 1 }
//! sma_r = { supply = 0, output = 2 }
//! axis = "axis-1.toml"            # optional: `smartjoint calibrate-axis`
//!
//! [[joint]]
//! sma_b = { supply = 1, output = 1 }
//! sma_r = { supply = 1, output = 2 }
//! ```

use crate::axis_cmd::{read_axis, AxisFile};
use crate::error::CliError;
use serde::Deserialize;
use smartjoint::hw::bench::{check_wire_map, WireOutput};
use smartjoint::hw::cpx::Output;
use smartjoint::model::files;
use std::path::{Path, PathBuf};

/// One wire's supply (index into `supplies`) and output (1 or 2).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct Wire {
    supply: usize,
    output: u8,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Joint {
    sma_b: Wire,
    sma_r: Wire,
    axis: Option<PathBuf>,
}

/// A bench file, checked.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchFile {
    /// The supplies' serial ports.
    pub supplies: Vec<String>,
    /// The tracker's serial port.
    pub tracker: String,
    /// The tracker's port handles from the base outwards (joints + 1).
    pub chain: Vec<u8>,
    joint: Vec<Joint>,
    #[serde(skip)]
    dir: PathBuf,
}

impl BenchFile {
    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.joint.len()
    }

    /// Every joint's (SMA_B, SMA_R) outputs.
    pub fn wires(&self) -> Vec<[WireOutput; 2]> {
        let wire = |w: Wire| WireOutput {
            supply: w.supply,
            output: if w.output == 1 {
                Output::One
            } else {
                Output::Two
            },
        };
        self.joint
            .iter()
            .map(|j| [wire(j.sma_b), wire(j.sma_r)])
            .collect()
    }

    /// Every joint's axis file (relative paths from the bench file's directory).
    pub fn axes(&self) -> Result<Vec<Option<AxisFile>>, CliError> {
        self.joint
            .iter()
            .map(|j| {
                j.axis
                    .as_ref()
                    .map(|p| read_axis(&self.dir.join(p)))
                    .transpose()
            })
            .collect()
    }
}

/// Reads and checks a bench file; every error names the file and the field.
pub fn read(path: &Path) -> Result<BenchFile, CliError> {
    let bad = |what: String| CliError::Usage(format!("{}: {what}", path.display()));
    let text =
        files::read_text(path, files::MAX_PARAMETER_FILE_BYTES).map_err(|e| bad(e.to_string()))?;
    let mut b: BenchFile = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    b.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    if !(1..=7).contains(&b.joint.len()) {
        return Err(bad(format!(
            "`joint`: 1 to 7 joints, not {}",
            b.joint.len()
        )));
    }
    if b.supplies.is_empty() || b.supplies.len() > 8 {
        return Err(bad(format!(
            "`supplies`: 1 to 8 ports, not {}",
            b.supplies.len()
        )));
    }
    if b.chain.len() != b.joint.len() + 1 {
        return Err(bad(format!(
            "`chain`: {} handles for {} joints (a base, then one tip per joint)",
            b.chain.len(),
            b.joint.len()
        )));
    }
    for (i, h) in b.chain.iter().enumerate() {
        if b.chain[..i].contains(h) {
            return Err(bad(format!("`chain`: handle {h:#04x} twice")));
        }
    }
    for (j, joint) in b.joint.iter().enumerate() {
        for (name, w) in [("sma_b", joint.sma_b), ("sma_r", joint.sma_r)] {
            if !(w.output == 1 || w.output == 2) {
                return Err(bad(format!(
                    "joint {}: `{name}.output` is 1 or 2, not {}",
                    j + 1,
                    w.output
                )));
            }
            if w.supply >= b.supplies.len() {
                return Err(bad(format!(
                    "joint {}: `{name}.supply` {} does not exist ({} supplies)",
                    j + 1,
                    w.supply,
                    b.supplies.len()
                )));
            }
        }
    }
    // The rules across wires are the supply bank's own, checked before any port opens.
    check_wire_map(&b.wires(), b.supplies.len()).map_err(|e| bad(e.to_string()))?;
    // One device under two names would put two joints' wires on the same
    // outputs (or the supply's commands on the tracker's line).
    let ports: Vec<(&str, &str)> = b
        .supplies
        .iter()
        .map(|p| ("supplies", p.as_str()))
        .chain([("tracker", b.tracker.as_str())])
        .collect();
    for (i, &(field, port)) in ports.iter().enumerate() {
        if let Some((_, earlier)) = ports[..i].iter().find(|(_, e)| same_device(e, port)) {
            return Err(bad(format!(
                "`{field}`: {port} is the device {earlier} already names; each supply and the tracker need their own port"
            )));
        }
    }
    Ok(b)
}

/// The same path, or two paths to one file (a `/dev/serial/by-id/…` link and its `/dev/ttyUSB…`).
pub(crate) fn same_device(a: &str, b: &str) -> bool {
    a == b
        || matches!(
            (std::fs::canonicalize(a), std::fs::canonicalize(b)),
            (Ok(x), Ok(y)) if x == y
        )
}
