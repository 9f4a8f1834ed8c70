// mDBC, the GPU twin of `systems/src/mirror/cpu.rs`: the density of every boundary
// particle with a ghost offset from the fluid around its ghost node (the first-order
// corrected kernel, the Shepard fallback, rho0 with no fluid near), and its pressure;
// one thread per boundary particle, the same operations in the same order as the CPU.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

// Group 0, generated from `BINDINGS` in `systems/src/mirror/gpu.rs`:
#bindings

// DualSPHysics' fixed threshold on the unscaled determinant (`DET_MIN`).
const DET_MIN: f32 = 1e-3;
// The kernel sum below which a ghost's fluid is too sparse (`SPARSE`).
const SPARSE: f32 = 0.1;

// As `bin.wgsl`: a product, truncated and clamped into the grid.
fn coord(x: f32, origin: f32, n: u32) -> u32 {
    let c = max((x - origin) * grid.inv_cell, 0.0);
    return min(u32(c), n - 1u);
}

// The block of cells around the cell of a point (the ghost node need not be in its
// particle's cell).
fn block_at(p: vec3<f32>) -> Block {
    let cx = coord(p.x, grid.origin.x, grid.dims.x);
    let cy = coord(p.y, grid.origin.y, grid.dims.y);
    let cz = coord(p.z, grid.origin.z, grid.dims.z);
    return Block(
        block_lo(cx), block_hi(cx, grid.dims.x),
        block_lo(cy), block_hi(cy, grid.dims.y),
        block_lo(cz), block_hi(cz, grid.dims.z),
    );
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let boundary = boundary_range();
    let k = boundary.x + id.x;
    if (k >= boundary.y) {
        return;
    }
    let n = vec3<f32>(ghost[3u * k], ghost[3u * k + 1u], ghost[3u * k + 2u]);
    if (all(n == vec3<f32>(0.0))) {
        return;
    }
    let r = density_at(pos_of(k), n);
    rho[k] = r;
    press[k] = pressure(params, r);
    drho[k] = 0.0;
}

fn density_at(r: vec3<f32>, n: vec3<f32>) -> f32 {
    let p = params;
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let dim = p.dim;
    let size = dim + 1u;
    let g = r + n;
    // Rows: the kernel, then its derivative along each axis; columns: the density, its
    // gradient along each axis, then the right-hand side.
    var a: array<array<f32, 5>, 4>;
    let block = block_at(g);
    // Fluid rows only (keys ncells..2 ncells), z outermost, as the CPU.
    for (var z = block.z0; z <= block.z1; z = z + 1u) {
        for (var y = block.y0; y <= block.y1; y = y + 1u) {
            let row = block_row(block, grid.ncells, y, z);
            for (var b = row.x; b < row.y; b = b + 1u) {
                let dr = g - pos_of(b);
                let r2 = dot(dr, dr);
                if (!(r2 < four_h2)) {
                    continue;
                }
                let q = sqrt(r2) * inv_h;
                let w = kernel_value(p, q);
                let grad = dr * kernel_gradient_factor(p, q);
                let v = p.mass / rho[b];
                let vw = v * w;
                a[0][0] = a[0][0] + vw;
                a[0][dim + 1u] = a[0][dim + 1u] + p.mass * w;
                for (var i = 0u; i < dim; i = i + 1u) {
                    a[0][i + 1u] = a[0][i + 1u] - vw * dr[i];
                }
                for (var j = 0u; j < dim; j = j + 1u) {
                    let vg = v * grad[j];
                    a[j + 1u][0] = a[j + 1u][0] + vg;
                    a[j + 1u][dim + 1u] = a[j + 1u][dim + 1u] + p.mass * grad[j];
                    for (var i = 0u; i < dim; i = i + 1u) {
                        a[j + 1u][i + 1u] = a[j + 1u][i + 1u] - vg * dr[i];
                    }
                }
            }
        }
    }
    let shepard_num = a[0][dim + 1u];
    let shepard_den = a[0][0];
    if (shepard_den <= 0.0) {
        return p.rho0;
    }
    var ghost = shepard_num / shepard_den;
    if (shepard_den < SPARSE) {
        ghost = max(ghost, p.rho0);
    } else {
        ghost = corrected(a, size, ghost);
    }
    // The hydrostatic step back to the particle, as `density_at`.
    return density_for_pressure(p, pressure(p, ghost) - p.rho0 * dot(p.gravity.xyz, n));
}

// The corrected kernel's density at the ghost where `|det| >= DET_MIN`, else `shepard`.
fn corrected(system: array<array<f32, 5>, 4>, size: u32, shepard: f32) -> f32 {
    var a = system;
    // Gaussian elimination with partial pivoting, as `eliminate`.
    var det = 1.0;
    for (var col = 0u; col < size; col = col + 1u) {
        var pivot = col;
        for (var row = col + 1u; row < size; row = row + 1u) {
            if (abs(a[row][col]) > abs(a[pivot][col])) {
                pivot = row;
            }
        }
        if (pivot != col) {
            let t = a[pivot];
            a[pivot] = a[col];
            a[col] = t;
            det = -det;
        }
        let d = a[col][col];
        det = det * d;
        if (d == 0.0) {
            det = 0.0;
            break;
        }
        for (var row = col + 1u; row < size; row = row + 1u) {
            let f = a[row][col] / d;
            for (var c = col; c <= size; c = c + 1u) {
                a[row][c] = a[row][c] - f * a[col][c];
            }
        }
    }

    if (abs(det) >= DET_MIN) {
        // Back substitution, as `back_substitute`: only the density is needed.
        var x: array<f32, 4>;
        for (var i = 0u; i < size; i = i + 1u) {
            let row = size - 1u - i;
            var s = a[row][size];
            for (var c = row + 1u; c < size; c = c + 1u) {
                s = s - a[row][c] * x[c];
            }
            x[row] = s / a[row][row];
        }
        return x[0];
    }
    return shepard;
}
