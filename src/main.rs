//! The `smartjoint` command line. Its subcommands arrive with the simulated
//! rig and the hardware drivers; today it only reports what exists.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("--version" | "-V") => {
            println!("smartjoint {}", env!("CARGO_PKG_VERSION"));
            ExitCode::SUCCESS
        }
        None | Some("--help" | "-h") => {
            println!("{}", USAGE);
            ExitCode::SUCCESS
        }
        Some(cmd @ ("thesis" | "simulate" | "rig" | "run" | "emulate")) => {
            eprintln!(
                "smartjoint: `{cmd}` is not built yet: the controller core exists, \
                 the simulated rig and the drivers do not (see README.md)"
            );
            ExitCode::from(2)
        }
        Some(other) => {
            eprintln!("smartjoint: unknown command `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

const USAGE: &str = "usage: smartjoint <command>

commands (planned; none is built yet):
  thesis     re-run every thesis experiment on the simulated rig
  simulate   run one scenario
  rig        run the full stack over emulated devices
  run        drive the real bench
  emulate    start a device emulator";
