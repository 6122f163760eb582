//! `cargo xtask sweep FILE.ron` and `cargo xtask merge DIR...`: a grid over named config fields
//! times seeds, run in parallel on the local cores (each run deterministic, so the results do
//! not depend on the number of workers), or one shard of it (`--shard i/n`, for a cluster's job
//! array); the merge gathers the runs of one or several folders into `sweep.csv`, the mean,
//! standard deviation, minimum and maximum of every final figure per grid cell.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use experiment::{ExperimentConfig, LoadError};
use serde::{Deserialize, Serialize};

use crate::Failure;
use crate::files::write_atomic;

mod grid;
mod merge;

use grid::{cells, set_path, shard};

use merge::merge;

/// The sweep file: an experiment, the seeds and the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The experiment file, relative to the working directory.
    pub config: PathBuf,
    /// First and last seed (inclusive).
    pub seeds: (u64, u64),
    /// The axes of the grid; the cells are every combination of one value per axis.
    pub grid: Vec<Axis>,
}

/// One axis of the grid: the config fields set together (`network.cutoff`,
/// `world.cameras[0].noise_sigma`) and the values they take.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Field paths in the experiment file, dots between names and `[i]` for list entries.
    pub fields: Vec<String>,
    /// The values, as they would be written in the experiment file.
    pub values: Vec<ron::Value>,
}

/// The most runs a sweep may hold.
const MAX_RUNS: usize = 100_000;

/// The largest sweep file read (RON text).
const MAX_SWEEP_FILE_BYTES: u64 = 4 << 20;

/// `cargo xtask sweep FILE [--out DIR] [--shard i/n] [--jobs N]`.
#[derive(Debug, clap::Args)]
pub struct Sweep {
    /// The sweep file.
    file: PathBuf,
    /// Results folder (default: results/sweep-NAME, NAME the file's stem).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only part i of n (0 <= i < n): the runs whose index leaves remainder i modulo n.
    #[arg(long, value_name = "i/n")]
    shard: Option<String>,
    /// Runs at a time (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// The longest this sweep (or shard) may be estimated to take on its workers, in seconds
    /// (each run's estimate is as pessimistic as `run`'s); raise it for large sweeps, or split
    /// them with --shard.
    #[arg(long, value_name = "SECONDS", default_value_t = SWEEP_SECONDS)]
    time_budget: f64,
}

/// The default bound on a sweep's estimated time: an hour.
const SWEEP_SECONDS: f64 = 3600.0;

/// `cargo xtask merge DIR... --out DIR`.
#[derive(Debug, clap::Args)]
pub struct Merge {
    /// Sweep folders (shards of one sweep).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where `sweep.csv` and `sweep.json` go.
    #[arg(long)]
    out: PathBuf,
}

/// One run's result, as a sweep folder keeps it (`runs/cellC-seedS.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunResult {
    cell: usize,
    seed: u64,
    /// The cell's settings, `field = value` in file syntax.
    settings: Vec<String>,
    /// Every final figure of the run, by name.
    figures: BTreeMap<String, f64>,
}

/// A sweep file read and checked: the file, its experiment, its cells, and the most memory a
/// run of a cell is estimated to take.
struct Checked {
    file: SweepFile,
    base: ExperimentConfig,
    cells: Vec<Vec<usize>>,
    memory_bytes: f64,
    /// The estimated seconds of a run of each cell.
    seconds: Vec<f64>,
}

impl SweepFile {
    /// Checks the grid's size before any cell is made: seeds in order, axes of at least one
    /// field and one value, and at most [`MAX_RUNS`] runs (cells times seeds). `path` names the
    /// file in messages. The number of runs.
    fn check_size(&self, path: &Path) -> Result<u64, Failure> {
        if self.seeds.0 > self.seeds.1 {
            return Err(Failure::Input(format!(
                "{}: seeds: {:?} is not in order",
                path.display(),
                self.seeds
            )));
        }
        for (k, axis) in self.grid.iter().enumerate() {
            if axis.fields.is_empty() || axis.values.is_empty() {
                return Err(Failure::Input(format!(
                    "{}: grid[{k}] needs at least one field and one value",
                    path.display()
                )));
            }
        }
        let cells = self.grid.iter().fold(1u64, |n, axis| n.saturating_mul(axis.values.len() as u64));
        let seeds = (self.seeds.1 - self.seeds.0).saturating_add(1);
        let runs = cells.saturating_mul(seeds);
        if runs > MAX_RUNS as u64 {
            let field = if seeds > MAX_RUNS as u64 { "seeds" } else { "grid" };
            return Err(Failure::Input(format!(
                "{}: {field}: {cells} cells x {seeds} seeds is more than the limit of {MAX_RUNS} runs",
                path.display(),
            )));
        }
        Ok(runs)
    }

