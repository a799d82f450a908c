//! Verlet neighbour list (Verlet 1967): the neighbours of every particle within the kernel
//! support plus a skin, found once through the cell grid and reused by the force evaluations
//! that follow, until some particle has moved more than half the skin since the list was built.
//!
//! Every pair closer than the support radius `R` now was closer than `R + skin` at the build,
//! since neither particle has moved more than `skin / 2`: the list stays exact. A pass then tests
//! each listed neighbour against `R` (most pass, so the test is well predicted), instead of the
//! five-by-five block of half-support cells of the grid (half of which lie outside `R`).
//!
//! The list is stored with a fixed stride per particle (one row of `stride` slots, `count[i]` of
//! them used), so rows are built in parallel without a prefix sum and map directly onto a GPU
//! buffer. The stride grows (once, rarely) when a row overflows. Boundary particles (walls,
//! rigid bodies) list only material neighbours: that is all any pass asks of them.
//!
//! The rows are found a cluster of [`CLUSTER`] consecutive particles at a time: one block of
//! cells around the cluster, each candidate's distances to its particles in the lanes of one
//! SIMD register, rather than a block around each particle with the candidates tested one by
//! one. Each row is the one a search around its particle alone finds, in the same order.
//!
//! A list made [`NeighbourList::with_clusters`] also keeps, for each cluster of [`CLUSTER`]
//! consecutive particles, the union of their rows (the cluster pair lists of Páll & Hess 2013,
//! with one cluster of particles against single neighbours): a pair loop then reads each
//! neighbour once for the whole cluster.

use super::CellGrid;
use crate::math::{Lanes, Vector};
use crate::particles::Kind;
use rayon::prelude::*;
use std::cell::RefCell;

/// Slots per row of a list that has not been built yet.
const INITIAL_STRIDE: usize = 32;

/// The neighbours of every particle within the support radius plus a skin.
#[derive(Debug, Clone)]
pub struct NeighbourList<const D: usize> {
    radius: f64,
    skin: f64,
    stride: usize,
    count: Vec<u32>,
    neighbours: Vec<u32>,
    x_built: Vec<Vector<D>>,
    material_cells: Vec<bool>,
    valid: bool,
    builds: u64,
    clustered: bool,
    cluster_stride: usize,
    cluster_count: Vec<u32>,
    cluster_neighbours: Vec<u32>,
}

/// Particles per cluster: the consecutive particles whose rows a pair loop may take together,
/// one particle per lane (eight doubles fill an AVX-512 register). Sorted by cell, consecutive
/// particles lie side by side, and their rows mostly overlap.
pub const CLUSTER: usize = 8;

/// The most work, in pairs evaluated, that a cluster row may cost against its particles' rows
/// one by one: a pair loop over a cluster row evaluates `CLUSTER` pairs per neighbour of the
/// union in one SIMD step, where the rows one by one take about four times as long per pair
/// (their neighbours gathered into lanes). Clusters of particles sorted by cell cost about 2.3
/// times the pairs of their rows in 2D and 2.2 times in 3D (the 3D column in motion); a cluster
/// of particles far apart (not sorted, or split by a free surface) falls back to the rows.
pub const CLUSTER_WORK: f64 = 3.0;

/// The most listed neighbours the rows of one cluster may hold together for its union to be
/// kept (the union is sorted in a buffer of this size): eight rows of 256, where
/// a 2D row holds about 30 and a 3D row about 120.
const CLUSTER_SCRATCH: usize = 2048;

/// The widest range of indices whose union [`UnionScratch::union_of`] finds with a bitset
/// (4 KiB) rather than by sorting.
const UNION_WINDOW: usize = 32768;

impl<const D: usize> NeighbourList<D> {
    /// An empty list for interaction radius `radius` (the kernel support) and skin `skin` (m);
    /// a skin of 0 rebuilds at every evaluation in which anything moved.
    pub fn new(radius: f64, skin: f64) -> Self {
        NeighbourList {
            radius,
            skin: skin.max(0.0),
            stride: INITIAL_STRIDE,
            count: Vec::new(),
            neighbours: Vec::new(),
            x_built: Vec::new(),
            material_cells: Vec::new(),
            valid: false,
            builds: 0,
            clustered: false,
            cluster_stride: 0,
            cluster_count: Vec::new(),
            cluster_neighbours: Vec::new(),
        }
    }

    /// The list that also keeps, if `clustered`, the union of the rows of every cluster of
    /// [`CLUSTER`] consecutive particles ([`NeighbourList::cluster_row`]), for pair loops that
    /// take a cluster's particles side by side.
    pub fn with_clusters(mut self, clustered: bool) -> Self {
        self.clustered = clustered;
        self
    }

