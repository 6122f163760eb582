//! `ChainError`: why a planar or URDF serial chain could not be built, naming the element and
//! the offending value.

use std::fmt;

/// Why a [`PlanarChain`](crate::PlanarChain) or a [`SerialChain`](crate::SerialChain) could not
/// be built. Every variant names the element (link, joint, file) and the value at fault.
#[derive(Clone, Debug, PartialEq)]
pub enum ChainError {
    /// Reading the file failed (not found, not a regular file, too large, not UTF-8, ...).
    Io {
        /// What went wrong.
        message: String,
    },
    /// The text is too long to be read.
    TooLarge {
        /// Its size in bytes (at least; reading stops past the limit).
        size: u64,
        /// The limit in bytes.
        max: u64,
    },
    /// The text is not well-formed XML or not a URDF `<robot>` that urdf-rs can read.
    Xml {
        /// The parser's message.
        message: String,
    },
    /// An error inside a file, wrapped to name the file.
    File {
        /// The path as given.
        path: String,
        /// The error found in it.
        source: Box<ChainError>,
    },
    /// Two links or two joints share a name.
    DuplicateName {
        /// `"link"` or `"joint"`.
        element: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint names a parent or child link that the file does not declare, or the base or
    /// tool link asked for is not declared.
    MissingLink {
        /// The element that names it: `joint "name"` or `base link` / `tool link`.
        referenced_by: String,
        /// The missing link's name.
        link: String,
    },
    /// A link is the child of two joints.
    TwoParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// Following parents from this link leads back to it (or a joint is its own parent).
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// No base link was given and the tree has no single root.
    NoUniqueRoot {
        /// The links without parent (empty if every link has one).
        roots: Vec<String>,
    },
    /// The tool link is not below the base link.
    Unreachable {
        /// The base link.
        base: String,
        /// The tool link.
        tool: String,
    },
    /// A number is NaN, infinite or out of the accepted range.
    BadNumber {
        /// The element holding it, e.g. `joint "elbow"` or `link 3`.
        element: String,
        /// The field, e.g. `origin xyz`, `axis`, `limit lower`, `length`.
        field: &'static str,
        /// The value found.
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
    /// A joint axis of (near) zero length.
    ZeroAxis {
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A joint's lower limit is not below its upper one.
    Limits {
        /// The joint (name, or `joint i` for a planar chain).
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The number of joint limits differs from the number of joints.
    LimitCount {
        /// The number of joints.
        expected: usize,
        /// The number of limits given.
        found: usize,
    },
    /// A joint type the chain cannot move along (floating, planar, spherical).
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type as written.
        kind: String,
    },
    /// The chain has fewer than 1 or more than [`MAX_DOF`](crate::MAX_DOF) movable joints.
    Dof {
        /// The number of movable joints (or links of a planar chain).
        count: usize,
        /// The largest number accepted.
        max: usize,
    },
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { message } => write!(f, "cannot read: {message}"),
            Self::TooLarge { size, max } => write!(f, "{size} bytes is over the limit of {max} bytes"),
            Self::Xml { message } => write!(f, "invalid URDF: {message}"),
            Self::File { path, source } => write!(f, "{path}: {source}"),
            Self::DuplicateName { element, name } => write!(f, "two {element}s are named {name:?}"),
            Self::MissingLink { referenced_by, link } => {
                write!(f, "{referenced_by} names link {link:?}, which is not declared")
            }
            Self::TwoParents { link, first, second } => {
                write!(f, "link {link:?} has two parents: joints {first:?} and {second:?}")
            }
            Self::Cycle { link } => write!(f, "link {link:?} lies on a cycle of joints"),
            Self::NoUniqueRoot { roots } if roots.is_empty() => {
                write!(f, "no root link: every link is a joint's child (a cycle)")
            }
            Self::NoUniqueRoot { roots } => {
                write!(f, "several root links {roots:?}: name the base link")
            }
            Self::Unreachable { base, tool } => {
                write!(f, "tool link {tool:?} is not reachable from base link {base:?}")
            }
            Self::BadNumber { element, field, value, requirement } => {
                write!(f, "{element}: {field} = {value} must be {requirement}")
            }
            Self::ZeroAxis { joint, axis } => write!(f, "joint {joint:?}: axis {axis:?} has no direction"),
            Self::Limits { joint, lower, upper } => {
                write!(f, "{joint}: limit lower = {lower} must be below upper = {upper}")?;
                if *lower == 0.0 && *upper == 0.0 {
                    write!(f, " (a missing <limit> reads as 0 0)")?;
                }
                Ok(())
            }
            Self::LimitCount { expected, found } => {
                write!(f, "{found} joint limits given for {expected} joints")
            }
            Self::UnsupportedJoint { joint, kind } => {
                write!(
                    f,
                    "joint {joint:?} of type {kind} is on the chain: only revolute, continuous, prismatic and fixed are supported"
                )
            }
            Self::Dof { count, max } => {
                write!(f, "the chain has {count} movable joints: between 1 and {max} are supported")
            }
        }
    }
}

impl std::error::Error for ChainError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::File { source, .. } => Some(source.as_ref()),
            _ => None,
        }
    }
}

/// The largest absolute value accepted for a length, offset, angle or limit.
pub const MAX_ABS: f64 = 1e3;

/// Checks that `value` is finite and at most [`MAX_ABS`] in magnitude.
pub(crate) fn check_number(
    element: impl FnOnce() -> String,
    field: &'static str,
    value: f64,
) -> Result<f64, ChainError> {
    if value.is_finite() && value.abs() <= MAX_ABS {
        Ok(value)
    } else {
        Err(ChainError::BadNumber {
            element: element(),
            field,
            value,
            requirement: "finite and at most 1e3 in magnitude",
        })
    }
}
