//! The stereo rig at work: a point's image in both cameras, a bar's signal `(u, x)` with its
//! special end chosen by the larger image y in camera 2, the signal `(v, y)` of a gripper's two
//! lights, and the same through noisy cameras with a pixel grid.
//!
//! Run with `cargo run --release -p visuomotor-stereo --example project`.

use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use stereo::{CameraSpec, StereoRig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rig = StereoRig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let centre = Point3::new(0.5, 0.0, 0.1);
    println!("the workspace centre in cameras 1 and 2: {:.4?}", rig.project(&centre)?.as_slice());
    // A bar of length 0.1 along a tilted axis: its signal either way round is the same.
    let centre = Point3::new(0.6, 0.2, 0.05);
    let axis = Vector3::new(0.6, 0.0, 0.8);
    let bar = rig.observe_cylinder(&centre, &axis, 0.1, &mut rng)?;
    let flipped = rig.observe_cylinder(&centre, &-axis, 0.1, &mut rng)?;
    println!("a bar at (0.6, 0.2, 0.05): u = {:.4?}", bar.position.as_slice());
    println!(
        "                        x = {:.4?} (unit length {:.3})",
        bar.orientation.as_slice(),
        bar.orientation.norm()
    );
    println!("the axis reversed gives the same signal: {}", bar == flipped);
    // A gripper at the same place, its lights 0.025 either side along a normal parallel to the
    // bar: seen as the bar is, up to the order of the lights.
    let lights = [centre + 0.05 * axis, centre - 0.05 * axis];
    let gripper = rig.observe_gripper(&centre, &lights, &mut rng)?;
    println!(
        "a gripper with its lights along the bar: y = {:.4?} (= +-x: {})",
        gripper.orientation.as_slice(),
        (gripper.orientation - bar.orientation).norm() < 1e-12
            || (gripper.orientation + bar.orientation).norm() < 1e-12
    );
    // Real cameras: Gaussian noise of 0.003 image units, a pixel pitch of 0.005.
    let noisy: [CameraSpec; 2] =
        StereoRig::default_specs().map(|s| CameraSpec { noise_sigma: 0.003, pixel_pitch: Some(0.005), ..s });
    let noisy = StereoRig::from_specs(&noisy).map_err(|(i, e)| format!("camera {i}: {e}"))?;
    for _ in 0..3 {
        let seen = noisy.observe_cylinder(&centre, &axis, 0.1, &mut rng)?;
        println!("through noisy cameras: u = {:.4?}", seen.position.as_slice());
    }
    // A point behind camera 1 is an error, not a NaN.
    match rig.project(&Point3::new(0.5, -2.0, 0.7)) {
        Err(e) => println!("a point behind camera 1: {e}"),
        Ok(v) => println!("a point behind camera 1: unexpectedly seen at {v:?}"),
    }
    Ok(())
}
