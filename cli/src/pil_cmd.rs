//! `smartjoint pil`: processor-in-the-loop. Starts the PIL firmware under
//! qemu (`mps2-an386`, Cortex-M4F, instruction counting on), runs the
//! scenario's rig here with the controller on the emulated chip, runs the same
//! scenario with `JointController<f32>` on the host, and prints one JSON
//! object. `firmware/pil.sh` builds what it needs and calls this.

use crate::error::CliError;
use crate::output::json;
use smartjoint::experiments::pil::{self, FrameFault, Link, Local, Remote};
use smartjoint::experiments::scenario;
use std::io::{Read, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::Duration;

#[derive(clap::Args)]
pub struct Args {
    /// The PIL firmware (`firmware/target/thumbv7em-none-eabihf/release/pil`).
    #[arg(long)]
    elf: PathBuf,
    /// A scenario of one joint and one segment.
    #[arg(long, default_value = "sine-0.04")]
    scenario: String,
    /// The emulator.
    #[arg(long, default_value = "qemu-system-arm")]
    qemu: String,
    /// Seed of the sensors' noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How long a reply may take, ms (a late reply is a fault).
    #[arg(long, default_value_t = 5000, value_parser = clap::value_parser!(u64).range(1..=600_000))]
    deadline_ms: u64,
    /// Run without the preview (both ends), to see what it costs.
    #[arg(long)]
    no_preview: bool,
    /// Test hook: corrupt, lose or delay frame N (`corrupt:N`, `lose:N`, `delay:N`).
    #[arg(long, hide = true, value_parser = parse_fault)]
    fault: Option<(u16, FrameFault)>,
}

fn parse_fault(s: &str) -> Result<(u16, FrameFault), String> {
    let (kind, n) = s.split_once(':').ok_or("KIND:N")?;
    let n: u16 = n.parse().map_err(|_| "N: a frame number")?;
    let f = match kind {
        "corrupt" => FrameFault::Corrupt,
        "lose" => FrameFault::Lose,
        "delay" => FrameFault::Delay,
        _ => return Err("corrupt, lose or delay".into()),
    };
    Ok((n, f))
}

/// qemu's serial port on its stdin and stdout.
struct QemuLink {
    child: Child,
    stdin: ChildStdin,
    bytes: Receiver<Vec<u8>>,
    pending: std::collections::VecDeque<u8>,
}

impl QemuLink {
    fn start(qemu: &str, elf: &PathBuf) -> Result<Self, CliError> {
        let mut child = Command::new(qemu)
            .args([
                "-machine",
                "mps2-an386",
                "-cpu",
                "cortex-m4",
                "-display",
                "none",
                "-monitor",
                "none",
                "-serial",
                "stdio",
                "-semihosting-config",
                "enable=on,target=native",
                // One instruction per 2^5 ns of virtual time: SysTick counts instructions.
                "-icount",
                "shift=5",
                "-kernel",
            ])
            .arg(elf)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| CliError::Failed(format!("{qemu}: {e}")))?;
        let (Some(stdin), Some(mut stdout)) = (child.stdin.take(), child.stdout.take()) else {
            return Err(CliError::Failed("qemu: no pipes".into()));
        };
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = stdout.read(&mut buf) {
                if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                    break;
                }
            }
        });
        Ok(Self {
            child,
            stdin,
            bytes: rx,
            pending: Default::default(),
        })
    }
}

impl Link for QemuLink {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.stdin.write_all(bytes)?;
        self.stdin.flush()
    }
    fn receive(&mut self, timeout: Duration) -> std::io::Result<Option<u8>> {
        if let Some(b) = self.pending.pop_front() {
            return Ok(Some(b));
        }
        match self.bytes.recv_timeout(timeout) {
            Ok(chunk) => {
                self.pending.extend(chunk);
                Ok(self.pending.pop_front())
            }
            Err(RecvTimeoutError::Timeout) => Ok(None),
            Err(RecvTimeoutError::Disconnected) => Err(std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                "the emulator exited",
            )),
        }
    }
}

