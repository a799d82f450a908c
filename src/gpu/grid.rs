//! The cell list on the device (see [`crate::gpu`] and `shaders/grid.wgsl`): the same cells,
//! start offsets and cell-ordered particle indices as [`crate::neighbour::CellGrid::build`].

use super::context::{Gpu, GpuError, groups};
use super::params::{CellCounts, Count, GridParams, GridSizes, outside, outside_wgsl, xyz};
use super::rates::u32_bytes;
use crate::math::Vector;
use crate::neighbour::OutsideGrid;
use crate::shader_types::ShaderStruct;

const SCAN_BLOCK: usize = 256;

/// One level of the prefix sum: its length and the bindings of its data and block totals.
struct ScanLevel {
    len: usize,
    scan: wgpu::BindGroup,
    add: wgpu::BindGroup,
}

/// A uniform cell grid over a fixed region, for `n` particles, built on the device.
pub struct GpuGrid {
    n: usize,
    dims: [u32; 3],
    ncells: usize,
    cells: wgpu::ComputePipeline,
    cells_bind: wgpu::BindGroup,
    scan_blocks: wgpu::ComputePipeline,
    add_offsets: wgpu::ComputePipeline,
    levels: Vec<ScanLevel>,
    scatter: wgpu::ComputePipeline,
    scatter_bind: wgpu::BindGroup,
    sort_cells: wgpu::ComputePipeline,
    sort_bind: wgpu::BindGroup,
    /// Cell of each particle.
    pub cell_of: wgpu::Buffer,
    /// `cell_start[c]..cell_start[c + 1]` is cell `c`'s range of `sorted` (`ncells + 1` entries).
    pub cell_start: wgpu::Buffer,
    cursor: wgpu::Buffer,
    /// Particle indices in cell order.
    pub sorted: wgpu::Buffer,
    outside: wgpu::Buffer,
}

impl GpuGrid {
    /// A grid covering `[lower, upper]` with cells of edge `cell_size` (the cell count and
    /// numbering of [`crate::neighbour::CellGrid::new`]) for the `n` positions in `x`, particle
    /// `i`'s `D` coordinates at the real `offset + i * stride`.
    #[allow(clippy::too_many_arguments)]
    pub fn new<const D: usize>(
        gpu: &Gpu,
        lower: Vector<D>,
        upper: Vector<D>,
        cell_size: f64,
        n: usize,
        x: &wgpu::Buffer,
        stride: usize,
        offset: usize,
    ) -> GpuGrid {
        let mut dims = [1u32; 3];
        for a in 0..D {
            dims[a] = (((upper[a] - lower[a]) / cell_size).ceil() as u32).max(1);
        }
        let ncells: usize = dims.iter().map(|&d| d as usize).product();
        let geometry = gpu.real_struct(
            "grid geometry",
            &GridParams {
                origin: xyz(&lower),
                inverse_cell: 1.0 / cell_size,
            },
        );
        let sizes = gpu.u32_struct(
            "grid sizes",
            &GridSizes {
                dims,
                n: n as u32,
                cells: ncells as u32,
            },
        );
        let cell_of = gpu.zeroed("cell_of", 4 * n as u64);
        let cell_start = gpu.zeroed("cell_start", 4 * (ncells as u64 + 1));
        let cursor = gpu.zeroed("cursor", 4 * (ncells as u64 + 1));
        let sorted = gpu.zeroed("sorted", 4 * n as u64);
        let outside = gpu.storage("outside", &u32_bytes(&[u32::MAX; outside::COUNT]));
        let grid_source = format!(
            "const DIM: u32 = {D}u;\nconst X_STRIDE: u32 = {stride}u;\nconst X_OFFSET: u32 = {offset}u;\n{}{}\n{}\n{}",
            outside_wgsl(),
            GridSizes::wgsl(),
            GridParams::wgsl(),
            include_str!("shaders/grid.wgsl")
        );
        let cells = gpu.pipeline("cells", &grid_source, "cells");
        let cells_bind = gpu.bind(
            &cells,
            &[x, &geometry, &sizes, &cell_of, &cell_start, &outside],
        );
        let scan_source = format!("{}\n{}", Count::wgsl(), include_str!("shaders/scan.wgsl"));
        let scan_blocks = gpu.pipeline("scan_blocks", &scan_source, "scan_blocks");
        let add_offsets = gpu.pipeline("add_offsets", &scan_source, "add_offsets");
        // The levels of the scan: the counts, then the block totals of each level until one
        // block holds them all.
        let mut levels = Vec::new();
        let mut len = ncells + 1;
        let mut data = cell_start.clone();
        loop {
            let blocks = len.div_ceil(SCAN_BLOCK);
            let totals = gpu.zeroed("scan totals", 4 * blocks as u64);
            let level_sizes = gpu.u32_struct("scan sizes", &Count { n: len as u32 });
            let scan = gpu.bind(&scan_blocks, &[&level_sizes, &data, &totals]);
            let add = gpu.bind(&add_offsets, &[&level_sizes, &data, &totals]);
            levels.push(ScanLevel { len, scan, add });
            if blocks == 1 {
                break;
            }
            len = blocks;
            data = totals;
        }
        let cell_counts = CellCounts::wgsl();
        let scatter_source = format!("{cell_counts}\n{}", include_str!("shaders/scatter.wgsl"));
        let scatter = gpu.pipeline("scatter", &scatter_source, "scatter");
        let counts = gpu.u32_struct(
            "scatter sizes",
            &CellCounts {
                n: n as u32,
                cells: ncells as u32,
            },
        );
        let scatter_bind = gpu.bind(&scatter, &[&counts, &cell_of, &cursor, &sorted]);
        let sort_cells = gpu.pipeline(
            "sort_cells",
            &format!("{cell_counts}\n{}", include_str!("shaders/sort_cells.wgsl")),
            "sort_cells",
        );
        let sort_bind = gpu.bind(&sort_cells, &[&counts, &cell_start, &sorted]);
        GpuGrid {
            n,
            dims,
            ncells,
            cells,
            cells_bind,
            scan_blocks,
            add_offsets,
            levels,
            scatter,
            scatter_bind,
            sort_cells,
            sort_bind,
            cell_of,
            cell_start,
            cursor,
            sorted,
            outside,
        }
    }

