//! The tasks beyond the book's two arms, each in a file of its own: what its part of the
//! experiment file holds, its check, its [`Scene`](crate::Scene) (where targets come from,
//! what errors are measured against) and its plant. The training loop, the tests, the
//! checkpoints and the results are the same for every task. docs/tasks.md shows how to add one.

mod planar;
mod urdf;

pub use planar::{Limits, Links, MAX_PLANAR_LINKS, PlanarParams, PlanarPlant, PlanarScene, Region, Sensing};
pub use urdf::{UrdfParams, UrdfPlant, UrdfScene};

use grasp::World;
use local_linear_map::ConfigError;

use crate::{ExperimentConfig, Task};

/// A checked task's scenes, `(from_step, scene)` (one, from step 0: world changes apply to the
/// book's world only).
#[derive(Clone, Debug, PartialEq)]
pub enum Scenes {
    /// The book's tasks: the scenes are the experiment's worlds.
    Book,
    /// A planar arm.
    Planar(Vec<(usize, PlanarScene)>),
    /// A URDF chain.
    Urdf(Vec<(usize, UrdfScene)>),
}

/// Checks the part of `config` that only a task beyond the book's reads, in `world` (checked):
/// its own fields, and the book's features it does not have.
///
/// # Errors
/// The first problem, with its field path in the experiment file.
pub(crate) fn check_task(config: &ExperimentConfig, world: &World) -> Result<Scenes, ConfigError> {
    if config.task.is_book() {
        return Ok(Scenes::Book);
    }
    let kind = config.task.kind();
    if !config.changes.is_empty() {
        return Err(ConfigError::new(
            "changes",
            format!("world changes apply to the book's arms, not to a {kind} arm"),
        ));
    }
    let posture = &config.learner.initial_posture;
    Ok(match &config.task {
        Task::Planar(p) => Scenes::Planar(vec![(0, PlanarScene::check(p, world, posture)?)]),
        Task::Urdf(u) => Scenes::Urdf(vec![(0, UrdfScene::check(u, *world, posture)?)]),
        Task::Wrist | Task::Gripper => unreachable!("the book's tasks returned above"),
    })
}
