//! The results files of a finished run as the command line writes them: `metrics.csv`,
//! `learner.json` and `summary.json` (the experiment crate's summary and the keys of the process:
//! wall time, threads).

use std::path::Path;

use experiment::{Experiment, ExperimentConfig, RunReport};

use crate::Failure;
use crate::experiment::LEARNER_FILE;
use crate::files::write_atomic_all;

/// Writes `metrics.csv`, `summary.json` and (if the report has the learner) `learner.json` of a
/// finished run into `out`, each atomically, flushed to disk together.
pub(crate) fn write_results(
    out: &Path,
    experiment: &Experiment,
    report: &RunReport,
    wall: WallTime,
    threads: usize,
) -> Result<(), Failure> {
    let metrics = experiment::metrics_csv(report);
    let summary = summary_json(experiment.config(), report, wall, threads)?;
    let learner = match &report.learner {
        Some(state) => Some(
            serde_json::to_string(&experiment::SavedLearner::new(experiment, state.clone()))
                .map_err(|e| Failure::Other(format!("{LEARNER_FILE}: {e}")))?,
        ),
        None => None,
    };
    let paths = [out.join("metrics.csv"), out.join("summary.json"), out.join(LEARNER_FILE)];
    let mut files = vec![(paths[0].as_path(), metrics.as_bytes()), (paths[1].as_path(), summary.as_bytes())];
    if let Some(text) = &learner {
        files.push((paths[2].as_path(), text.as_bytes()));
    }
    write_atomic_all(&files)
}

/// The wall time of a run: this process's part and the parts before it (a resumed run).
#[derive(Clone, Copy, Debug)]
pub(crate) struct WallTime {
    /// Seconds of this process's part.
    pub this_part: f64,
    /// Seconds of the parts before it, as the checkpoint carried them.
    pub earlier: f64,
}

impl WallTime {
    /// Seconds of the whole run.
    pub fn total(self) -> f64 {
        self.this_part + self.earlier
    }
}

pub(crate) fn summary_json(
    config: &ExperimentConfig,
    report: &RunReport,
    wall: WallTime,
    threads: usize,
) -> Result<String, Failure> {
    let mut value = experiment::summary(config, report);
    value["wall_time_s"] = wall.total().into();
    value["wall_time_earlier_parts_s"] = wall.earlier.into();
    value["threads"] = threads.into();
    serde_json::to_string_pretty(&value).map_err(|e| Failure::Other(format!("summary.json: {e}")))
}
