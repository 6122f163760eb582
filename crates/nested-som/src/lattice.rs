//! A rectangular lattice of any dimension: unit coordinates and lattice distances.

/// Unit coordinates of one lattice, row-major (the last axis varies fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct Lattice {
    /// Side lengths, none zero.
    shape: Vec<usize>,
    /// `size * dim` coordinates, unit `i` at `coords[i*dim..(i+1)*dim]`.
    coords: Vec<f64>,
}

impl Lattice {
    /// The lattice of the given shape.
    ///
    /// # Panics
    /// If a side is zero or the shape is empty.
    #[track_caller]
    #[must_use]
    pub fn new(shape: &[usize]) -> Self {
        assert!(!shape.is_empty() && shape.iter().all(|&s| s > 0), "lattice shape {shape:?} has a zero side");
        let size: usize = shape.iter().product();
        let dim = shape.len();
        let mut coords = vec![0.0; size * dim];
        for i in 0..size {
            let mut rest = i;
            for axis in (0..dim).rev() {
                coords[i * dim + axis] = (rest % shape[axis]) as f64;
                rest /= shape[axis];
            }
        }
        Self { shape: shape.to_vec(), coords }
    }

    /// Side lengths.
    #[must_use]
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// Number of units.
    #[must_use]
    pub fn size(&self) -> usize {
        self.coords.len() / self.shape.len()
    }

    /// Lattice coordinates of unit `i`.
    #[must_use]
    pub fn coords(&self, i: usize) -> &[f64] {
        let d = self.shape.len();
        &self.coords[i * d..(i + 1) * d]
    }

    /// Squared Euclidean lattice distance between units `i` and `j`.
    #[must_use]
    pub fn distance2(&self, i: usize, j: usize) -> f64 {
        self.coords(i).iter().zip(self.coords(j)).map(|(a, b)| (a - b) * (a - b)).sum()
    }

    /// Whether units `i` and `j` are adjacent on the lattice (lattice distance 1: they differ by
    /// one step along one axis).
    #[must_use]
    pub fn adjacent(&self, i: usize, j: usize) -> bool {
        (self.distance2(i, j) - 1.0).abs() < 1e-9
    }

    /// Fills `out[j]` with the Gaussian `exp(-|c_j - c_winner|^2 / (2 width^2))` for every unit.
    pub(crate) fn gaussian_into(&self, winner: usize, width: f64, out: &mut [f64]) {
        let scale = -0.5 / (width * width);
        for (j, o) in out.iter_mut().enumerate() {
            *o = (scale * self.distance2(j, winner)).exp();
        }
    }
}
