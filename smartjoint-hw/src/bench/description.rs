//! The bench description (`smartjoint run --bench FILE`): which ports hold
//! the supplies and the tracker, the coil chain, and every joint's two wires
//! on the supplies' outputs — the mapping is data, not code. Two CPX200DP
//! give the four outputs two joints need:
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
//!
//! Parsing is sans-IO ([`BenchDescription::from_toml`] takes the text); only
//! the check that two names are one device looks at the file system.

use super::io::{check_wire_map, WireMapError, WireOutput};
use super::setup::same_device;
use crate::cpx::Output;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The most joints one bench drives (the tracker's chain of 8 coils).
pub const MAX_JOINTS: usize = 7;
/// The most supplies one bench holds.
pub const MAX_SUPPLIES: usize = 8;

/// One wire's supply (index into `supplies`) and output (1 or 2), as written.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct WireEntry {
    supply: usize,
    output: u8,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    sma_b: WireEntry,
    sma_r: WireEntry,
    axis: Option<PathBuf>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    supplies: Vec<String>,
    tracker: String,
    chain: Vec<u8>,
    joint: Vec<JointEntry>,
}

/// A bench description, checked: every port named once, every wire on an
/// output of its own, one coil per joint plus the base.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchDescription {
    supplies: Vec<String>,
    tracker: String,
    chain: Vec<u8>,
    wires: Vec<[WireOutput; 2]>,
    axes: Vec<Option<PathBuf>>,
}

/// Why a bench description cannot be used; the message names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DescriptionError {
    /// Not TOML of this shape (a missing or unknown key, a wrong type).
    #[error("{0}")]
    Syntax(String),
    /// Not 1 to [`MAX_JOINTS`] joints.
    #[error("`joint`: 1 to 7 joints, not {0}")]
    JointCount(usize),
    /// Not 1 to [`MAX_SUPPLIES`] supplies.
    #[error("`supplies`: 1 to 8 ports, not {0}")]
    SupplyCount(usize),
    /// Not one handle per joint plus the base.
    #[error("`chain`: {handles} handles for {joints} joints (a base, then one tip per joint)")]
    ChainLength {
        /// Handles given.
        handles: usize,
        /// Joints described.
        joints: usize,
    },
    /// A coil handle listed twice.
    #[error("`chain`: handle {0:#04x} twice")]
    HandleTwice(u8),
    /// An output that is neither 1 nor 2.
    #[error("joint {joint}: `{wire}.output` is 1 or 2, not {output}")]
    NoSuchOutput {
        /// The joint, from 1.
        joint: usize,
        /// `sma_b` or `sma_r`.
        wire: &'static str,
        /// The output given.
        output: u8,
    },
    /// The wires' map breaks the supply bank's rules.
    #[error(transparent)]
    WireMap(#[from] WireMapError),
    /// One device named twice (two names may be one file: a
    /// `/dev/serial/by-id/…` link and its `/dev/ttyUSB…`).
    #[error("`{field}`: {port} is the device {earlier} already names; each supply and the tracker need their own port")]
    SameDevice {
        /// `supplies` or `tracker`.
        field: &'static str,
        /// The second name.
        port: String,
        /// The first name of that device.
        earlier: String,
    },
}

impl BenchDescription {
    /// Parses and checks a description's text; relative axis paths are
    /// taken from `dir` (the description file's directory).
    pub fn from_toml(text: &str, dir: &Path) -> Result<Self, DescriptionError> {
        let raw: Raw = toml::from_str(text).map_err(|e| DescriptionError::Syntax(e.to_string()))?;
        let joints = raw.joint.len();
        if !(1..=MAX_JOINTS).contains(&joints) {
            return Err(DescriptionError::JointCount(joints));
        }
        if raw.supplies.is_empty() || raw.supplies.len() > MAX_SUPPLIES {
            return Err(DescriptionError::SupplyCount(raw.supplies.len()));
        }
        if raw.chain.len() != joints + 1 {
            return Err(DescriptionError::ChainLength {
                handles: raw.chain.len(),
                joints,
            });
        }
        for (i, h) in raw.chain.iter().enumerate() {
            if raw.chain.get(..i).is_some_and(|seen| seen.contains(h)) {
                return Err(DescriptionError::HandleTwice(*h));
            }
        }
        let wires = wire_map(&raw)?;
        // The rules across wires are the supply bank's own, checked before any port opens.
        check_wire_map(&wires, raw.supplies.len())?;
        distinct_devices(&raw.supplies, &raw.tracker)?;
        Ok(Self {
            axes: raw
                .joint
                .iter()
                .map(|j| j.axis.as_ref().map(|p| dir.join(p)))
                .collect(),
            supplies: raw.supplies,
            tracker: raw.tracker,
            chain: raw.chain,
            wires,
        })
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.wires.len()
    }

    /// The supplies' serial ports, in the order the wire map indexes them.
    pub fn supplies(&self) -> &[String] {
        &self.supplies
    }

    /// The tracker's serial port.
    pub fn tracker(&self) -> &str {
        &self.tracker
    }

    /// The tracker's port handles from the base outwards (joints + 1).
    pub fn chain(&self) -> &[u8] {
        &self.chain
    }

    /// Every joint's (SMA_B, SMA_R) outputs.
    pub fn wires(&self) -> &[[WireOutput; 2]] {
        &self.wires
    }