    /// The radius the list is built with, support plus skin: the cell grid's cells should be
    /// half of it.
    pub fn build_radius(&self) -> f64 {
        self.radius + self.skin
    }

    /// How many times the list has been built.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Forces a rebuild at the next [`NeighbourList::update`] (after particles are reordered).
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// The positions the list was built on, while it is valid.
    pub fn built_on(&self) -> Option<&[Vector<D>]> {
        self.valid.then_some(self.x_built.as_slice())
    }

    /// Whether the list still holds every pair closer than the radius at positions `x`: built
    /// for these particles, none of which has moved more than half the skin since.
    pub fn holds_for(&self, x: &[Vector<D>]) -> bool {
        if !self.valid || x.len() != self.x_built.len() {
            return false;
        }
        let limit = 0.25 * self.skin * self.skin;
        x.par_iter()
            .zip(self.x_built.par_iter())
            .with_min_len(crate::parallel::STREAM_CHUNK)
            .all(|(a, b)| (a - b).norm_squared() <= limit)
    }

    /// Rebuilds the grid and the list on positions `x` if the list no longer holds for them;
    /// returns whether it rebuilt.
    pub fn update(
        &mut self,
        grid: &mut CellGrid<D>,
        x: &[Vector<D>],
        kind: &[Kind],
    ) -> Result<bool, super::OutsideGrid> {
        if self.holds_for(x) {
            return Ok(false);
        }
        grid.build(x)?;
        self.build(grid, x, kind);
        Ok(true)
    }

    /// Builds the list from `grid` (built on `x`).
    pub fn build(&mut self, grid: &CellGrid<D>, x: &[Vector<D>], kind: &[Kind]) {
        let n = x.len();
        let search = self.build_radius();
        let r2max = search * search;
        grid.mark_cells(&mut self.material_cells, |i| kind[i].is_material());
        loop {
            let stride = self.stride;
            self.count.resize(n, 0);
            self.neighbours.resize(n * stride, 0);
            let search = Search {
                grid,
                x,
                kind,
                material_cells: &self.material_cells,
                r2max,
                radius: search,
                stride,
            };
            // A kept union is at most CLUSTER_WORK / CLUSTER times the rows it joins, each at
            // most `stride` long: a slot of CLUSTER_WORK strides holds it.
            let clusters = if self.clustered {
                n.div_ceil(CLUSTER)
            } else {
                0
            };
            let cluster_stride = (CLUSTER_WORK * stride as f64).ceil() as usize;
            self.cluster_stride = cluster_stride;
            self.cluster_count.resize(clusters, 0);
            self.cluster_neighbours.resize(clusters * cluster_stride, 0);
            let rows = self
                .neighbours
                .par_chunks_mut(stride * CLUSTER)
                .zip(self.count.par_chunks_mut(CLUSTER));
            let chunk = crate::parallel::NEIGHBOUR_CHUNK / CLUSTER;
            let longest = if self.clustered {
                rows.zip(self.cluster_neighbours.par_chunks_mut(cluster_stride))
                    .zip(self.cluster_count.par_iter_mut())
                    .enumerate()
                    .with_min_len(chunk)
                    .map(|(c, (((rows, counts), row), count))| {
                        SCRATCH.with_borrow_mut(|scratch| {
                            let union = UnionSlot {
                                row,
                                count,
                                scratch,
                            };
                            search.rows(c * CLUSTER, rows, counts, Some(union))
                        })
                    })
                    .max()
            } else {
                rows.enumerate()
                    .with_min_len(chunk)
                    .map(|(c, (rows, counts))| search.rows(c * CLUSTER, rows, counts, None))
                    .max()
            }
            .unwrap_or(0);
            if longest <= stride {
                break;
            }
            // A row overflowed: widen every row with a margin and build again.
            self.stride = longest + longest / 4 + 1;
        }
        self.x_built.clear();
        self.x_built.extend_from_slice(x);
        self.valid = true;
        self.builds += 1;
    }

    /// The union of the rows of cluster `c` (particles `c CLUSTER .. (c + 1) CLUSTER`),
    /// ascending, where the list keeps cluster rows and the cluster's union pays
    /// ([`NeighbourList::with_clusters`]); `None` otherwise.
    #[inline(always)]
    pub fn cluster_row(&self, c: usize) -> Option<&[u32]> {
        let count = *self.cluster_count.get(c)? as usize;
        let start = c * self.cluster_stride;
        (self.clustered && count > 0).then(|| &self.cluster_neighbours[start..start + count])
    }