    /// Reads and checks a sweep file: as [`SweepFile::check_size`], and every cell a valid
    /// experiment. A file larger than [`MAX_SWEEP_FILE_BYTES`] is not read.
    fn read(path: &Path) -> Result<Checked, Failure> {
        let text = crate::report::read_at_most(path, MAX_SWEEP_FILE_BYTES)?;
        let file: Self = ron::from_str(&text).map_err(|e| {
            Failure::Input(format!(
                "{}:{}:{}: {}",
                path.display(),
                e.span.start.line,
                e.span.start.col,
                e.code
            ))
        })?;
        file.check_size(path)?;
        let base = crate::report::read::read_config(&file.config)?;
        let cells = cells(&file.grid);
        // Every cell checked (each run within the default budget) before anything runs.
        let mut memory_bytes: f64 = 0.0;
        let mut seconds = Vec::with_capacity(cells.len());
        for c in &cells {
            let config = file
                .cell_config(&base, c, file.seeds.0)
                .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
            let experiment = config.check().map_err(|e| {
                Failure::Input(format!("{}: {}", path.display(), LoadError::checked(&file.config, e)))
            })?;
            let config = experiment.config();
            let cost = experiment::limits::estimate(config, config.task.input_dim(), config.joints());
            memory_bytes = memory_bytes.max(cost.memory_bytes);
            seconds.push(cost.seconds);
        }
        Ok(Checked { file, base, cells, memory_bytes, seconds })
    }

    /// The experiment of a cell and a seed.
    fn cell_config(
        &self,
        base: &ExperimentConfig,
        cell: &[usize],
        seed: u64,
    ) -> Result<ExperimentConfig, String> {
        let mut value = serde_json::to_value(base).map_err(|e| e.to_string())?;
        for (axis, &v) in self.grid.iter().zip(cell) {
            let new = serde_json::to_value(&axis.values[v]).map_err(|e| e.to_string())?;
            for field in &axis.fields {
                set_path(&mut value, field, new.clone())?;
            }
        }
        let mut config: ExperimentConfig =
            serde_json::from_value(value).map_err(|e| format!("cell {cell:?}: {e}"))?;
        config.seed = seed;
        Ok(config)
    }

    /// `field = value` for each field of a cell.
    fn settings(&self, cell: &[usize]) -> Vec<String> {
        self.grid
            .iter()
            .zip(cell)
            .flat_map(|(axis, &v)| {
                let shown = ron::to_string(&axis.values[v]).unwrap_or_default();
                axis.fields.iter().map(move |f| format!("{f} = {shown}"))
            })
            .collect()
    }
}

/// The final figures of a run's report, by name.
fn figures(report: &experiment::RunReport) -> BTreeMap<String, f64> {
    let last = report.last();
    let mut f = BTreeMap::new();
    f.insert("position_m".into(), last.position_m);
    f.insert("position_pct_of_workspace".into(), last.position_pct);
    if let Some(o) = last.orientation_deg {
        f.insert("orientation_deg".into(), o);
    }
    f.insert("gross_position_m".into(), last.gross_position_m);
    if let Some(o) = last.gross_orientation_deg {
        f.insert("gross_orientation_deg".into(), o);
    }
    for c in &last.by_corrections {
        f.insert(format!("position_pct_k{}", c.corrections), c.position_pct_of_workspace);
        if let Some(o) = c.orientation_deg {
            f.insert(format!("orientation_deg_k{}", c.corrections), o);
        }
    }
    for g in &report.grasps {
        let name = format!("{:?}", g.stats.approach).to_lowercase();
        f.insert(format!("grasp_{name}_success_rate"), g.stats.success_rate);
        f.insert(format!("grasp_{name}_end_to_end_success_rate"), g.stats.end_to_end_success_rate);
    }
    f
}

