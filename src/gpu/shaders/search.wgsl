// The neighbour search of the passes over the device cell list (grid.wgsl), shared by every
// neighbour pass. A pass declares the bindings it reads: `sizes` and `params`, structs whose
// member `search` is the SearchSizes and SearchParams of gpu/params.rs, and `cell_start`; the
// host sets KERNEL. The cells within `reach` of a particle's cell
// form `search_rows()` rows along x, each a contiguous range of slots of `sorted`. Every pass
// binds the particles' `state` records.

fn cell_of_point(x: array<real, 3>) -> array<i32, 3> {
    var cell: array<i32, 3>;
    for (var a = 0u; a < DIM; a++) {
        cell[a] = i32(floor((x[a] - params.search.origin[a]) * params.search.inverse_cell));
    }
    return cell;
}

fn search_rows() -> i32 {
    let width = 2 * i32(sizes.search.reach) + 1;
    if (DIM == 3u) {
        return width * width;
    }
    return width;
}

// The slots [x, y) of `sorted` holding the particles of row `row` around `cell` (empty where the
// row lies outside the grid).
fn row_slots(cell: array<i32, 3>, row: i32) -> vec2<u32> {
    let reach = i32(sizes.search.reach);
    let width = 2 * reach + 1;
    let cy = cell[1] + row % width - reach;
    var cz = 0;
    if (DIM == 3u) {
        cz = cell[2] + row / width - reach;
    }
    let xlo = max(cell[0] - reach, 0);
    let xhi = min(cell[0] + reach, i32(sizes.search.dims[0]) - 1);
    if (cy < 0 || cy >= i32(sizes.search.dims[1]) || cz < 0 || cz >= i32(sizes.search.dims[2])
        || xlo > xhi) {
        return vec2<u32>(0u, 0u);
    }
    let first = u32(xlo) + sizes.search.dims[0] * (u32(cy) + sizes.search.dims[1] * u32(cz));
    let last = first + u32(xhi - xlo);
    return vec2<u32>(cell_start[first], cell_start[last + 1u]);
}

// The kernel W(r) of `KERNEL` (0 Wendland C2, 1 cubic spline; kernel/mod.rs, `Kernel::value`).
fn kernel_value(r: real) -> real {
    let q = r * (1.0 / params.search.h);
    if (q >= 2.0) {
        return 0.0;
    }
    if (KERNEL == 0u) {
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        return params.search.kernel_norm * t2 * t2 * (1.0 + 2.0 * q);
    }
    if (q >= 1.0) {
        let t = 2.0 - q;
        return params.search.kernel_norm * 0.25 * t * t * t;
    }
    return params.search.kernel_norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
}

// The kernel and its gradient factor (W, F), grad_i W = r_ij F, zero beyond the support
// (`Kernel::value_and_gradient_factor`).
fn kernel_value_and_factor(r: real) -> vec2<real> {
    let h = params.search.h;
    let norm = params.search.kernel_norm;
    let inv_h = 1.0 / h;
    let q = r * inv_h;
    if (KERNEL == 0u) {
        let t = max(1.0 - 0.5 * q, 0.0);
        let t3 = t * t * t;
        return vec2<real>(norm * t3 * t * (1.0 + 2.0 * q), -5.0 * norm * inv_h * inv_h * t3);
    }
    var w: real = 0.0;
    var dw: real = 0.0;
    if (q < 1.0) {
        w = norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
        dw = norm * inv_h * (-3.0 * q + 2.25 * q * q);
    } else if (q < 2.0) {
        let t = 2.0 - q;
        w = norm * 0.25 * t * t * t;
        dw = -0.75 * norm * inv_h * t * t;
    }
    var f: real = 0.0;
    if (r > 0.0) {
        f = dw / r;
    }
    return vec2<real>(w, f);
}

// The separation r_ij = x_i - x_j of a neighbour j (DIM components, the others zero) into r_ij,
// and its squared length.
fn separation(xi: array<real, 3>, j: u32, r_ij: ptr<function, array<real, 3>>) -> real {
    var r2: real = 0.0;
    for (var a = 0u; a < DIM; a++) {
        (*r_ij)[a] = xi[a] - state[j * STATE_STRIDE + X + a];
        r2 += (*r_ij)[a] * (*r_ij)[a];
    }
    return r2;
}
