//! Fuzzes experiment-file parsing and validation: any text either loads or gives an error that
//! displays, never a panic; a file that loads prints back to RON and loads again to the same
//! experiment.

#![no_main]

use std::path::Path;

use experiment::Experiment;
use libfuzzer_sys::fuzz_target;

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
        }
        Err(e) => {
            let message = e.to_string();
            assert!(message.starts_with("fuzz.ron"), "{message}");
        }
    }
});