impl Sweep {
    pub fn run(&self) -> Result<(), Failure> {
        if let Some(jobs) = self.jobs {
            experiment::limits::check_threads("--jobs", jobs).map_err(|e| Failure::Input(e.to_string()))?;
        }
        let (part, parts) = self.shard.as_deref().map_or(Ok((0, 1)), shard)?;
        let budget = experiment::limits::Budget::new("--time-budget", self.time_budget)
            .map_err(|e| Failure::Input(e.to_string()))?;
        let Checked { file, base, cells, memory_bytes, seconds } = SweepFile::read(&self.file)?;
        let all: Vec<(usize, u64)> =
            (0..cells.len()).flat_map(|c| (file.seeds.0..=file.seeds.1).map(move |s| (c, s))).collect();
        let mine: Vec<(usize, u64)> =
            all.iter().enumerate().filter(|(j, _)| j % parts == part).map(|(_, &r)| r).collect();
        // The runs at a time share the memory one experiment may take: the default is as many
        // as fit (at least one), more are refused.
        let fit = (experiment::limits::MAX_MEMORY_BYTES / memory_bytes.max(1.0)).floor().max(1.0) as usize;
        let jobs = match self.jobs {
            Some(jobs) if jobs.min(mine.len()) > fit => {
                let gib = |bytes: f64| bytes / 1024f64.powi(3);
                return Err(Failure::Input(format!(
                    "--jobs: {} runs at a time are estimated to need {:.3} GiB (up to {:.3} GiB a run), more than the limit of {:.0} GiB; at most {fit} fit",
                    jobs.min(mine.len()),
                    gib(jobs.min(mine.len()) as f64 * memory_bytes),
                    gib(memory_bytes),
                    gib(experiment::limits::MAX_MEMORY_BYTES)
                )));
            }
            Some(jobs) => jobs,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()).min(fit),
        };
        // The whole shard's time, its runs shared among the workers.
        let workers = jobs.min(mine.len()).max(1);
        let total = mine.iter().map(|&(c, _)| seconds[c]).sum::<f64>() / workers as f64;
        if total > budget.seconds {
            return Err(Failure::Input(format!(
                "--time-budget: {} runs on {workers} workers are estimated to take {total:.0} s, more than the budget of {} s; raise --time-budget, or split the sweep with --shard",
                mine.len(),
                budget.seconds
            )));
        }
        let stem = self.file.file_stem().map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        let out = self.out.clone().unwrap_or_else(|| PathBuf::from(format!("results/sweep-{stem}")));
        let runs_dir = out.join("runs");
        std::fs::create_dir_all(&runs_dir)
            .map_err(|e| Failure::Other(format!("{}: {e}", runs_dir.display())))?;
        let sweep_text = serde_json::to_string_pretty(&file).map_err(|e| Failure::Other(e.to_string()))?;
        write_atomic(&out.join("sweep.json"), sweep_text.as_bytes())?;
        eprintln!(
            "sweep {}: {} cells x {} seeds = {} runs; this shard {part}/{parts}: {} runs on {jobs} workers",
            self.file.display(),
            cells.len(),
            file.seeds.1 - file.seeds.0 + 1,
            all.len(),
            mine.len()
        );
        let next = AtomicUsize::new(0);
        let failure: Mutex<Option<Failure>> = Mutex::new(None);
        std::thread::scope(|scope| {
            for _ in 0..jobs.min(mine.len().max(1)) {
                scope.spawn(|| {
                    loop {
                        let j = next.fetch_add(1, Ordering::SeqCst);
                        let Some(&(cell, seed)) = mine.get(j) else { break };
                        if failure.lock().map(|f| f.is_some()).unwrap_or(true) {
                            break;
                        }
                        if let Err(e) = one_run(&file, &base, &cells[cell], cell, seed, &runs_dir)
                            && let Ok(mut f) = failure.lock()
                        {
                            f.get_or_insert(e);
                        }
                    }
                });
            }
        });
        if let Some(e) = failure.into_inner().ok().flatten() {
            return Err(e);
        }
        if parts == 1 {
            merge(std::slice::from_ref(&out), &out)?;
            eprintln!("results in {}", out.join("sweep.csv").display());
        } else {
            eprintln!("shard done; merge the shards with: cargo xtask merge DIR... --out DIR");
        }
        Ok(())
    }
}

/// One run of a sweep, its result written to `runs/cellC-seedS.json`.
fn one_run(
    file: &SweepFile,
    base: &ExperimentConfig,
    cell: &[usize],
    index: usize,
    seed: u64,
    runs: &Path,
) -> Result<(), Failure> {
    let config = file.cell_config(base, cell, seed).map_err(Failure::Input)?;
    let experiment = config.check().map_err(|e| Failure::Input(e.to_string()))?;
    let report = experiment::run(&experiment, &mut |_| {})
        .map_err(|e| Failure::Other(format!("cell {index} seed {seed}: {e}")))?;
    let result = RunResult { cell: index, seed, settings: file.settings(cell), figures: figures(&report) };
    let text = serde_json::to_string_pretty(&result).map_err(|e| Failure::Other(e.to_string()))?;
    write_atomic(&runs.join(format!("cell{index}-seed{seed}.json")), text.as_bytes())
}
