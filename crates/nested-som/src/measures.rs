//! Map quality per level: quantisation error and topographic error.

use crate::NestedSom;
use crate::winner::{distance2, two_nearest};

/// Quality of one level of a map over a set of samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelQuality {
    /// Mean Euclidean distance from a sample's slice to its winner's weights at this level.
    pub quantisation_error: f64,
    /// Fraction of samples whose best and second-best units (within the winner's lattice at
    /// this level) are not adjacent on the lattice. `NaN` for lattices of one unit.
    pub topographic_error: f64,
}

impl NestedSom {
    /// Quantisation and topographic error of every level over `samples` (each `input_dim`
    /// long), with the level-by-level winner. Empty `samples` give `NaN`s.
    ///
    /// # Panics
    /// If a sample has the wrong dimension.
    #[must_use]
    pub fn quality(&self, samples: &[Vec<f64>]) -> Vec<LevelQuality> {
        let depth = self.depth();
        let mut qe = vec![0.0; depth];
        let mut te = vec![0usize; depth];
        for x in samples {
            let w = self.winner(x);
            let mut parent = 0;
            for (k, level) in self.levels.iter().enumerate() {
                let xs = &x[level.spec.input.clone()];
                qe[k] += distance2(xs, level.weight(w.node(k))).sqrt();
                let size = level.lattice.size();
                if size > 1 {
                    let (b1, b2) = two_nearest(level, xs, parent * size..(parent + 1) * size);
                    if !level.lattice.adjacent(b1 % size, b2 % size) {
                        te[k] += 1;
                    }
                }
                parent = w.node(k);
            }
        }
        let n = samples.len() as f64;
        (0..depth)
            .map(|k| LevelQuality {
                quantisation_error: qe[k] / n,
                topographic_error: if self.levels[k].lattice.size() > 1 {
                    te[k] as f64 / n
                } else {
                    f64::NAN
                },
            })
            .collect()
    }
}
