//! Cell-list neighbour search (tiSPHi paper, section 2.2).
//!
//! Space is cut into cubic cells (in the simulation, of half the kernel support radius), so every
//! neighbour of a particle lies within a fixed block of cells around its own. The list is rebuilt
//! from scratch at each force evaluation by a counting sort: count the particles per cell, turn
//! the counts into cell start offsets by a parallel exclusive prefix sum, then scatter particle
//! indices into cell order. Cells are numbered with x fastest, so the three cells of one row
//! (`x - reach ..= x + reach`) form one contiguous range of the sorted index array.
//!
//! The passes of the time step read their pairs from a [`NeighbourList`] built through the
//! grid and kept while no particle has moved more than half its skin; the grid itself serves
//! the list builds and point queries (probes).
//!
//! [`brute_force_neighbours`] is the O(N^2) oracle the tests compare against.

mod list;
mod prefix_sum;

pub use list::{CLUSTER, NeighbourList};

use crate::math::Vector;
use rayon::prelude::*;

pub use prefix_sum::exclusive_prefix_sum;

/// When the particles are sorted by cell, so that neighbours lie near each other in memory.
/// Sorting renumbers the particles, so the neighbour list is built again after it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReorderPolicy {
    /// Every `reorder_every` steps, whether or not the list is out of date: most of those
    /// sorts force a build of the list that the particles' motion did not need.
    #[default]
    Every,
    /// At the start of a step that finds the list out of date, and only then, so a sort costs
    /// no build of its own; a list that runs out of date within a step (at a later force
    /// evaluation) is built without sorting, and the sort waits for the next build at a step's
    /// start.
    WithList,
}

/// A particle fell outside the region covered by the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct OutsideGrid {
    /// Index of the offending particle in the arrays passed to [`CellGrid::build`].
    pub index: usize,
}

/// A box of cells of a [`CellGrid`]: `first[a] ..= last[a]` along each axis `a`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellBlock<const D: usize> {
    first: [usize; D],
    last: [usize; D],
}

impl<const D: usize> CellBlock<D> {
    /// How many cells the block holds.
    pub fn cells(&self) -> usize {
        (0..D).map(|a| self.last[a] - self.first[a] + 1).product()
    }
}

/// A uniform cell grid over a fixed axis-aligned region.
#[derive(Debug, Clone)]
pub struct CellGrid<const D: usize> {
    origin: Vector<D>,
    inv_cell: f64,
    dims: [usize; D],
    /// Cell of each particle.
    cell_of: Vec<u32>,
    /// `cell_start[c]..cell_start[c + 1]` is the range of cell `c` in `sorted`.
    cell_start: Vec<u32>,
    /// Particle indices in cell order.
    sorted: Vec<u32>,
}

impl<const D: usize> CellGrid<D> {
    /// A grid covering `[lower, upper]` with cells of edge `cell_size`.
    pub fn new(lower: Vector<D>, upper: Vector<D>, cell_size: f64) -> Self {
        let mut dims = [1usize; D];
        for a in 0..D {
            dims[a] = (((upper[a] - lower[a]) / cell_size).ceil() as usize).max(1);
        }
        let ncells: usize = dims.iter().product();
        CellGrid {
            origin: lower,
            inv_cell: 1.0 / cell_size,
            dims,
            cell_of: Vec::new(),
            cell_start: vec![0; ncells + 1],
            sorted: Vec::new(),
        }
    }

    /// Particle indices in cell order (valid after [`CellGrid::build`]).
    pub fn sorted_indices(&self) -> &[u32] {
        &self.sorted
    }

    /// `cell_starts()[c]..cell_starts()[c + 1]` is the range of cell `c` in
    /// [`CellGrid::sorted_indices`] (valid after [`CellGrid::build`]).
    pub fn cell_starts(&self) -> &[u32] {
        &self.cell_start
    }

    /// Marks in `flags` (one per cell) the cells holding at least one particle for which
    /// `select(i)` holds.
    pub fn mark_cells(&self, flags: &mut Vec<bool>, select: impl Fn(usize) -> bool) {
        flags.clear();
        flags.resize(self.cell_start.len() - 1, false);
        for (i, &c) in self.cell_of.iter().enumerate() {
            if select(i) {
                flags[c as usize] = true;
            }
        }
    }

    /// Whether any cell within `radius` of `xi` is marked in `flags` (from [`CellGrid::mark_cells`]).
    pub fn any_marked_near(&self, xi: &Vector<D>, radius: f64, flags: &[bool]) -> bool {
        self.block(xi, xi, radius)
            .is_some_and(|block| self.any_marked_in(&block, flags))
    }

    /// Whether any cell of `block` is marked in `flags` (from [`CellGrid::mark_cells`]).
    pub fn any_marked_in(&self, block: &CellBlock<D>, flags: &[bool]) -> bool {
        let mut any = false;
        self.for_each_row(block, |first, last| {
            any |= flags[first..=last].iter().any(|&f| f);
        });
        any
    }

    /// The block of cells within `radius` of the box `[lo, hi]` (of a point where `lo = hi`),
    /// clipped to the grid; `None` where nothing of it lies in the grid.
    #[inline(always)]
    pub fn block(&self, lo: &Vector<D>, hi: &Vector<D>, radius: f64) -> Option<CellBlock<D>> {
        let reach = (radius * self.inv_cell - 1e-12).ceil().max(1.0) as i64;
        let mut first = [0usize; D];
        let mut last = [0usize; D];
        for a in 0..D {
            let below = ((lo[a] - self.origin[a]) * self.inv_cell).floor() as i64 - reach;
            let above = ((hi[a] - self.origin[a]) * self.inv_cell).floor() as i64 + reach;
            let (below, above) = (below.max(0), above.min(self.dims[a] as i64 - 1));
            if below > above {
                return None;
            }
            (first[a], last[a]) = (below as usize, above as usize);
        }
        Some(CellBlock { first, last })
    }

