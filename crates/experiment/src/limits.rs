//! What a checked experiment may cost: estimates of its memory and its time, from the sizes in
//! the config, and the limits past which [`crate::ExperimentConfig::check`] refuses it, so that
//! every experiment that checks runs to its end in bounded memory and time.
//!
//! The estimates are deliberately pessimistic (measured costs on a 2-core development machine
//! times about four): chapter 12 is estimated at 0.6 s and takes 0.1 s.

use local_linear_map::{ConfigError, ControllerParams};

use crate::ExperimentConfig;

/// The most memory an experiment is estimated to take: 2 GiB.
pub const MAX_MEMORY_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;

/// The most time an experiment is estimated to take: 60 s.
pub const MAX_SECONDS: f64 = 60.0;

/// The budget a checked experiment must fit: by default [`MAX_MEMORY_BYTES`] and
/// [`MAX_SECONDS`]; a long run may be given more time (memory stays bounded).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Estimated seconds allowed.
    pub seconds: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Self { seconds: MAX_SECONDS }
    }
}

/// Most test cylinders.
pub const MAX_TEST_CYLINDERS: usize = 1_000_000;

/// Most corrective moves in a test.
pub const MAX_CORRECTIONS: usize = 1000;

/// The most entries of `evaluation.report_corrections`.
pub const MAX_REPORTED_CORRECTIONS: usize = 16;

/// Most approach moves of a grasp.
pub const MAX_APPROACH_MOVES: usize = 1000;

/// Most snapshots of the network for the figures (each is drawn and rasterised).
pub const MAX_SNAPSHOTS: usize = 20;

/// Longest experiment name.
pub const MAX_NAME_LEN: usize = 64;

/// Time per value touched in a training step (weights searched and adapted, outputs and
/// matrices adapted), seconds.
const SECONDS_PER_VALUE: f64 = 0.5e-9;
/// Time per observation (forward kinematics and projection), seconds.
const SECONDS_PER_OBSERVATION: f64 = 1e-6;
/// Time per posture of a path check (six capsule distances), seconds.
const SECONDS_PER_PATH_CHECK: f64 = 0.5e-6;
/// Postures a typical path check looks at per metre of arm motion per resolution.
const TYPICAL_PATH_METRES: f64 = 1.5;

/// What an experiment is estimated to cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// Bytes at the peak.
    pub memory_bytes: f64,
    /// Seconds on one core.
    pub seconds: f64,
    /// The field whose value drives the memory most.
    pub memory_driver: &'static str,
    /// The field whose value drives the time most: `steps`, or the calibration's postures
    /// when it outweighs the rest.
    pub time_driver: &'static str,
}