impl Drop for QemuLink {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Flash and static RAM of an ELF32 (little-endian) image, bytes: the
/// allocated sections that are loaded from the image (flash) and the
/// writable ones (RAM, .data counted in both).
fn sizes(elf: &[u8]) -> Option<(u64, u64)> {
    let u16_at = |o: usize| Some(u16::from_le_bytes([*elf.get(o)?, *elf.get(o + 1)?]));
    let u32_at = |o: usize| {
        Some(u32::from_le_bytes([
            *elf.get(o)?,
            *elf.get(o + 1)?,
            *elf.get(o + 2)?,
            *elf.get(o + 3)?,
        ]))
    };
    if elf.get(..5)? != b"\x7fELF\x01" {
        return None;
    }
    let shoff = u32_at(0x20)? as usize;
    let (shentsize, shnum) = (u16_at(0x2E)? as usize, u16_at(0x30)? as usize);
    let (mut flash, mut ram) = (0u64, 0u64);
    for i in 0..shnum {
        let h = shoff + i * shentsize;
        let (kind, flags, size) = (u32_at(h + 4)?, u32_at(h + 8)?, u64::from(u32_at(h + 20)?));
        const ALLOC: u32 = 2;
        const WRITE: u32 = 1;
        const NOBITS: u32 = 8;
        if flags & ALLOC == 0 {
            continue;
        }
        if kind != NOBITS {
            flash += size;
        }
        if flags & WRITE != 0 {
            ram += size;
        }
    }
    Some((flash, ram))
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mut sc = scenario::by_name(&args.scenario)?
        .ok_or_else(|| CliError::Usage(format!("no scenario `{}`", args.scenario)))?;
    sc.preview &= !args.no_preview;
    let image = std::fs::read(&args.elf)
        .map_err(|e| CliError::Usage(format!("--elf {}: {e}", args.elf.display())))?;
    let (flash, ram) = sizes(&image).ok_or_else(|| {
        CliError::Usage(format!("--elf {}: not an ELF32 image", args.elf.display()))
    })?;
    let cfg = pil::config(sc.interlock, sc.preview).map_err(|e| CliError::Usage(e.to_string()))?;
    let host = pil::run_loop(
        &sc,
        &mut Local(smartjoint::core::JointController::new(cfg)),
        false,
        args.seed,
    )
    .map_err(|e| CliError::Failed(e.to_string()))?;
    let link = QemuLink::start(&args.qemu, &args.elf)?;
    let mut remote = Remote::new(link, sc.interlock, sc.preview);
    remote.deadline = Duration::from_millis(args.deadline_ms);
    remote.fault = args.fault;
    let chip = pil::run_loop(&sc, &mut remote, true, args.seed)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    if let Some(f) = &chip.fault {
        return Err(CliError::Bench(format!(
            "pil: {f} (the rig's currents at 0 A from then on, after {} samples)",
            chip.samples
        )));
    }
    let stats = remote
        .finish(chip.samples)
        .map_err(|e| CliError::Bench(format!("pil: {e}")))?;
    let per_tick = stats.instructions_per_tick();
    json(&serde_json::json!({
        "scenario": sc.name,
        "target": "thumbv7em-none-eabihf",
        "machine": "mps2-an386",
        "preview": sc.preview,
        "samples": chip.samples,
        "rms_error_rad": chip.rms_error_rad,
        "host_rms_error_rad": host.rms_error_rad,
        "max_current_difference_a": chip.max_current_difference_a,
        "instructions_per_sample_mean": per_tick.map(|k| chip.mean_ticks * k),
        "instructions_per_sample_max": per_tick.map(|k| f64::from(chip.worst_ticks) * k),
        "stack_bytes_max": stats.stack_bytes,
        "flash_bytes": flash,
        "ram_bytes": ram,
    }))
}