    /// Calls `f(j, x_i - x_j, |x_i - x_j|^2)` for every listed neighbour `j != i` of particle `i`
    /// closer than the radius at positions `x` (for a boundary particle: its material
    /// neighbours). Valid while [`NeighbourList::holds_for`] `x`.
    #[inline(always)]
    pub fn for_each_neighbour(
        &self,
        i: usize,
        x: &[Vector<D>],
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        let r2max = self.radius * self.radius;
        let xi = x[i];
        for &j in self.row(i) {
            let j = j as usize;
            let r_ij = xi - x[j];
            let r2 = r_ij.norm_squared();
            if r2 < r2max {
                f(j, r_ij, r2);
            }
        }
    }

    /// The listed neighbours of particle `i`, some of them (those in the skin) farther than the
    /// radius: for passes that test the distance themselves.
    #[inline(always)]
    pub fn row(&self, i: usize) -> &[u32] {
        let start = i * self.stride;
        &self.neighbours[start..start + self.count[i] as usize]
    }

    /// Whether particle `i` has any listed neighbour (for a boundary particle: any material
    /// particle within the radius plus skin).
    #[inline(always)]
    pub fn has_neighbours(&self, i: usize) -> bool {
        self.count[i] > 0
    }
}

/// What a build of the list searches: the grid built on positions `x`, the cells holding
/// material, and the squared search radius; rows of `stride` slots.
pub(super) struct Search<'a, const D: usize> {
    pub(super) grid: &'a CellGrid<D>,
    pub(super) x: &'a [Vector<D>],
    pub(super) kind: &'a [Kind],
    pub(super) material_cells: &'a [bool],
    pub(super) r2max: f64,
    pub(super) radius: f64,
    pub(super) stride: usize,
}

/// The most cells the block around a cluster's particles may hold, in blocks around one
/// particle, for the cluster to be searched as one: particles sorted by cell give about 1.4 in
/// 2D; a cluster spread wider (not sorted for a while) searches its particles one by one.
const CLUSTER_BLOCK: usize = 3;

