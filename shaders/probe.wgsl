// Gauges, the GPU twin of `systems/src/probe/cpu.rs`: water heights (eq. 5) and wall
// pressures (eq. 8, and fluid-side). Pass `scan`: one thread per (height gauge, scan
// point) for the fluid mass at the point, then one per pressure gauge for both of its
// pressures. Pass `pick`: one thread per height gauge walks its points from the top
// down, as the CPU does, to the first one over the limit. `out` is the gauge log's row.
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
    _pad0: u32,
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
fn scan(@builtin(global_invocation_id) id: vec3<u32>) {
    let scans = setup.heights * setup.stride;
    if (id.x < scans) {
        let g = id.x / setup.stride;
        let k = id.x % setup.stride;
        let gauge = gauges[g];
        if (k >= gauge.points) {
            return;
        }
        var point = gauge.at.xyz;
        point[setup.up] = scan_height(k, gauge.at[setup.up]);
        // m sum_b V_b W_pb, V_b = m / rho_b.
        masses[id.x] = params.mass * (params.mass * sums_near(point, grid.ncells).y);
        return;
    }
    let j = id.x - scans;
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
fn pick(@builtin(global_invocation_id) id: vec3<u32>) {
    let g = id.x;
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
