//! `cargo xtask`: the project's command line. Each subcommand is a struct with its own `run`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Visuomotor's experiments and tools.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Write the arm (with gripper, or without for chapter 11) as a URDF file.
    Urdf(Urdf),
}

/// `cargo xtask urdf --out arm.urdf`.
#[derive(Debug, clap::Args)]
struct Urdf {
    /// Where to write the URDF document.
    #[arg(long, default_value = "arm.urdf")]
    out: PathBuf,
    /// Export the chapter-11 arm without gripper.
    #[arg(long)]
    no_gripper: bool,
    /// The robot's name in the document.
    #[arg(long, default_value = "visuomotor_arm")]
    name: String,
}

impl Urdf {
    fn run(&self) -> Result<(), String> {
        let text = if self.no_gripper {
            kinematics::WristArm::default().to_urdf(&self.name)
        } else {
            kinematics::Arm::default().to_urdf(&self.name)
        };
        write_atomic(&self.out, text.as_bytes())?;
        eprintln!("wrote {}", self.out.display());
        Ok(())
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it into place, so that an
/// interrupted write never leaves a truncated file.
fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<(), String> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Urdf(cmd) => cmd.run(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