impl<const D: usize> Search<'_, D> {
    /// The rows of the particles `first ..` (as many as `counts`) into `rows` and their lengths
    /// (at most the stride) into `counts`, and for a whole cluster its union into `union` where
    /// the list keeps them; returns the longest row found, which may exceed the stride. A whole
    /// cluster is searched in one block of cells, each candidate tested against its [`CLUSTER`]
    /// particles side by side; every row is the one [`Search::row`] finds, in the same order.
    fn rows(
        &self,
        first: usize,
        rows: &mut [u32],
        counts: &mut [u32],
        mut union: Option<UnionSlot<'_>>,
    ) -> usize {
        let whole = counts.len() == CLUSTER;
        if whole && let Some(longest) = self.cluster_rows(first, rows, counts, union.as_mut()) {
            return longest;
        }
        let longest = (first..)
            .zip(rows.chunks_mut(self.stride))
            .zip(counts.iter_mut())
            .map(|((i, row), count)| {
                let k = self.row(i, row);
                *count = k.min(self.stride) as u32;
                k
            })
            .max()
            .unwrap_or(0);
        if let Some(mut union) = union {
            *union.count = 0;
            if whole {
                union.keep_union_of(rows, counts, self.stride);
            }
        }
        longest
    }

    /// The row of particle `i` from the block of cells around it: every particle closer than the
    /// search radius other than `i` (for a boundary particle, every material one), in the
    /// order of the grid's cells; returns its length, which may exceed the row.
    pub(super) fn row(&self, i: usize, row: &mut [u32]) -> usize {
        let (x, kind, r2max) = (self.x, self.kind, self.r2max);
        let material = kind[i].is_material();
        let xi = x[i];
        let mut k = 0usize;
        // A boundary particle far from all material (most of a 3D tank's walls) has an empty
        // row without a neighbour loop.
        if material
            || self
                .grid
                .any_marked_near(&xi, self.radius, self.material_cells)
        {
            self.grid
                .for_each_candidate_row(&xi, self.radius, |candidates| {
                    // Branch-free compaction: about half the candidates of the cell block are
                    // within the radius, in no predictable pattern once the particles move, so
                    // every candidate is written and only the kept ones advance the count.
                    for &j in candidates {
                        let ju = j as usize;
                        let keep = ((xi - x[ju]).norm_squared() < r2max)
                            & (ju != i)
                            & (material | kind[ju].is_material());
                        if k < row.len() {
                            row[k] = j;
                        }
                        k += keep as usize;
                    }
                });
        }
        k
    }

    /// The rows of the cluster of particles `first .. first + CLUSTER` from one block of cells
    /// around them all, each candidate's squared distances to the eight particles in the lanes
    /// of one [`Lanes`] (each lane rounded as [`Search::row`] rounds it), and the cluster's union
    /// into `union` if given, marked in its bitset as the candidates are kept; `None` where that
    /// block would be more than [`CLUSTER_BLOCK`] times the block around one particle.
    pub(super) fn cluster_rows(
        &self,
        first: usize,
        rows: &mut [u32],
        counts: &mut [u32],
        mut union: Option<&mut UnionSlot<'_>>,
    ) -> Option<usize> {
        let (x, kind, stride) = (self.x, self.kind, self.stride);
        let members = &x[first..first + CLUSTER];
        let (mut lo, mut hi) = (members[0], members[0]);
        for xi in members {
            lo = lo.inf(xi);
            hi = hi.sup(xi);
        }
        let one = self.grid.block(&lo, &lo, self.radius)?.cells();
        let block = self.grid.block(&lo, &hi, self.radius)?;
        if block.cells() > CLUSTER_BLOCK * one {
            return None;
        }
        let mut material = 0u32;
        for l in 0..CLUSTER {
            material |= (kind[first + l].is_material() as u32) << l;
        }
        let searched = material != 0 || self.grid.any_marked_in(&block, self.material_cells);
        // The range of the candidates' indices, where the union is read off a bitset of it.
        let span = (searched && union.is_some())
            .then(|| {
                let (mut least, mut most) = (u32::MAX, 0);
                self.grid.for_each_candidate_row_in(&block, |candidates| {
                    for &j in candidates {
                        (least, most) = (least.min(j), most.max(j));
                    }
                });
                (least, most)
            })
            .filter(|&(least, most)| least <= most && ((most - least) as usize) < UNION_WINDOW);
        let mut k = [0usize; CLUSTER];
        if searched {
            let at: [Lanes; D] = std::array::from_fn(|a| {
                Lanes::from(std::array::from_fn::<f64, CLUSTER, _>(|l| members[l][a]))
            });
            let r2max = Lanes::splat(self.r2max);
            let mut split = rows.chunks_exact_mut(stride);
            let mut row_of: [&mut [u32]; CLUSTER] =
                std::array::from_fn(|_| split.next().expect("a row per particle"));
            let mut marks = match (&mut union, span) {
                (Some(u), Some((least, _))) => Some((&mut u.scratch.seen, least)),
                _ => None,
            };
            self.grid.for_each_candidate_row_in(&block, |candidates| {
                for &j in candidates {
                    let ju = j as usize;
                    let xj = x[ju];
                    let mut r2 = Lanes::ZERO;
                    for a in 0..D {
                        let d = at[a] - Lanes::splat(xj[a]);
                        r2 = if a == 0 { d * d } else { r2 + d * d };
                    }
                    let own = ju.wrapping_sub(first);
                    let not_own = if own < CLUSTER {
                        !(1u32 << own)
                    } else {
                        u32::MAX
                    };
                    let takes = if kind[ju].is_material() {
                        u32::MAX
                    } else {
                        material
                    };
                    let keep = r2.simd_lt(r2max).to_bitmask() & not_own & takes;
                    for (l, (kl, row)) in k.iter_mut().zip(row_of.iter_mut()).enumerate() {
                        if let Some(slot) = row.get_mut(*kl) {
                            *slot = j;
                        }
                        *kl += ((keep >> l) & 1) as usize;
                    }
                    if let Some((seen, least)) = marks.as_mut() {
                        let b = (j - *least) as usize;
                        seen[b / 64] |= u64::from(keep != 0) << (b % 64);
                    }
                }
            });
        }
        for (count, kl) in counts.iter_mut().zip(&k) {
            *count = (*kl).min(stride) as u32;
        }
        if let Some(union) = union {
            *union.count = 0;
            match span {
                Some((least, most)) => union.keep_marked(least, most, counts),
                None => union.keep_union_of(rows, counts, stride),
            }
        }
        Some(k.into_iter().max().unwrap_or(0))
    }
}

/// A cluster's slot in the list's cluster rows, its length, and the scratch of the worker that
/// builds it. The slot keeps the union of the cluster's rows, ascending, or stays empty (length
/// 0) where a pair loop over the union would do more than [`CLUSTER_WORK`] times the work of
/// the rows one by one.
pub(super) struct UnionSlot<'a> {
    pub(super) row: &'a mut [u32],
    pub(super) count: &'a mut u32,
    pub(super) scratch: &'a mut UnionScratch,
}

