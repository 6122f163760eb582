//! Properties of the kinematics crate: round trips, identities, Jacobians and error paths.

#[allow(unsafe_code)] // the counting allocator of the no-allocation test
mod allocation;
mod arm;
mod capsule;
mod chain;
mod chain_errors;
mod geometries;
mod planar_chain;
mod wrist_arm;

use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

/// A point of the default workspace.
pub fn workspace_point() -> impl Strategy<Value = Point3<f64>> {
    (0.3..=0.7f64, -0.35..=0.35f64, 0.0..=0.2f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

/// A unit vector uniform on the sphere.
pub fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..=1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}