    /// Every joint's axis file, if it names one (relative paths joined to
    /// the description's directory).
    pub fn axis_paths(&self) -> &[Option<PathBuf>] {
        &self.axes
    }
}

/// Every joint's (SMA_B, SMA_R) outputs, each named output checked (the
/// supplies and outputs across wires are [`check_wire_map`]'s).
fn wire_map(raw: &Raw) -> Result<Vec<[WireOutput; 2]>, DescriptionError> {
    let mut wires = Vec::with_capacity(raw.joint.len());
    for (j, entry) in raw.joint.iter().enumerate() {
        let wire = |name: &'static str, w: WireEntry| {
            let output = match w.output {
                1 => Output::One,
                2 => Output::Two,
                output => {
                    return Err(DescriptionError::NoSuchOutput {
                        joint: j + 1,
                        wire: name,
                        output,
                    })
                }
            };
            Ok(WireOutput {
                supply: w.supply,
                output,
            })
        };
        wires.push([wire("sma_b", entry.sma_b)?, wire("sma_r", entry.sma_r)?]);
    }
    Ok(wires)
}

/// Each supply and the tracker on a device of its own: one device under two
/// names would put two joints' wires on the same outputs (or the supply's
/// commands on the tracker's line).
fn distinct_devices(supplies: &[String], tracker: &str) -> Result<(), DescriptionError> {
    let ports: Vec<(&'static str, &str)> = supplies
        .iter()
        .map(|p| ("supplies", p.as_str()))
        .chain([("tracker", tracker)])
        .collect();
    for (i, &(field, port)) in ports.iter().enumerate() {
        let earlier = ports.get(..i).unwrap_or_default();
        if let Some((_, earlier)) = earlier.iter().find(|(_, e)| same_device(e, port)) {
            return Err(DescriptionError::SameDevice {
                field,
                port: port.to_owned(),
                earlier: (*earlier).to_owned(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{BenchDescription, DescriptionError};
    use crate::bench::io::WireMapError;
    use std::path::Path;

    const TWO_JOINTS: &str = r#"
supplies = ["/dev/null-a", "/dev/null-b"]
tracker = "/dev/null-t"
chain = [10, 11, 12]
[[joint]]
sma_b = { supply = 0, output = 1 }
sma_r = { supply = 0, output = 2 }
axis = "axis-1.toml"
[[joint]]
sma_b = { supply = 1, output = 1 }
sma_r = { supply = 1, output = 2 }
"#;

    fn parse(text: &str) -> Result<BenchDescription, DescriptionError> {
        BenchDescription::from_toml(text, Path::new("/bench"))
    }

    #[test]
    fn a_two_joint_bench_reads_whole() {
        let b = parse(TWO_JOINTS).expect("valid");
        assert_eq!(b.joints(), 2);
        assert_eq!(b.chain(), &[10, 11, 12]);
        assert_eq!(b.supplies().len(), 2);
        assert_eq!(b.tracker(), "/dev/null-t");
        assert_eq!(b.wires()[1][0].supply, 1);
        assert_eq!(
            b.axis_paths(),
            &[Some(Path::new("/bench/axis-1.toml").to_path_buf()), None]
        );
    }

    #[test]
    fn each_broken_rule_is_its_own_error() {
        type Case = (&'static str, &'static str, fn(&DescriptionError) -> bool);
        let cases: [Case; 7] = [
            ("chain = [10, 11, 12]", "chain = [10, 11]", |e| {
                matches!(
                    e,
                    DescriptionError::ChainLength {
                        handles: 2,
                        joints: 2
                    }
                )
            }),
            ("chain = [10, 11, 12]", "chain = [10, 11, 10]", |e| {
                matches!(e, DescriptionError::HandleTwice(10))
            }),
            ("supply = 1, output = 2", "supply = 1, output = 3", |e| {
                matches!(
                    e,
                    DescriptionError::NoSuchOutput {
                        joint: 2,
                        wire: "sma_r",
                        output: 3
                    }
                )
            }),
            ("sma_b = { supply = 1", "sma_b = { supply = 2", |e| {
                matches!(
                    e,
                    DescriptionError::WireMap(WireMapError::NoSuchSupply {
                        joint: 2,
                        wire: "sma_b",
                        supply: 2,
                        ..
                    })
                ) && e.to_string().contains("`sma_b.supply` 2 does not exist")
            }),
            ("supply = 1, output = 2", "supply = 1, output = 1", |e| {
                matches!(
                    e,
                    DescriptionError::WireMap(WireMapError::OutputTwice { joint: 2, .. })
                )
            }),
            (
                "tracker = \"/dev/null-t\"",
                "tracker = \"/dev/null-b\"",
                |e| {
                    matches!(
                        e,
                        DescriptionError::SameDevice {
                            field: "tracker",
                            ..
                        }
                    )
                },
            ),
            (
                "chain = [10, 11, 12]",
                "chain = [10, 11, 12]\nspeed = 2",
                |e| matches!(e, DescriptionError::Syntax(m) if m.contains("speed")),
            ),
        ];
        for (from, to, expected) in cases {
            let text = TWO_JOINTS.replacen(from, to, 1);
            let e = parse(&text).expect_err(to);
            assert!(expected(&e), "{to}: {e:?}");
        }
    }
}
