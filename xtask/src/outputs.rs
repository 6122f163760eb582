//! `summary.json` as the command line writes it: the experiment crate's summary and the keys of
//! the process (wall time, threads).

use experiment::{ExperimentConfig, RunReport};

use crate::Failure;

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
