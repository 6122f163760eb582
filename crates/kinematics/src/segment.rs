//! Line segments: the axes of the capsules that make up the arm and the gripper.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// A straight segment between two points (the axis of a capsule).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// First end.
    pub start: Point3<f64>,
    /// Second end.
    pub end: Point3<f64>,
}

impl Segment {
    /// The segment from `start` to `end`.
    #[must_use]
    pub const fn new(start: Point3<f64>, end: Point3<f64>) -> Self {
        Self { start, end }
    }

    /// Length of the segment.
    #[must_use]
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }

    /// The point at parameter `s` in `[0, 1]` (0 is `start`, 1 is `end`).
    #[must_use]
    pub fn at(&self, s: f64) -> Point3<f64> {
        self.start + s * (self.end - self.start)
    }
}
