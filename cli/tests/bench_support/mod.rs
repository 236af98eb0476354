//! What the bench tests share: the real binary, its emulators on real
//! pseudo-terminals (each in its own process, as a user starts them), and
//! the checks of a safe ending. Each test file uses part of it.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_smartjoint"))
}

/// The bench loop keeps real time: one test at a time keeps the machine quiet enough.
pub static SERIAL: Mutex<()> = Mutex::new(());

/// For the tests of stop requests: a deadline of 20 periods (1 s), so a busy
/// machine cannot turn the stop under test into a deadline fault. The
/// deadline tests keep the default policy (one period).
pub const GENEROUS: &[&str] = &["--max-late-periods", "20", "--max-overruns", "1000"];

pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smartjoint-bench-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// An emulator process: its pty path and every line it logged (`--log`).
pub struct Emulator {
    pub child: Child,
    pub path: String,
    pub log: Arc<Mutex<Vec<String>>>,
}

impl Emulator {
    pub fn start(args: &[&str]) -> Self {
        let mut child = bin()
            .arg("emulate")
            .arg("--log")
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("emulator starts");
        let mut path = String::new();
        BufReader::new(child.stdout.take().expect("stdout"))
            .read_line(&mut path)
            .expect("prints its path");
        assert!(
            path.starts_with("/dev/"),
            "emulate {args:?} printed {path:?}"
        );
        let log = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&log);
        let stderr = child.stderr.take().expect("stderr");
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                sink.lock().expect("log").push(line);
            }
        });
        Self {
            child,
            path: path.trim().to_string(),
            log,
        }
    }

    /// The supply's state after the last command it received (`OP1 1 OP2 0 …`).
    pub fn state(&self) -> String {
        let log = self.log.lock().expect("log");
        log.iter()
            .rev()
            .find_map(|l| l.split_once(" | ").map(|(_, s)| s.to_string()))
            .unwrap_or_default()
    }

    pub fn wait_for(&self, what: &str, pred: impl Fn(&str) -> bool) {
        let start = Instant::now();
        while !pred(&self.state()) {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "never saw {what}; last state {:?}",
                self.state()
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Asks the supply itself, over its serial line (once no other client holds it).
    pub fn query(&self, command: &str) -> String {
        let mut port = serialport::new(&self.path, 9600)
            .timeout(Duration::from_millis(50))
            .open_native()
            .expect("the supply's port is free again");
        port.write_all(format!("{command}\n").as_bytes())
            .expect("write");
        let start = Instant::now();
        let mut reply = Vec::new();
        let mut b = [0u8; 1];
        while !reply.ends_with(b"\n") && start.elapsed() < Duration::from_secs(5) {
            if let Ok(1) = port.read(&mut b) {
                reply.push(b[0]);
            }
        }
        String::from_utf8_lossy(&reply).trim().to_string()
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub fn heater_on(state: &str) -> bool {
    state.starts_with("OP1 1") || state.contains("OP2 1")
}

pub fn both_off(state: &str) -> bool {
    state.starts_with("OP1 0 OP2 0")
}

pub fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .arg(format!("-{sig}"))
        .arg(child.id().to_string())
        .status()
        .expect("kill runs")
        .success();
    assert!(ok, "kill -{sig}");
}

/// The process state letter from /proc (`T` while stopped).
pub fn proc_state(child: &Child) -> char {
    let stat = std::fs::read_to_string(format!("/proc/{}/stat", child.id())).unwrap_or_default();
    stat.rsplit_once(") ")
        .and_then(|(_, rest)| rest.chars().next())
        .unwrap_or('?')
}

pub fn wait_exit(mut child: Child) -> Output {
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the run did not end"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().expect("output")
}
