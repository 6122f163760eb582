//! Fuzzes experiment files end to end: any text either loads or gives an error that displays,
//! never a panic; a file that loads prints back to RON and loads again to the same experiment;
//! and a loaded experiment, shortened to a few steps and a small test set, runs to its end
//! without a panic (run under libFuzzer's memory limit, `-rss_limit_mb`).

#![no_main]

use std::path::Path;

use experiment::{Experiment, run};
use libfuzzer_sys::fuzz_target;

/// Steps and test cylinders of the shortened run.
const STEPS: usize = 20;
const CYLINDERS: usize = 10;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz.ron");
    match Experiment::from_ron(text, path) {
        Ok(experiment) => {
            let config = experiment.config();
            let _ = experiment.subnet_index();
            let _ = config.network.hierarchy(config.task.input_dim());
            let again = ron::to_string(config).expect("a valid config serialises");
            let back = Experiment::from_ron(&again, path).expect("a printed config loads again");
            assert_eq!(back, experiment, "RON round trip");
            // Shortened, it must still check, and then run to its end.
            let mut short = config.clone();
            short.steps = short.steps.min(STEPS);
            short.evaluation.cylinders = short.evaluation.cylinders.min(CYLINDERS);
            short.figures.snapshots.retain(|&s| s <= short.steps);
            let short = short.check().expect("a shortened valid experiment is valid");
            // A run may fail (cylinders not seen) but never panic.
            let _ = run(&short, &mut |_| {});
        }
        Err(e) => {
            let message = e.to_string();
            assert!(message.starts_with("fuzz.ron"), "{message}");
        }
    }
});
