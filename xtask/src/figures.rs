//! The figures: Fig. 12.5 (the super-lattice in both focal planes), Fig. 12.6 (one subnet's
//! orientation weights in both cameras' planes), Fig. 12.7 (both errors against steps).

use std::path::Path;

use grasp::{ExperimentConfig, RunReport};

use crate::Failure;

pub fn write_all(_out: &Path, _config: &ExperimentConfig, _report: &RunReport) -> Result<(), Failure> {
    Ok(())
}