    /// Bytes of the per-particle and per-cell buffers.
    pub fn bytes(&self) -> u64 {
        [&self.cell_of, &self.cell_start, &self.cursor, &self.sorted]
            .iter()
            .map(|b| b.size())
            .sum()
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.ncells
    }

    /// Cells along each axis (1 beyond the dimension) and their product.
    pub fn dims(&self) -> ([u32; 3], usize) {
        (self.dims, self.ncells)
    }

    /// Records a rebuild of the cell list on the current positions into `encoder`. A particle
    /// outside the grid lowers the index kept in the outside flag, which holds from the grid's
    /// creation (or the last [`GpuGrid::build`]) on: such a particle is a failure of the run.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.cell_start, 0, None);
        Gpu::dispatch(encoder, &self.cells, &self.cells_bind, groups(self.n));
        for level in &self.levels {
            Gpu::dispatch(
                encoder,
                &self.scan_blocks,
                &level.scan,
                level.len.div_ceil(SCAN_BLOCK) as u32,
            );
        }
        // The top level is one block, complete after its scan; each level below adds the
        // scanned totals of the level above.
        for level in self.levels.iter().rev().skip(1) {
            Gpu::dispatch(
                encoder,
                &self.add_offsets,
                &level.add,
                level.len.div_ceil(SCAN_BLOCK) as u32,
            );
        }
        encoder.copy_buffer_to_buffer(&self.cell_start, 0, &self.cursor, 0, None);
        Gpu::dispatch(encoder, &self.scatter, &self.scatter_bind, groups(self.n));
        Gpu::dispatch(
            encoder,
            &self.sort_cells,
            &self.sort_bind,
            groups(self.ncells),
        );
    }

    /// Rebuilds the cell list now; the error names the lowest-index particle outside the grid.
    pub fn build(&self, gpu: &Gpu) -> Result<Result<(), OutsideGrid>, GpuError> {
        gpu.queue
            .write_buffer(&self.outside, 0, &u32_bytes(&[u32::MAX; outside::COUNT]));
        let mut encoder = gpu.encoder();
        self.encode(&mut encoder);
        gpu.submit(encoder);
        Ok(match self.read_outside(gpu)? {
            None => Ok(()),
            Some(index) => Err(OutsideGrid { index }),
        })
    }

    /// The lowest index of a particle found outside the grid by the builds since the last
    /// submission, read back.
    pub fn read_outside(&self, gpu: &Gpu) -> Result<Option<usize>, GpuError> {
        let v = gpu.read_u32(&self.outside, outside::COUNT)?[outside::LOWEST];
        Ok((v != u32::MAX).then_some(v as usize))
    }

    /// The cell start offsets (`cells() + 1` entries), read back.
    pub fn read_cell_start(&self, gpu: &Gpu) -> Result<Vec<u32>, GpuError> {
        gpu.read_u32(&self.cell_start, self.ncells + 1)
    }

    /// The particle indices in cell order, read back.
    pub fn read_sorted(&self, gpu: &Gpu) -> Result<Vec<u32>, GpuError> {
        gpu.read_u32(&self.sorted, self.n)
    }
}
