//! Saving and loading a map with serde, in a versioned format.

use serde::{Deserialize, Serialize};

use crate::{HierarchySpec, NestedSom, SpecError};

/// The version of the saved format that this crate writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// The saved form of a [`NestedSom`]: its description, cut-off and every level's weights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedNestedSom {
    /// Must equal [`FORMAT_VERSION`] to load.
    pub format_version: u32,
    /// The hierarchy.
    pub spec: HierarchySpec,
    /// The cut-off.
    pub cutoff: f64,
    /// Per level, node-major weights.
    pub weights: Vec<Vec<f64>>,
}

impl From<&NestedSom> for SavedNestedSom {
    fn from(som: &NestedSom) -> Self {
        Self {
            format_version: FORMAT_VERSION,
            spec: som.spec(),
            cutoff: som.cutoff,
            weights: som.levels.iter().map(|l| l.weights.clone()).collect(),
        }
    }
}

impl From<NestedSom> for SavedNestedSom {
    fn from(som: NestedSom) -> Self {
        Self::from(&som)
    }
}

impl TryFrom<SavedNestedSom> for NestedSom {
    type Error = SpecError;

    fn try_from(saved: SavedNestedSom) -> Result<Self, SpecError> {
        if saved.format_version != FORMAT_VERSION {
            return Err(SpecError::new(
                "format_version",
                format!("{} is not the supported version {FORMAT_VERSION}", saved.format_version),
            ));
        }
        if saved.weights.len() != saved.spec.levels.len() {
            return Err(SpecError::new(
                "weights",
                format!("{} levels of weights for {} levels", saved.weights.len(), saved.spec.levels.len()),
            ));
        }
        // The map is built only if the weights read are as many as the spec asks for: a spec of
        // a trillion units in a small file is refused before anything is allocated for it.
        let mut nodes = Some(1_usize);
        for (k, (level, w)) in saved.spec.levels.iter().zip(&saved.weights).enumerate() {
            nodes = level.shape.iter().try_fold(nodes, |n, &side| n?.checked_mul(side).map(Some)).flatten();
            let width = level.input.end.saturating_sub(level.input.start);
            let expected = nodes.and_then(|n| n.checked_mul(width));
            if expected != Some(w.len()) {
                return Err(SpecError::new(
                    format!("weights[{k}]"),
                    match expected {
                        Some(e) => format!("{} values, expected {e}", w.len()),
                        None => format!("{} values, and the spec's units overflow a count", w.len()),
                    },
                ));
            }
        }
        let mut som = NestedSom::new(&saved.spec)?;
        som.set_cutoff(saved.cutoff)?;
        for (k, (level, w)) in som.levels.iter_mut().zip(saved.weights).enumerate() {
            if w.len() != level.weights.len() {
                return Err(SpecError::new(
                    format!("weights[{k}]"),
                    format!("{} values, expected {}", w.len(), level.weights.len()),
                ));
            }
            if let Some(i) = w.iter().position(|v| !v.is_finite()) {
                return Err(SpecError::new(format!("weights[{k}][{i}]"), "not finite"));
            }
            level.weights = w;
        }
        Ok(som)
    }
}

impl Serialize for NestedSom {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        SavedNestedSom::from(self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for NestedSom {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let saved = SavedNestedSom::deserialize(deserializer)?;
        NestedSom::try_from(saved).map_err(serde::de::Error::custom)
    }
}
