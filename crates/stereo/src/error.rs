//! Error types: cameras that cannot be built and observations that cannot be made.

use std::fmt;

/// A camera description that does not define a camera.
#[derive(Clone, Debug, PartialEq)]
pub enum CameraError {
    /// A value is NaN or infinite.
    NotFinite {
        /// Which value.
        field: &'static str,
    },
    /// The camera looks at its own position: no line of sight.
    TargetAtPosition,
    /// The up vector is (nearly) parallel to the line of sight.
    UpParallelToSight,
    /// The focal length is not positive.
    Focal {
        /// The value found.
        value: f64,
    },
    /// The pixel pitch is not positive.
    PixelPitch {
        /// The value found.
        value: f64,
    },
    /// The noise standard deviation is negative.
    NoiseSigma {
        /// The value found.
        value: f64,
    },
    /// Explicit camera axes that are not orthonormal.
    AxesNotOrthonormal {
        /// Largest deviation of `R R^T` from the identity.
        deviation: f64,
    },
}

impl fmt::Display for CameraError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite { field } => write!(f, "{field} is not finite"),
            Self::TargetAtPosition => write!(f, "camera target equals camera position"),
            Self::UpParallelToSight => write!(f, "up vector is parallel to the line of sight"),
            Self::Focal { value } => write!(f, "focal length {value} must be finite and positive"),
            Self::PixelPitch { value } => write!(f, "pixel pitch {value} must be finite and positive"),
            Self::NoiseSigma { value } => {
                write!(f, "noise standard deviation {value} must be finite and not negative")
            }
            Self::AxesNotOrthonormal { deviation } => {
                write!(f, "camera axes are not orthonormal (deviation {deviation:e})")
            }
        }
    }
}

impl std::error::Error for CameraError {}

/// Why an observation could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum ObservationError {
    /// A point is behind (or in the focal plane of) a camera.
    BehindCamera {
        /// Index of the camera in the rig (0 or 1).
        camera: usize,
        /// The point's depth along the camera's line of sight.
        depth: f64,
    },
    /// A bar (or the pair of lights) projects to a single point in both images, so it has no
    /// orientation to normalise.
    DegenerateBar {
        /// Length of the concatenated image difference.
        norm: f64,
    },
    /// An input point is not finite.
    NotFinite,
}

impl fmt::Display for ObservationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BehindCamera { camera, depth } => {
                write!(f, "point is behind camera {} (depth {depth})", camera + 1)
            }
            Self::DegenerateBar { norm } => {
                write!(f, "bar vanishes in both images (image length {norm:e})")
            }
            Self::NotFinite => write!(f, "point is not finite"),
        }
    }
}

impl std::error::Error for ObservationError {}