/// Estimates the cost of `config` (whose network and sizes have been checked), for signals of
/// dimension `input_dim` and `joints` joints.
#[must_use]
pub fn estimate(config: &ExperimentConfig, input_dim: usize, joints: usize) -> Cost {
    let c = controller_sizes(&config.controller_params());
    let e = &config.evaluation;
    let (inputs, joints) = (input_dim as f64, joints as f64);
    let leaf_values = c.leaves * (joints + joints * inputs);
    // The state lives in the learner, in a report's copy, in a checkpoint's (and its JSON text,
    // about 25 bytes a value) and in the copies of the tests under way beside training.
    let copies = 3.0 + crate::testing::MAX_PENDING_TESTS as f64;
    let state_bytes = (c.weight_values + leaf_values) * (8.0 * copies + 25.0);
    let scratch_bytes = c.nodes * 2.0 * 12.0 + c.leaves * 2.0 * 12.0;
    let snapshots = (config.figures.snapshots.len() + 1) as f64;
    let snapshot_bytes = snapshots * c.weight_values * (8.0 * 2.0 + 25.0);
    let cylinders = e.cylinders as f64;
    let tests = (config.steps / e.every.max(1)) as f64 + 2.0;
    // A trial's record is kept until its test is summed, for every test under way.
    let test_set_bytes =
        cylinders * (48.0 + 8.0 * inputs + 96.0 * (1.0 + crate::testing::MAX_PENDING_TESTS as f64));
    let results_bytes = tests * (96.0 + 8.0 * c.depth);
    let grasp = config.grasp.as_ref();
    let moves = grasp.map_or(0.0, |g| g.approach_moves().max(g.max_moves) as f64 + 3.0);
    let grasp_bytes = cylinders * moves * 8.0 * (joints + 6.0);
    let drivers = [
        (state_bytes + scratch_bytes, "network"),
        (snapshot_bytes, "figures.snapshots"),
        (test_set_bytes, "evaluation.cylinders"),
        (results_bytes, "steps"),
        (grasp_bytes, "grasp.max_moves"),
    ];
    let memory_bytes: f64 = drivers.iter().map(|d| d.0).sum();
    let memory_driver = drivers.iter().fold(drivers[0], |a, &b| if b.0 > a.0 { b } else { a }).1;
    let step = 2.0 * (c.weight_values + leaf_values) * SECONDS_PER_VALUE + 3.0 * SECONDS_PER_OBSERVATION;
    let trial =
        c.search_values * SECONDS_PER_VALUE + (e.test_corrections() as f64 + 2.0) * SECONDS_PER_OBSERVATION;
    let mut seconds = config.steps as f64 * step + tests * cylinders * trial;
    // A learned special-end rule: at worst every calibration move observes three points; the
    // fit is a 20x20 Newton step per observation.
    let calibration = match config.learner.special_end {
        grasp::SpecialEnd::Learned { postures } => {
            grasp::max_calibration_moves(postures) as f64 * 3.0 * SECONDS_PER_OBSERVATION
                + postures as f64 * 30.0 * 400.0 * SECONDS_PER_VALUE
        }
        grasp::SpecialEnd::Book => 0.0,
    };
    if let Some(g) = grasp {
        let checks = (TYPICAL_PATH_METRES / g.path_resolution).min(grasp::collision::MAX_PATH_CHECKS as f64);
        seconds += cylinders * moves * (checks * SECONDS_PER_PATH_CHECK + SECONDS_PER_OBSERVATION);
        if g.compare_direct {
            seconds += config.steps as f64 * step + tests * cylinders * trial;
        }
    }
    let time_driver = if calibration > seconds { "learner.special_end.postures" } else { "steps" };
    seconds += calibration;
    Cost { memory_bytes, seconds, memory_driver, time_driver }
}

/// Sizes of a controller's network.
struct Sizes {
    depth: f64,
    nodes: f64,
    leaves: f64,
    /// Weight values of all levels.
    weight_values: f64,
    /// Weight values a winner search looks at (one lattice per level).
    search_values: f64,
}

fn controller_sizes(params: &ControllerParams) -> Sizes {
    let (mut nodes, mut total, mut weight_values, mut search_values) = (1.0, 0.0, 0.0, 0.0);
    for level in &params.network.levels {
        let size: f64 = level.shape.iter().map(|&s| s as f64).product();
        let len = level.input.len() as f64;
        nodes *= size;
        total += nodes;
        weight_values += nodes * len;
        search_values += size * len;
    }
    Sizes {
        depth: params.network.levels.len() as f64,
        nodes: total,
        leaves: nodes,
        weight_values,
        search_values,
    }
}

/// Refuses an experiment estimated past [`MAX_MEMORY_BYTES`] or the budget's seconds, the
/// estimate in the message.
///
/// # Errors
/// At the field that drives the cost most (`network`, `steps`, `evaluation.cylinders`, ...)
/// for memory; `steps` (or `learner.special_end.postures`) for time.
pub fn check_cost(
    config: &ExperimentConfig,
    input_dim: usize,
    joints: usize,
    budget: Budget,
) -> Result<Cost, ConfigError> {
    let cost = estimate(config, input_dim, joints);
    if cost.memory_bytes.is_nan() || cost.memory_bytes > MAX_MEMORY_BYTES {
        return Err(ConfigError::new(
            cost.memory_driver,
            format!(
                "the experiment is estimated to need {:.3e} GiB (network, outputs, tests and their results, snapshots), more than the limit of {:.0} GiB",
                cost.memory_bytes / 1024f64.powi(3),
                MAX_MEMORY_BYTES / 1024f64.powi(3)
            ),
        ));
    }
    if cost.seconds.is_nan() || cost.seconds > budget.seconds {
        return Err(ConfigError::new(
            cost.time_driver,
            format!(
                "the experiment is estimated to take {:.3e} s (calibration, training steps, tests every evaluation.every steps, grasps), more than the limit of {} s (a longer run can be given a larger budget: `cargo xtask run --time-budget SECONDS`)",
                cost.seconds, budget.seconds
            ),
        ));
    }
    Ok(cost)
}
