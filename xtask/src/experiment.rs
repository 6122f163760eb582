//! `cargo xtask run CONFIG`: parse and check the experiment, run it, write its results.

use std::fmt::Write as _;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

use grasp::{Event, ExperimentConfig, RunReport};

use crate::Failure;
use crate::files::write_atomic;

/// `cargo xtask run [CONFIG] [--out DIR] [--seed N] [--steps N]`.
#[derive(Debug, clap::Args)]
pub struct Run {
    /// The experiment file.
    #[arg(default_value = "configs/chapter12.ron")]
    config: PathBuf,
    /// Results folder (default: results/NAME-seedN).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Seed of the network and the training cylinders, instead of the file's.
    #[arg(long)]
    seed: Option<u64>,
    /// Number of training steps, instead of the file's (the schedules then run over these).
    #[arg(long)]
    steps: Option<usize>,
    /// Write into an existing results folder.
    #[arg(long)]
    force: bool,
    /// Write no figures.
    #[arg(long)]
    no_figures: bool,
    /// Threads for the tests (default: every core); results are the same for any number.
    #[arg(long)]
    threads: Option<usize>,
}

/// Reads and checks an experiment file; errors name `path:line:col` (syntax, unknown fields,
/// wrong types) or `path: field: message` (semantic checks).
pub fn load_config(path: &Path) -> Result<ExperimentConfig, Failure> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
    let config: ExperimentConfig = ron::from_str(&text).map_err(|e| {
        Failure::Input(format!("{}:{}:{}: {}", path.display(), e.span.start.line, e.span.start.col, e.code))
    })?;
    config.validate().map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
    Ok(config)
}

impl Run {
    pub fn run(&self) -> Result<(), Failure> {
        let mut config = load_config(&self.config)?;
        if let Some(seed) = self.seed {
            config.seed = seed;
        }
        if let Some(steps) = self.steps {
            if steps == 0 {
                return Err(Failure::Input("--steps: must be at least 1".into()));
            }
            config.steps = steps;
            config.figures.snapshots.retain(|&s| s <= steps);
        }
        config.validate().map_err(|e| Failure::Input(format!("{}: {e}", self.config.display())))?;
        let out = self
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("results/{}-seed{}", config.name, config.seed)));
        if out.exists() && !self.force {
            return Err(Failure::Input(format!(
                "{}: results folder exists; pass --force to overwrite",
                out.display()
            )));
        }
        let progress = std::io::stderr().is_terminal();
        let start = Instant::now();
        let mut last_drawn = Instant::now();
        let threads =
            self.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
        if threads == 0 {
            return Err(Failure::Input("--threads: must be at least 1".into()));
        }
        let options = grasp::RunOptions { threads };
        let report = grasp::run_with_options(&config, &options, &mut |event| {
            if let Event::Step(step, steps) = event
                && progress
                && (last_drawn.elapsed().as_millis() > 100 || step == steps)
            {
                last_drawn = Instant::now();
                let width = 40;
                let filled = step * width / steps;
                eprint!("\r[{}{}] {step}/{steps}", "#".repeat(filled), " ".repeat(width - filled));
                if step == steps {
                    eprintln!();
                }
                let _ = std::io::stderr().flush();
            }
        })
        .map_err(|e| Failure::Input(format!("{}: {e}", self.config.display())))?;
        let wall = start.elapsed().as_secs_f64();
        std::fs::create_dir_all(&out).map_err(|e| Failure::Other(format!("{}: {e}", out.display())))?;
        write_atomic(&out.join("metrics.csv"), metrics_csv(&report).as_bytes())?;
        write_atomic(&out.join("summary.json"), summary_json(&config, &report, wall)?.as_bytes())?;
        if !self.no_figures {
            crate::figures::write_all(&out, &config, &report)?;
        }
        for g in &report.grasps {
            let st = &g.stats;
            eprintln!(
                "grasps ({:?}): success {:.1} %, collisions: transit {:.1} %, pre-grasp {:.1} %, approach {:.1} %; from below {:.1} %",
                st.approach,
                100.0 * st.success_rate,
                100.0 * st.transit_collision_rate,
                100.0 * st.pregrasp_collision_rate,
                100.0 * st.approach_collision_rate,
                100.0 * st.from_below_share
            );
        }
        let last = report.last();
        eprintln!(
            "{}: step {}: position error {:.5} m ({:.3} % of the workspace), orientation error {}; {wall:.2} s; results in {}",
            config.name,
            last.step,
            last.position_m,
            last.position_pct,
            last.orientation_deg.map_or("n/a".to_owned(), |o| format!("{o:.3} deg")),
            out.display()
        );
        Ok(())
    }
}

/// One row per test: step, errors, per-level quantisation errors.
fn metrics_csv(report: &RunReport) -> String {
    let depth = report.evaluations.first().map_or(0, |e| e.quantisation.len());
    let mut s =
        String::from("step,position_m,position_pct,orientation_deg,gross_position_m,gross_orientation_deg");
    for k in 0..depth {
        let _ = write!(s, ",quantisation_level{k}");
    }
    s.push_str(",failed\n");
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    for e in &report.evaluations {
        let _ = write!(
            s,
            "{},{},{},{},{},{}",
            e.step,
            e.position_m,
            e.position_pct,
            opt(e.orientation_deg),
            e.gross_position_m,
            opt(e.gross_orientation_deg)
        );
        for q in &e.quantisation {
            let _ = write!(s, ",{q}");
        }
        let _ = writeln!(s, ",{}", e.failed);
    }
    s
}

fn summary_json(config: &ExperimentConfig, report: &RunReport, wall: f64) -> Result<String, Failure> {
    let last = report.last();
    let value = serde_json::json!({
        "name": config.name,
        "seed": config.seed,
        "steps": config.steps,
        "final": {
            "step": last.step,
            "position_m": last.position_m,
            "position_pct_of_workspace": last.position_pct,
            "orientation_deg": last.orientation_deg,
            "gross_position_m": last.gross_position_m,
            "gross_orientation_deg": last.gross_orientation_deg,
            "quantisation": last.quantisation,
            "failed_tests": last.failed,
        },
        "skipped_training_cylinders": report.skipped_steps,
        "grasps": report.grasps.iter().map(|g| serde_json::json!({
            "stats": g.stats,
            "network_final_test": {
                "position_m": g.network.position_m,
                "position_pct_of_workspace": g.network.position_pct,
                "orientation_deg": g.network.orientation_deg,
            },
        })).collect::<Vec<_>>(),
        "wall_time_s": wall,
        "config": config,
    });
    serde_json::to_string_pretty(&value).map_err(|e| Failure::Other(format!("summary.json: {e}")))
}
