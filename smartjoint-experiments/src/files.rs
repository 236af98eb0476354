//! Result files that can be trusted. Each file is written under a temporary
//! name beside it and renamed into place, so a reader finds the old file or
//! the new one, never half of one; every error names the path.
//!
//! `smartjoint thesis` *owns* its output directory ([`OwnedDir`]): it removes
//! the files its previous run listed in the directory's manifest
//! (`.smartjoint-thesis`), `summary.json` first, and writes `summary.json`
//! last. A directory holding a `summary.json` therefore holds one complete
//! run; files it did not write (another command's) are left alone.
//!
//! Input files are read with a size limit ([`read_text`]): a path to an
//! endless device or a huge file is an error that says so, not a process
//! that exhausts the machine's memory.

use smartjoint_model::error::ModelError;
use std::path::{Path, PathBuf};

fn io_error(path: &Path, e: &std::io::Error) -> ModelError {
    ModelError::Io(format!("{}: {e}", path.display()))
}

/// The most a parameter, bench or axis file may hold, bytes (1 MiB; the
/// shipped ones hold 1–3 KiB).
pub const MAX_PARAMETER_FILE_BYTES: u64 = 1 << 20;

/// The UTF-8 text of `path`, refused when it holds more than `max_bytes`
/// or is not a regular file. A FIFO, a socket or a device (`/dev/zero`,
/// `/dev/stdin` on a terminal) is refused before it is opened: opening a FIFO
/// blocks until a writer comes, and reading one can block past any stop
/// signal. A regular file's length is checked before anything is read.
pub fn read_text(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    use std::io::Read;
    use std::os::unix::fs::FileTypeExt;
    let kind = std::fs::metadata(path)?.file_type();
    if !kind.is_file() {
        let what = if kind.is_fifo() {
            "a FIFO"
        } else if kind.is_socket() {
            "a socket"
        } else if kind.is_char_device() || kind.is_block_device() {
            "a device"
        } else {
            "a directory"
        };
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{what}, not a regular file: give a file (a FIFO or a device could block the command past a stop signal)"),
        ));
    }
    let too_large = || {
        let limit = if max_bytes >= 1 << 20 {
            format!("{} MiB", max_bytes >> 20)
        } else {
            format!("{max_bytes} bytes")
        };
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {limit}, the most this file may hold"),
        )
    };
    let file = std::fs::File::open(path)?;
    if file.metadata()?.len() > max_bytes {
        return Err(too_large());
    }
    let mut text = String::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_string(&mut text)?;
    if text.len() as u64 > max_bytes {
        return Err(too_large());
    }
    Ok(text)
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ModelError> {
    let name = path
        .file_name()
        .ok_or_else(|| ModelError::Io(format!("{}: not a file name", path.display())))?;
    let tmp = path.with_file_name(format!(".{}.tmp", name.to_string_lossy()));
    let written = std::fs::write(&tmp, bytes)
        .map_err(|e| io_error(path, &e))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| io_error(path, &e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Creates `dir` if needed and proves it takes a file, before any work is
/// done (a read-only or full directory is found in milliseconds, not after a
/// run). Paths in `files` that exist but are not files are refused too.
pub fn prepare_dir(dir: &Path, files: &[&str]) -> Result<(), ModelError> {
    // create_dir_all's own error for this case is a bare "File exists".
    if dir.symlink_metadata().is_ok() && !dir.is_dir() {
        return Err(ModelError::Io(format!(
            "{}: exists and is not a directory",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
    // One probe name per process and call: shards of a study share a directory.
    static PROBES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = PROBES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let probe = dir.join(format!(".smartjoint-write-test-{}-{n}", std::process::id()));
    let probed = std::fs::write(&probe, b"probe").and_then(|()| std::fs::remove_file(&probe));
    if let Err(e) = probed {
        // A full disk fails the write, not the create: the probe may exist.
        let _ = std::fs::remove_file(&probe);
        return Err(io_error(dir, &e));
    }
    for f in files {
        let p = dir.join(f);
        if p.exists() && !p.is_file() {
            return Err(ModelError::Io(format!(
                "{}: exists and is not a file",
                p.display()
            )));
        }
    }
    Ok(())
}

/// An output directory a command owns (see the module docs).
#[derive(Debug)]
pub struct OwnedDir {
    dir: PathBuf,
    written: Vec<String>,
}

/// The manifest: one file name per line, the files the last run wrote.
pub const MANIFEST: &str = ".smartjoint-thesis";
/// The file written last; its presence marks a complete run.
pub const COMPLETION_FILE: &str = "summary.json";

impl OwnedDir {
    /// Takes `dir`: checks it (see [`prepare_dir`]), then removes `summary.json`
    /// and every file the previous run's manifest lists.
    pub fn take(dir: &Path, files: &[&str]) -> Result<Self, ModelError> {
        prepare_dir(dir, files)?;
        let completion = dir.join(COMPLETION_FILE);
        if completion.is_file() {
            std::fs::remove_file(&completion).map_err(|e| io_error(&completion, &e))?;
        }
        let manifest = dir.join(MANIFEST);
        if let Ok(text) = read_text(&manifest, MAX_PARAMETER_FILE_BYTES) {
            for name in text.lines().filter(|l| is_plain_name(l)) {
                let stale = dir.join(name);
                if stale.is_file() {
                    std::fs::remove_file(&stale).map_err(|e| io_error(&stale, &e))?;
                }
            }
            std::fs::remove_file(&manifest).map_err(|e| io_error(&manifest, &e))?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            written: Vec::new(),
        })
    }

    /// The path of `name` in the directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Records `name` as written by this run (for the manifest).
    pub fn record(&mut self, name: &str) {
        self.written.push(name.to_string());
    }

    /// Writes `name` atomically and records it.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), ModelError> {
        write_atomic(&self.path(name), bytes)?;
        self.record(name);
        Ok(())
    }

    /// Writes the manifest, then the completion file last.
    pub fn finish(mut self, completion: &[u8]) -> Result<(), ModelError> {
        self.written.push(COMPLETION_FILE.to_string());
        let manifest = self.written.join("\n") + "\n";
        write_atomic(&self.path(MANIFEST), manifest.as_bytes())?;
        write_atomic(&self.path(COMPLETION_FILE), completion)
    }
}

/// A bare file name (no separator, not `.`/`..`): a manifest cannot point outside its directory.
fn is_plain_name(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains('/')
        && !name.contains('\\')
        && !name.contains('\0')
}