impl UnionSlot<'_> {
    /// Keeps the union of the rows of `counts` (each in `stride` slots of `rows`).
    fn keep_union_of(&mut self, rows: &[u32], counts: &[u32], stride: usize) {
        let listed = counts.iter().map(|&c| c as usize).sum();
        if listed > CLUSTER_SCRATCH {
            return;
        }
        let members = rows
            .chunks(stride)
            .zip(counts)
            .map(|(row, &count)| &row[..count as usize]);
        let union = self.scratch.union_of(members);
        if pays(union.len(), listed) && union.len() <= self.row.len() {
            self.row[..union.len()].copy_from_slice(union);
            *self.count = union.len() as u32;
        }
    }

    /// Keeps the union marked in the scratch's bitset over the indices `least ..= most` (which
    /// it clears), of rows as long as `counts`.
    fn keep_marked(&mut self, least: u32, most: u32, counts: &[u32]) {
        let listed: usize = counts.iter().map(|&c| c as usize).sum();
        let kept = self.scratch.drain(least, most, self.row);
        if listed <= CLUSTER_SCRATCH && pays(kept, listed) && kept <= self.row.len() {
            *self.count = kept as u32;
        }
    }
}

/// Whether a cluster's union of `union` neighbours pays against its rows of `listed` together.
fn pays(union: usize, listed: usize) -> bool {
    (union * CLUSTER) as f64 <= CLUSTER_WORK * listed as f64
}

thread_local! {
    /// Each worker's [`UnionScratch`], made at its first build and kept, so that a build
    /// allocates nothing.
    static SCRATCH: RefCell<UnionScratch> = RefCell::new(UnionScratch::new());
}

/// The buffers [`UnionScratch::union_of`] works in, reused by every cluster a worker builds: a
/// bitset over [`UNION_WINDOW`] indices, all clear between calls, and room for
/// [`CLUSTER_SCRATCH`] indices.
pub(super) struct UnionScratch {
    seen: Vec<u64>,
    out: Vec<u32>,
}

impl UnionScratch {
    pub(super) fn new() -> Self {
        UnionScratch {
            seen: vec![0; UNION_WINDOW / 64],
            out: vec![0; CLUSTER_SCRATCH],
        }
    }

    /// Writes the indices marked in the bitset over `lo ..= hi`, ascending, into `out` (as many
    /// as fit), clears them, and returns how many there were.
    fn drain(&mut self, lo: u32, hi: u32, out: &mut [u32]) -> usize {
        let mut kept = 0;
        let words = (hi - lo) as usize / 64 + 1;
        for (w, word) in self.seen.iter_mut().enumerate().take(words) {
            let mut bits = std::mem::take(word);
            while bits != 0 {
                if let Some(slot) = out.get_mut(kept) {
                    *slot = lo + (w * 64) as u32 + bits.trailing_zeros();
                }
                kept += 1;
                bits &= bits - 1;
            }
        }
        kept
    }

    /// The union of `rows` (together at most [`CLUSTER_SCRATCH`] long), ascending. Particles
    /// sorted by cell give a cluster's rows a narrow range of indices: where it spans at most
    /// [`UNION_WINDOW`] indices the union is read off the bitset of that range (one pass over
    /// the rows, one over the words, each cleared as it is read), else the rows are sorted
    /// together.
    pub(super) fn union_of<'a>(&mut self, rows: impl Iterator<Item = &'a [u32]> + Clone) -> &[u32] {
        let (lo, hi) = rows
            .clone()
            .flatten()
            .fold((u32::MAX, 0), |(lo, hi), &j| (lo.min(j), hi.max(j)));
        if lo > hi {
            return &[];
        }
        if ((hi - lo) as usize) < UNION_WINDOW {
            for &j in rows.flatten() {
                let k = (j - lo) as usize;
                self.seen[k / 64] |= 1 << (k % 64);
            }
            let mut out = std::mem::take(&mut self.out);
            let kept = self.drain(lo, hi, &mut out);
            self.out = out;
            return &self.out[..kept];
        }
        let out = &mut self.out;
        let mut end = 0;
        for row in rows {
            out[end..end + row.len()].copy_from_slice(row);
            end += row.len();
        }
        out[..end].sort_unstable();
        let mut kept = 0;
        for k in 0..end {
            if kept == 0 || out[k] != out[kept - 1] {
                out[kept] = out[k];
                kept += 1;
            }
        }
        &out[..kept]
    }
}
