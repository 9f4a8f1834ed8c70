// The interaction, the GPU twin of `systems/src/interact/cpu.rs`: momentum, continuity,
// artificial viscosity and XSPH for every fluid particle, one thread per particle,
// gathering from its neighbours in the same order as the CPU.
#include "common/params.wgsl"
#include "common/physics.wgsl"

// Which particles to process: fluid ones are `first .. first + count` (sorted).
struct Sweep {
    first: u32,
    count: u32,
    xsph: u32,
    reach: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> grid: Grid;
@group(0) @binding(2) var<uniform> sweep: Sweep;
@group(0) @binding(3) var<storage, read> pos: array<f32>;
@group(0) @binding(4) var<storage, read> vel: array<f32>;
@group(0) @binding(5) var<storage, read> rho: array<f32>;
@group(0) @binding(6) var<storage, read> press: array<f32>;
@group(0) @binding(7) var<storage, read> key: array<u32>;
@group(0) @binding(8) var<storage, read> cell_begin: array<u32>;
// Outputs, full columns (only the fluid particles' entries are written).
@group(0) @binding(9) var<storage, read_write> acc: array<f32>;
@group(0) @binding(10) var<storage, read_write> drho: array<f32>;
@group(0) @binding(11) var<storage, read_write> visc_max: array<f32>;
@group(0) @binding(12) var<storage, read_write> vel_move: array<f32>;
// Pairs per fluid particle, indexed from the first one.
@group(0) @binding(13) var<storage, read_write> pairs: array<u32>;

fn pos_of(i: u32) -> vec3<f32> {
    return vec3<f32>(pos[3u * i], pos[3u * i + 1u], pos[3u * i + 2u]);
}

fn vel_of(i: u32) -> vec3<f32> {
    return vec3<f32>(vel[3u * i], vel[3u * i + 1u], vel[3u * i + 2u]);
}

fn lo(c: u32) -> u32 {
    return select(c - sweep.reach, 0u, c < sweep.reach);
}

fn hi(c: u32, n: u32) -> u32 {
    return min(c + sweep.reach, n - 1u);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= sweep.count) {
        return;
    }
    let a = sweep.first + id.x;
    let p = params;
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let visc_k = -p.alpha * p.h;
    let pa = pos_of(a);
    let va = vel_of(a);
    let rhoa = rho[a];
    let pra = press[a] / (rhoa * rhoa);
    let ca = sound_speed(p, rhoa);

    let cell = key[a] % grid.ncells;
    let cx = cell % grid.dims.x;
    let cy = (cell / grid.dims.x) % grid.dims.y;
    let cz = cell / grid.dims.x / grid.dims.y;
    let x0 = lo(cx);
    let x1 = hi(cx, grid.dims.x);

    var f = vec3<f32>(0.0);
    var d = 0.0;
    var visc = 0.0;
    var xsph = vec3<f32>(0.0);
    var n = 0u;
    // Boundary rows (keys 0..ncells) first, then fluid rows, as the CPU.
    for (var pass_ = 0u; pass_ < 2u; pass_ = pass_ + 1u) {
        let offset = pass_ * grid.ncells;
        for (var z = lo(cz); z <= hi(cz, grid.dims.z); z = z + 1u) {
            for (var y = lo(cy); y <= hi(cy, grid.dims.y); y = y + 1u) {
                let row = grid.dims.x * (y + grid.dims.y * z);
                let start = cell_begin[offset + row + x0];
                let end = cell_begin[offset + row + x1 + 1u];
                for (var b = start; b < end; b = b + 1u) {
                    let dr = pa - pos_of(b);
                    let r2 = dot(dr, dr);
                    if (!(r2 < four_h2) || b == a) {
                        continue;
                    }
                    n = n + 1u;
                    let q = sqrt(r2) * inv_h;
                    let t = 1.0 - 0.5 * q;
                    let grad = dr * (p.kernel_f * t * t * t);
                    let rhob = rho[b];
                    let prb = press[b] / (rhob * rhob);
                    let vab = va - vel_of(b);
                    let dvr = dot(vab, dr);
                    let dvr_r2 = dvr / (r2 + p.eta2);
                    visc = max(visc, abs(dvr_r2));
                    let inv_rab = 1.0 / (rhoa + rhob);
                    var pi = 0.0;
                    if (dvr < 0.0) {
                        pi = visc_k * (ca + sound_speed(p, rhob)) * dvr_r2 * inv_rab;
                    }
                    f = f - grad * (p.mass * (prb + pra + pi));
                    d = d + p.mass * dot(vab, grad);
                    if (sweep.xsph != 0u && b >= sweep.first) {
                        let t2 = t * t;
                        xsph = xsph - vab * (p.kernel_w * t2 * t2 * (2.0 * q + 1.0) * inv_rab);
                    }
                }
            }
        }
    }
    let out = a;
    let total = f + p.gravity.xyz;
    acc[3u * out] = total.x;
    acc[3u * out + 1u] = total.y;
    acc[3u * out + 2u] = total.z;
    drho[out] = d;
    visc_max[out] = visc;
    pairs[id.x] = n;
    if (sweep.xsph != 0u) {
        let v = va + xsph * (2.0 * p.mass * p.xsph_eps);
        vel_move[3u * out] = v.x;
        vel_move[3u * out + 1u] = v.y;
        vel_move[3u * out + 2u] = v.z;
    }
}
