//! `PlanarChain`: an N-link planar arm (1 to 100 links), its hand, joint points, Jacobian and
//! joint limits.
//!
//! The base is at the origin. Joint 0 is measured from `+y` (angle 0 points the arm straight up
//! `+y`), positive angles turn counter-clockwise, and each joint angle is relative to the previous
//! link: link `k` points along `(-sin phi_k, cos phi_k)` with `phi_k = q_0 + ... + q_k`.

use nalgebra::{DMatrix, Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::chain::error::check_number;
use crate::{ChainError, MAX_DOF};

/// The serialisable form of a [`PlanarChain`]: link lengths and optional joint limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarChainSpec {
    /// Link lengths, base outwards, in metres.
    pub links: Vec<f64>,
    /// Joint limits `(low, high)` in radians, one per joint, or `None` for unbounded joints.
    #[serde(default)]
    pub limits: Option<Vec<(f64, f64)>>,
}

impl PlanarChainSpec {
    /// Checks the spec and builds the chain (see [`PlanarChain::new`]).
    ///
    /// # Errors
    /// As [`PlanarChain::new`].
    pub fn check(self) -> Result<PlanarChain, ChainError> {
        PlanarChain::new(self.links, self.limits)
    }
}

/// An N-link planar arm with revolute joints, validated at construction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PlanarChainSpec", into = "PlanarChainSpec")]
pub struct PlanarChain {
    /// Link lengths: 1 to [`MAX_DOF`] of them, each finite, > 0 and <= 1e3.
    links: Vec<f64>,
    /// One `(low, high)` per joint, `low < high`; `(-inf, inf)` where no limits were given.
    limits: Vec<(f64, f64)>,
    /// Whether limits were given (for the serialised form).
    bounded: bool,
    /// Sum of the link lengths.
    reach: f64,
}

impl TryFrom<PlanarChainSpec> for PlanarChain {
    type Error = ChainError;
    fn try_from(spec: PlanarChainSpec) -> Result<Self, ChainError> {
        spec.check()
    }
}

impl From<PlanarChain> for PlanarChainSpec {
    fn from(chain: PlanarChain) -> Self {
        let limits = chain.bounded.then_some(chain.limits);
        Self { links: chain.links, limits }
    }
}

impl PlanarChain {
    /// Builds a chain from its link lengths (base outwards) and optional joint limits, one
    /// `(low, high)` per joint.
    ///
    /// # Errors
    /// [`ChainError::Dof`] for 0 or more than [`MAX_DOF`] links; [`ChainError::BadNumber`] for a
    /// length that is not finite, not > 0 or over 1e3, or a limit that is not finite or over 1e3 in
    /// magnitude; [`ChainError::LimitCount`] if the limits are not one per link;
    /// [`ChainError::Limits`] if a joint's `low >= high`.
    pub fn new(links: Vec<f64>, limits: Option<Vec<(f64, f64)>>) -> Result<Self, ChainError> {
        if links.is_empty() || links.len() > MAX_DOF {
            return Err(ChainError::Dof { count: links.len(), max: MAX_DOF });
        }
        for (i, &l) in links.iter().enumerate() {
            check_number(|| format!("link {i}"), "length", l)?;
            if l <= 0.0 {
                let requirement = "greater than zero";
                return Err(ChainError::BadNumber {
                    element: format!("link {i}"),
                    field: "length",
                    value: l,
                    requirement,
                });
            }
        }
        let bounded = limits.is_some();
        let limits = match limits {
            None => vec![(f64::NEG_INFINITY, f64::INFINITY); links.len()],
            Some(limits) => {
                if limits.len() != links.len() {
                    return Err(ChainError::LimitCount { expected: links.len(), found: limits.len() });
                }
                for (i, &(lo, hi)) in limits.iter().enumerate() {
                    check_number(|| format!("joint {i}"), "limit low", lo)?;
                    check_number(|| format!("joint {i}"), "limit high", hi)?;
                    if lo >= hi {
                        return Err(ChainError::Limits { joint: format!("joint {i}"), lower: lo, upper: hi });
                    }
                }
                limits
            }
        };
        let reach = links.iter().sum();
        Ok(Self { links, limits, bounded, reach })
    }

    /// The number of links (and joints).
    #[must_use]
    pub fn len(&self) -> usize {
        self.links.len()
    }

    /// Always `false`: a chain has at least one link.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The link lengths, base outwards.
    #[must_use]
    pub fn links(&self) -> &[f64] {
        &self.links
    }

