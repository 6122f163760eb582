//! `run_experiment`: an experiment file run as `cargo xtask run` runs it, without files written.

use std::path::Path;
use std::time::Instant;

use experiment::limits::Budget;
use experiment::{Control, Event, ExperimentConfig, LoadError, Outcome, RunOptions};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::{Signals, budget, guarded, read_text};

/// Runs the experiment file at `path` (with `seed` and `steps` instead of the file's, if given)
/// and returns `summary.json`'s text and `metrics.csv`'s, as `cargo xtask run` would write
/// them. The experiment must fit `time_budget` seconds by its estimate (default 60, as
/// `--time-budget`). The GIL is released while it runs; Ctrl-C stops it within about 50 ms
/// with `KeyboardInterrupt` (nothing is returned or written).
#[pyfunction]
#[pyo3(signature = (path, seed = None, steps = None, time_budget = None))]
pub fn run_experiment(
    py: Python<'_>,
    path: &str,
    seed: Option<u64>,
    steps: Option<usize>,
    time_budget: Option<f64>,
) -> PyResult<(String, String)> {
    let seconds = budget(time_budget)?;
    let file = Path::new(path);
    // Read here, so that a device or a pipe is refused before it is read.
    let text = read_text(path)?;
    let mut config =
        ExperimentConfig::parse(&text, file).map_err(|e| PyValueError::new_err(e.to_string()))?;
    drop(text);
    if let Some(seed) = seed {
        config.seed = seed;
    }
    if let Some(steps) = steps {
        if steps == 0 {
            return Err(PyValueError::new_err("steps: must be at least 1"));
        }
        config.steps = steps;
        config.figures.snapshots.retain(|&s| s <= steps);
    }
    let experiment = config.check_within(Budget { seconds }).map_err(|e| {
        // The command line's option, as this function names it.
        let text = LoadError::checked(file, e).to_string();
        PyValueError::new_err(text.replace("`cargo xtask run --time-budget SECONDS`", "time_budget=SECONDS"))
    })?;
    py.detach(|| {
        guarded(|| {
            let start = Instant::now();
            let options = RunOptions { threads: 1, checkpoint_every: None };
            let mut signals = Signals::new();
            let mut interrupted = None;
            // Once a signal handler has raised (Ctrl-C), every later question is answered
            // Stop: the run stops at the next step or phase that may stop it.
            let mut observer = |event: Event<'_>| {
                if interrupted.is_none()
                    && !matches!(event, Event::Checkpoint(..))
                    && let Err(e) = signals.poll()
                {
                    interrupted = Some(e);
                }
                if interrupted.is_some() { Control::Stop } else { Control::Continue }
            };
            let outcome = experiment::run_with_options(&experiment, &options, &mut observer)
                .map_err(|e| PyRuntimeError::new_err(format!("{path}: {e}")))?;
            if let Some(e) = interrupted {
                return Err(e);
            }
            let Outcome::Finished(report) = outcome else {
                return Err(PyRuntimeError::new_err(format!("{path}: the run stopped before its end")));
            };
            let mut summary = experiment::summary(experiment.config(), &report);
            summary["wall_time_s"] = start.elapsed().as_secs_f64().into();
            summary["wall_time_earlier_parts_s"] = 0.0.into();
            summary["threads"] = 1.into();
            let text =
                serde_json::to_string_pretty(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            Ok((text, experiment::metrics_csv(&report)))
        })
    })
}
