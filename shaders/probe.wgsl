// Gauges, the GPU twin of `systems/src/probe/cpu.rs`: water heights (eq. 5), wall
// pressures (eq. 8, and fluid-side) and forces on bodies. Pass `scan`: one thread per
// (height gauge, scan point) for the fluid mass at the point, then one per pressure
// gauge for both of its pressures. Pass `pick`: one thread per height gauge walks its
// points from the top down, as the CPU does, to the first one over the limit. Pass
// `force`: one workgroup per force gauge. `out` is the gauge log's row.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

// `ProbeSetup` in `systems/src/probe/gpu.rs`.
struct Setup {
    // The scan's first point: the top of the domain.
    top: f32,
    // dp / 4.
    step: f32,
    // The mass limit of eq. 5 (0.5 m in 3D, 0.4 m in 2D).
    limit: f32,
    heights: u32,
    pressures: u32,
    // Scan points reserved per height gauge in `masses` (the most any gauge has).
    stride: u32,
    // The vertical axis: y in 2D, z in 3D.
    up: u32,
    forces: u32,
    dim: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// `GaugeGeometry` in `systems/src/probe/gpu.rs`: the height gauges, then the pressure
// gauges.
struct Gauge {
    // Height: a point of the vertical line, its vertical coordinate the scan's bottom.
    // Pressure: the sensor on the wall.
    at: vec4<f32>,
    // Pressure: the fluid-side point.
    fluid_at: vec4<f32>,
    // Height: scan points from the top down to the bottom, both included.
    points: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/probe/gpu.rs`:
#bindings

// The block of cells around a point, as `Grid::coords` clamps it into the grid.
fn block_at(point: vec3<f32>) -> Block {
    let c = (point - grid.origin.xyz) * grid.inv_cell;
    let x = min(u32(max(c.x, 0.0)), grid.dims.x - 1u);
    let y = min(u32(max(c.y, 0.0)), grid.dims.y - 1u);
    let z = min(u32(max(c.z, 0.0)), grid.dims.z - 1u);
    return block_around(x + grid.dims.x * (y + grid.dims.y * z));
}

// Sums over the particles of one kind (offset 0: boundary, ncells: fluid) within 2h of
// a point, in the CPU's order: x = sum W_pb, y = sum W_pb / rho_b,
// z = sum P_b W_pb, w = sum P_b W_pb / rho_b.
fn sums_near(point: vec3<f32>, offset: u32) -> vec4<f32> {
    let four_h2 = 4.0 * params.h * params.h;
    let block = block_at(point);
    var s = vec4<f32>(0.0);
    for (var z = block.z0; z <= block.z1; z = z + 1u) {
        for (var y = block.y0; y <= block.y1; y = y + 1u) {
            let row = block_row(block, offset, y, z);
            for (var b = row.x; b < row.y; b = b + 1u) {
                let dr = point - pos_of(b);
                let r2 = dot(dr, dr);
                if (!(r2 < four_h2)) {
                    continue;
                }
                let w = kernel_value(params, sqrt(r2) / params.h);
                let vw = w / rho[b];
                s = s + vec4<f32>(w, vw, press[b] * w, press[b] * vw);
            }
        }
    }
    return s;
}

// The k-th scan point's height: the CPU's running subtraction, not top - k step, so
// both scan the same points.
fn scan_height(k: u32, bottom: f32) -> f32 {
    var z = setup.top;
    for (var i = 0u; i < k; i = i + 1u) {
        z = max(z - setup.step, bottom);
    }
    return z;
}

@compute @workgroup_size(64)
fn scan(@builtin(global_invocation_id) gid: vec3<u32>) {
    let scans = setup.heights * setup.stride;
    if (gid.x < scans) {
        let g = gid.x / setup.stride;
        let k = gid.x % setup.stride;
        let gauge = gauges[g];
        if (k >= gauge.points) {
            return;
        }
        var point = gauge.at.xyz;
        point[setup.up] = scan_height(k, gauge.at[setup.up]);
        // m sum_b V_b W_pb, V_b = m / rho_b.
        masses[gid.x] = params.mass * (params.mass * sums_near(point, grid.ncells).y);
        return;
    }
    let j = gid.x - scans;
    if (j >= setup.pressures) {
        return;
    }
    let gauge = gauges[setup.heights + j];
    // Eq. 8 from the boundary particles, then the Shepard average of the fluid's.
    let wall = sums_near(gauge.at.xyz, 0u);
    let fluid = sums_near(gauge.fluid_at.xyz, grid.ncells);
    out[setup.heights + 2u * j] = select(0.0, wall.z / wall.x, wall.x > 0.0);
    out[setup.heights + 2u * j + 1u] = select(0.0, fluid.w / fluid.y, fluid.y > 0.0);
}

@compute @workgroup_size(64)
fn pick(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = gid.x;
    if (g >= setup.heights) {
        return;
    }
    let gauge = gauges[g];
    let base = g * setup.stride;
    let bottom = gauge.at[setup.up];
    var z = setup.top;
    var above = masses[base];
    if (above >= setup.limit) {
        out[g] = z;
        return;
    }
    var height = bottom;
    for (var k = 1u; k < gauge.points; k = k + 1u) {
        let below_z = max(z - setup.step, bottom);
        let below = masses[base + k];
        if (below >= setup.limit) {
            height = below_z + (z - below_z) * (below - setup.limit) / (below - above);
            break;
        }
        z = below_z;
        above = below;
    }
    out[g] = height;
}

// The fluid's force on boundary particle `b`: the terms of `interact` for each pair, in
// its order, with the body particle as b (`particle_force` in `cpu.rs`).
fn particle_force(b: u32) -> vec3<f32> {
    let p = params;
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let pb = pos_of(b);
    let vb = vel_of(b);
    let rhob = rho[b];
    let prb = press[b] / (rhob * rhob);
    let cb = sound_speed(p, rhob);
    let block = block_at(pb);
    var f = vec3<f32>(0.0);
    for (var z = block.z0; z <= block.z1; z = z + 1u) {
        for (var y = block.y0; y <= block.y1; y = y + 1u) {
            let row = block_row(block, grid.ncells, y, z);
            for (var a = row.x; a < row.y; a = a + 1u) {
                let dr = pos_of(a) - pb;
                let r2 = dot(dr, dr);
                if (!(r2 < four_h2)) {
                    continue;
                }
                let grad = dr * kernel_gradient_factor(p, sqrt(r2) * inv_h);
                let rhoa = rho[a];
                let pra = press[a] / (rhoa * rhoa);
                let vab = vel_of(a) - vb;
                let dvr = dot(vab, dr);
                let dvr_r2 = dvr / (r2 + p.eta2);
                let inv_rab = 1.0 / (rhoa + rhob);
                let pi = viscosity_pi(p, dvr, dvr_r2, sound_speed(p, rhoa), cb, inv_rab);
                f = f + grad * (p.mass * p.mass * (prb + pra + pi));
            }
        }
    }
    return f;
}

const FORCE_THREADS: u32 = 256u;

var<workgroup> partial_force: array<vec3<f32>, FORCE_THREADS>;

// Workgroup j sums the force on force gauge j's body: each thread over every 256th
// boundary particle, then a tree over the threads.
@compute @workgroup_size(FORCE_THREADS)
fn force(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let j = group.x;
    let body = bodies[j];
    let boundary = boundary_range();
    var f = vec3<f32>(0.0);
    for (var b = boundary.x + li; b < boundary.y; b = b + FORCE_THREADS) {
        if (id[b] >= body.x && id[b] < body.y) {
            f = f + particle_force(b);
        }
    }
    partial_force[li] = f;
    workgroupBarrier();
    for (var half = FORCE_THREADS / 2u; half > 0u; half = half / 2u) {
        if (li < half) {
            partial_force[li] = partial_force[li] + partial_force[li + half];
        }
        workgroupBarrier();
    }
    if (li == 0u) {
        let base = setup.heights + 2u * setup.pressures + setup.dim * j;
        let total = partial_force[0];
        for (var k = 0u; k < setup.dim; k = k + 1u) {
            out[base + k] = total[k];
        }
    }
}