    /// Calls `f(first, last)` with the first and last cell index of every row (cells contiguous
    /// along x) of `block`, the rows in the order of their cell indices (y fastest, then z).
    #[inline(always)]
    fn for_each_row(&self, block: &CellBlock<D>, mut f: impl FnMut(usize, usize)) {
        let mut cc = block.first;
        loop {
            let start = self.linear(&cc);
            f(start, start + block.last[0] - block.first[0]);
            let mut a = 1;
            while a < D {
                if cc[a] < block.last[a] {
                    cc[a] += 1;
                    break;
                }
                cc[a] = block.first[a];
                a += 1;
            }
            if a == D {
                return;
            }
        }
    }

    /// Integer cell coordinates of a point, or `None` outside the grid.
    #[inline(always)]
    fn cell_coords(&self, x: &Vector<D>) -> Option<[usize; D]> {
        let mut c = [0usize; D];
        for a in 0..D {
            let f = (x[a] - self.origin[a]) * self.inv_cell;
            // Also rejects NaN.
            if !(f >= 0.0 && f < self.dims[a] as f64) {
                return None;
            }
            c[a] = f as usize;
        }
        Some(c)
    }

    #[inline(always)]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for a in (0..D).rev() {
            idx = idx * self.dims[a] + c[a];
        }
        idx
    }

    /// Rebuilds the cell list for the particle positions `x` by counting sort.
    pub fn build(&mut self, x: &[Vector<D>]) -> Result<(), OutsideGrid> {
        let n = x.len();
        self.cell_of.resize(n, 0);
        self.sorted.resize(n, 0);
        // 1. Cell of each particle (parallel).
        let mut cells = std::mem::take(&mut self.cell_of);
        let bad = {
            let this = &*self;
            cells
                .par_iter_mut()
                .zip(x.par_iter())
                .enumerate()
                .with_min_len(crate::parallel::STREAM_CHUNK)
                .map(|(i, (cell, xi))| match this.cell_coords(xi) {
                    Some(c) => {
                        *cell = this.linear(&c) as u32;
                        usize::MAX
                    }
                    None => i,
                })
                .min()
                .filter(|&i| i != usize::MAX)
        };
        self.cell_of = cells;
        if let Some(index) = bad {
            return Err(OutsideGrid { index });
        }
        // 2. Count per cell (in cell_start, shifted by one slot to become the exclusive scan).
        let counts = &mut self.cell_start;
        counts.iter_mut().for_each(|c| *c = 0);
        for &c in &self.cell_of {
            counts[c as usize] += 1;
        }
        // 3. Exclusive prefix sum of the counts gives each cell's first slot.
        exclusive_prefix_sum(counts);
        // 4. Stable scatter into cell order; `cell_start[c]` is advanced while filling and
        //    restored from the next cell's start afterwards.
        let ncells = self.cell_start.len() - 1;
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_start[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
        // After the scatter, cell_start[c] holds the end of cell c = start of c + 1: shift back.
        for c in (1..=ncells).rev() {
            self.cell_start[c] = self.cell_start[c - 1];
        }
        self.cell_start[0] = 0;
        Ok(())
    }

    /// Calls `f(j, x_i - x_j, |x_i - x_j|^2)` for every particle `j` (including `i` itself when
    /// `xi` is a particle position) closer to `xi` than `radius`. The cells searched reach
    /// `ceil(radius / cell_size)` cells to each side, so any radius works; a cell of half the
    /// support radius (the simulation's choice) tests about 30% fewer candidates than a cell of
    /// the full radius.
    #[inline(always)]
    pub fn for_each_neighbour(
        &self,
        xi: &Vector<D>,
        x: &[Vector<D>],
        radius: f64,
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        let r2max = radius * radius;
        self.for_each_candidate_row(xi, radius, |candidates| {
            for &j in candidates {
                let j = j as usize;
                let r_ij = xi - x[j];
                let r2 = r_ij.norm_squared();
                if r2 < r2max {
                    f(j, r_ij, r2);
                }
            }
        });
    }

    /// Calls `f(candidates)` with the particle indices of each row of cells within `radius` of
    /// `xi`: a superset of the neighbours closer than `radius` (about half of them are, for
    /// cells of half the radius), for callers that test the distances themselves.
    #[inline(always)]
    pub fn for_each_candidate_row(&self, xi: &Vector<D>, radius: f64, f: impl FnMut(&[u32])) {
        if let Some(block) = self.block(xi, xi, radius) {
            self.for_each_candidate_row_in(&block, f);
        }
    }

    /// Calls `f(candidates)` with the particle indices of each row of cells of `block`, in the
    /// order of the rows' cell indices.
    #[inline(always)]
    pub fn for_each_candidate_row_in(&self, block: &CellBlock<D>, mut f: impl FnMut(&[u32])) {
        self.for_each_row(block, |first, last| {
            let start = self.cell_start[first] as usize;
            let end = self.cell_start[last + 1] as usize;
            f(&self.sorted[start..end]);
        });
    }
}

/// All pairs closer than `radius`, by testing every pair: the oracle for the cell list.
/// Each list is sorted and includes the particle itself.
pub fn brute_force_neighbours<const D: usize>(x: &[Vector<D>], radius: f64) -> Vec<Vec<usize>> {
    x.iter()
        .map(|xi| {
            (0..x.len())
                .filter(|&j| (xi - x[j]).norm_squared() < radius * radius)
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests;