    /// The joint limits `(low, high)`; `(-inf, inf)` for a chain built without limits.
    #[must_use]
    pub fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }

    /// Whether the chain was built with joint limits.
    #[must_use]
    pub fn is_bounded(&self) -> bool {
        self.bounded
    }

    /// The reach: the sum of the link lengths.
    #[must_use]
    pub fn reach(&self) -> f64 {
        self.reach
    }

    #[track_caller]
    fn check_len(&self, q: &[f64]) {
        assert_eq!(q.len(), self.links.len(), "one joint angle per link");
    }

    /// The hand: the end of the last link. Does not allocate.
    ///
    /// # Panics
    /// If `q.len() != self.len()`.
    #[must_use]
    #[track_caller]
    pub fn hand(&self, q: &[f64]) -> Point2<f64> {
        self.check_len(q);
        let mut p = Point2::origin();
        let mut phi = 0.0;
        for (&l, &qi) in self.links.iter().zip(q) {
            phi += qi;
            let (s, c) = phi.sin_cos();
            p += Vector2::new(-s, c) * l;
        }
        p
    }

    /// Writes the base, every joint after it and the hand (`len() + 1` points) into `out`.
    ///
    /// # Panics
    /// If `q.len() != self.len()` or `out.len() != self.len() + 1`.
    #[track_caller]
    pub fn joint_points_into(&self, q: &[f64], out: &mut [Point2<f64>]) {
        self.check_len(q);
        assert_eq!(out.len(), self.links.len() + 1, "len() + 1 points");
        let mut p = Point2::origin();
        let mut phi = 0.0;
        out[0] = p;
        for ((&l, &qi), o) in self.links.iter().zip(q).zip(&mut out[1..]) {
            phi += qi;
            let (s, c) = phi.sin_cos();
            p += Vector2::new(-s, c) * l;
            *o = p;
        }
    }

    /// The base, every joint after it and the hand: `len() + 1` points.
    ///
    /// # Panics
    /// If `q.len() != self.len()`.
    #[must_use]
    #[track_caller]
    pub fn joints(&self, q: &[f64]) -> Vec<Point2<f64>> {
        let mut out = vec![Point2::origin(); self.links.len() + 1];
        self.joint_points_into(q, &mut out);
        out
    }

    /// Writes the Jacobian of the hand with respect to `q`, 2 x N column-major (column `i` is
    /// `d hand / d q_i = z x (hand - joint_i)`), into `out`. Does not allocate.
    ///
    /// # Panics
    /// If `q.len() != self.len()` or `out.len() != 2 * self.len()`.
    #[track_caller]
    pub fn jacobian_into(&self, q: &[f64], out: &mut [f64]) {
        self.check_len(q);
        assert_eq!(out.len(), 2 * self.links.len(), "2 x N entries");
        let hand = self.hand(q);
        let mut p = Point2::origin();
        let mut phi = 0.0;
        for ((&l, &qi), col) in self.links.iter().zip(q).zip(out.chunks_exact_mut(2)) {
            let r = hand - p;
            col[0] = -r.y;
            col[1] = r.x;
            phi += qi;
            let (s, c) = phi.sin_cos();
            p += Vector2::new(-s, c) * l;
        }
    }

    /// The Jacobian of the hand with respect to `q` as a 2 x N matrix.
    ///
    /// # Panics
    /// If `q.len() != self.len()`.
    #[must_use]
    #[track_caller]
    pub fn jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(2, self.links.len());
        self.jacobian_into(q, m.as_mut_slice());
        m
    }

    /// Clamps every joint angle into its limits (no change for an unbounded chain). A NaN angle
    /// stays NaN, as with `f64::clamp`.
    ///
    /// # Panics
    /// If `q.len() != self.len()`.
    #[track_caller]
    pub fn clamp(&self, q: &mut [f64]) {
        self.check_len(q);
        for (qi, &(lo, hi)) in q.iter_mut().zip(&self.limits) {
            *qi = qi.clamp(lo, hi);
        }
    }

    /// Whether every joint angle is within its limits (false for a NaN angle).
    ///
    /// # Panics
    /// If `q.len() != self.len()`.
    #[must_use]
    #[track_caller]
    pub fn within_limits(&self, q: &[f64]) -> bool {
        self.check_len(q);
        q.iter().zip(&self.limits).all(|(&qi, &(lo, hi))| qi >= lo && qi <= hi)
    }
}
