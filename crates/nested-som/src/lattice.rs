//! A rectangular lattice of any dimension: unit coordinates and lattice distances.

/// `v`, or 0 if `v` is subnormal: a neighbourhood weight below `f64::MIN_POSITIVE` changes no
/// weight of normal size, and subnormal arithmetic is many times slower than normal.
#[inline]
pub(crate) fn flush(v: f64) -> f64 {
    if v < f64::MIN_POSITIVE { 0.0 } else { v }
}

/// Unit coordinates of one lattice, row-major (the last axis varies fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct Lattice {
    /// Side lengths, none zero.
    shape: Vec<usize>,
    /// `size * dim` coordinates, unit `i` at `coords[i*dim..(i+1)*dim]`.
    coords: Vec<f64>,
    /// The same coordinates as integers, for table look-ups.
    int_coords: Vec<u32>,
    /// Where each axis' table starts in the scratch of [`Lattice::axis_tables`]: after the
    /// longest side's Gaussians and the tables of the axes before.
    table_starts: Vec<usize>,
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
        let int_coords = coords.iter().map(|&c| c as u32).collect();
        let longest = shape.iter().copied().max().unwrap_or(1);
        let table_starts = shape
            .iter()
            .scan(longest, |start, &side| Some(std::mem::replace(start, *start + side)))
            .collect();
        Self { shape: shape.to_vec(), coords, int_coords, table_starts }
    }

    /// Size of the scratch tables of [`Lattice::axis_tables`]: the longest side (the
    /// Gaussian of each lattice distance) plus the sum of the sides (one table per axis).
    pub(crate) fn table_len(&self) -> usize {
        self.shape.iter().copied().max().unwrap_or(0) + self.shape.iter().sum::<usize>()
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

    /// Every pair of adjacent units `(i, j)` with `i < j`, in increasing order of `i`, then `j`:
    /// the lines a drawing of the lattice joins.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let size = self.size();
        (0..size).flat_map(move |i| (i + 1..size).filter(move |&j| self.adjacent(i, j)).map(move |j| (i, j)))
    }

    /// Fills the scratch `tables` ([`Lattice::table_len`] long) for the Gaussian
    /// `exp(-|c_j - c_winner|^2 / (2 width^2))`: first its value at each integer distance, then
    /// one table per axis. The Gaussian of a squared Euclidean distance is the product of one
    /// Gaussian per axis, and the distances along an axis are integers, so this takes one `exp`
    /// for the whole lattice: `g[d] = q^(d^2)`, `q = exp(-1 / (2 width^2))`, by the recurrence
    /// `g[d+1] = g[d] q^(2d+1)`.
    pub(crate) fn axis_tables(&self, winner: usize, width: f64, tables: &mut [f64]) {
        let q = (-0.5 / (width * width)).exp();
        let dim = self.shape.len();
        let (mut g, mut r) = (1.0, q);
        let longest = self.shape.iter().copied().max().unwrap_or(1);
        let (gauss, axis_tables) = tables.split_at_mut(longest);
        for gd in gauss.iter_mut() {
            *gd = flush(g);
            g *= r;
            r *= q * q;
        }
        let mut offset = 0;
        for (axis, &side) in self.shape.iter().enumerate() {
            let s = self.int_coords[winner * dim + axis] as usize;
            for (c, t) in axis_tables[offset..offset + side].iter_mut().enumerate() {
                *t = gauss[c.abs_diff(s)];
            }
            offset += side;
        }
    }

    /// The per-axis part of `tables` (see [`Lattice::axis_tables`]), one slice per axis.
    fn axis_table<'t>(&self, tables: &'t [f64], axis: usize) -> &'t [f64] {
        let start = self.table_starts[axis];
        &tables[start..start + self.shape[axis]]
    }

    /// Fills `out[j]` with the Gaussian of every unit from the tables of
    /// [`Lattice::axis_tables`]: the outer product of the first two axes' tables, then its
    /// product with each further axis' in place, flushed at each axis (`flush(flush(t0 t1) t2)`
    /// for three axes). The factors are at most 1, so a product once below the smallest normal
    /// number stays below it: flushing at each axis gives the products flushed once at the end.
    pub(crate) fn products_into(&self, tables: &[f64], out: &mut [f64]) {
        let first = self.axis_table(tables, 0);
        if self.shape.len() == 1 {
            out.copy_from_slice(first);
            return;
        }
        let second = self.axis_table(tables, 1);
        crate::wide::outer(out, first, second);
        let mut done = first.len() * second.len();
        for axis in 2..self.shape.len() {
            let t = self.axis_table(tables, axis);
            crate::wide::expand(out, done, t);
            done *= t.len();
        }
    }

    /// Appends to `nodes`/`weights` the units (numbered `base + j`) whose Gaussian times `h` is
    /// at least `cutoff`, from the tables of [`Lattice::axis_tables`], pruning along each axis:
    /// the factors are at most 1, so once a partial product falls below the cut-off no unit
    /// below it can reach it. In increasing unit order.
    pub(crate) fn push_pruned(
        &self,
        tables: &[f64],
        h: f64,
        cutoff: f64,
        base: usize,
        nodes: &mut Vec<u32>,
        weights: &mut Vec<f64>,
    ) {
        self.push_axis(tables, 0, h, 0, cutoff, base, nodes, weights);
    }

    #[allow(clippy::too_many_arguments)]
    fn push_axis(
        &self,
        tables: &[f64],
        axis: usize,
        p: f64,
        index: usize,
        cutoff: f64,
        base: usize,
        nodes: &mut Vec<u32>,
        weights: &mut Vec<f64>,
    ) {
        let side = self.shape[axis];
        let last = axis + 1 == self.shape.len();
        for (c, &t) in self.axis_table(tables, axis).iter().enumerate() {
            let q = p * t;
            if q < cutoff {
                continue;
            }
            let i = index * side + c;
            if last {
                nodes.push((base + i) as u32);
                weights.push(q);
            } else {
                self.push_axis(tables, axis + 1, q, i, cutoff, base, nodes, weights);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Gaussian of every unit by its definition: the product of its axes' factors in axis
    /// order, flushed once at the end.
    fn by_definition(lattice: &Lattice, tables: &[f64]) -> Vec<f64> {
        let dim = lattice.shape.len();
        (0..lattice.size())
            .map(|j| {
                let p = (0..dim).fold(1.0, |p, axis| {
                    p * lattice.axis_table(tables, axis)[lattice.int_coords[j * dim + axis] as usize]
                });
                flush(p)
            })
            .collect()
    }

    #[test]
    fn the_products_along_the_axes_are_the_units_gaussians() {
        let shapes: [&[usize]; 7] =
            [&[5], &[3, 3], &[4, 7, 2], &[2, 3, 2, 2], &[3, 1, 2, 2, 2], &[17, 2], &[1]];
        // Widths that keep every product, flush the far ones (their product passes below the
        // smallest normal number on the way), flush all but the winner, and keep all at 1.
        let widths = [1.3, 0.07, 0.0, f64::INFINITY];
        for shape in shapes {
            let lattice = Lattice::new(shape);
            let mut tables = vec![0.0; lattice.table_len()];
            for winner in [0, lattice.size() / 2, lattice.size() - 1] {
                for width in widths {
                    lattice.axis_tables(winner, width, &mut tables);
                    let mut out = vec![f64::NAN; lattice.size()];
                    lattice.products_into(&tables, &mut out);
                    let expected = by_definition(&lattice, &tables);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&out), bits(&expected), "{shape:?}, winner {winner}, width {width}");
                    assert_eq!(out[winner], 1.0, "{shape:?}: the winner's own weight");
                }
            }
        }
    }
}
