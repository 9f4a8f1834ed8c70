// The interaction, the GPU twin of `systems/src/interact/cpu.rs`: momentum, continuity,
// artificial viscosity, XSPH and density diffusion for every fluid particle, one thread per particle,
// gathering from its neighbours in the same order as the CPU.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"
#include "common/counters.wgsl"

// `diffusion`: 0 without density diffusion, else `DiffusionRule::bits`
// (`systems/src/interact/diffusion.rs`): bit 1 none near walls, bit 2 boundary pairs,
// bit 3 hydrostatic correction.
// `halo_from`: on one rank of a distributed run, particles whose index before the sort
// (`halo_order`, the `order` column) is at least this are another rank's halo, left
// without rates or pairs (`Scope::halo` in `systems/src/interact/cpu.rs`); 0xffffffff
// in one process, where `halo_order` is a placeholder.
// `part`: 0 every fluid particle; else one half of an interaction split around a refresh
// (`Part` in `systems/src/interact/system.rs`): 1 leaves the particles whose cell plane
// along `axis` is below `below` or from `above` on (the cut layers), 2 the others.
struct Sweep {
    xsph: u32,
    diffusion: u32,
    halo_from: u32,
    part: u32,
    axis: u32,
    below: u32,
    above: u32,
    _pad: u32,
}

// Whether this sweep leaves particle `a` to the other half of a split interaction.
fn leaves(a: u32) -> bool {
    if (sweep.part == 0u) {
        return false;
    }
    let cell = key[a] % grid.ncells;
    let cx = cell % grid.dims.x;
    let cy = (cell / grid.dims.x) % grid.dims.y;
    let cz = cell / grid.dims.x / grid.dims.y;
    let plane = select(select(cz, cy, sweep.axis == 1u), cx, sweep.axis == 0u);
    let in_layers = plane < sweep.below || plane >= sweep.above;
    return in_layers != (sweep.part == 2u);
}

// Group 0, generated from `BINDINGS` in `systems/src/interact/gpu.rs`:
#bindings

var<workgroup> group_pairs: atomic<u32>;

// Pairs are summed per workgroup, then added once to the step's counter.
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let fluid = fluid_range();
    let a = fluid.x + id.x;
    if (a < fluid.y && !leaves(a)) {
        if (sweep.halo_from != 0xffffffffu && halo_order[a] >= sweep.halo_from) {
            leave_halo(a);
        } else {
            atomicAdd(&group_pairs, interact(a, fluid.x));
        }
    }
    workgroupBarrier();
    if (li == 0u) {
        count_pairs(atomicLoad(&group_pairs));
    }
}

// What a halo particle gets: no rates (`Sums::of_halo`).
fn leave_halo(a: u32) {
    set_acc(a, vec3<f32>(0.0));
    drho[a] = 0.0;
    visc_max[a] = 0.0;
    if (sweep.xsph != 0u) {
        set_vel_move(a, vel_of(a));
    }
}

// Rates of fluid particle `a`; returns its pairs. Fluid particles start at `first`.
fn interact(a: u32, first: u32) -> u32 {
    let p = params;
    let four_h2 = 4.0 * p.h * p.h;
    let inv_h = 1.0 / p.h;
    let pa = pos_of(a);
    let va = vel_of(a);
    let rhoa = rho[a];
    let pra = press[a] / (rhoa * rhoa);
    let ca = sound_speed(p, rhoa);

    let block = block_around(key[a]);

    var f = vec3<f32>(0.0);
    var d = 0.0;
    var visc = 0.0;
    var xsph = vec3<f32>(0.0);
    var n = 0u;
    let diffuse = sweep.diffusion != 0u;
    let none_near_walls = (sweep.diffusion & 2u) != 0u;
    let boundary_pairs = (sweep.diffusion & 4u) != 0u;
    let hydrostatic = (sweep.diffusion & 8u) != 0u;
    let up = p.dim - 1u;
    var diffusion = 0.0;
    var near_wall = false;
    // Boundary rows (keys 0..ncells) first, then fluid rows, as the CPU.
    for (var pass_ = 0u; pass_ < 2u; pass_ = pass_ + 1u) {
        let offset = pass_ * grid.ncells;
        for (var z = block.z0; z <= block.z1; z = z + 1u) {
            for (var y = block.y0; y <= block.y1; y = y + 1u) {
                let row = block_row(block, offset, y, z);
                for (var b = row.x; b < row.y; b = b + 1u) {
                    let dr = pa - pos_of(b);
                    let r2 = dot(dr, dr);
                    if (!(r2 < four_h2) || b == a) {
                        continue;
                    }
                    n = n + 1u;
                    let q = sqrt(r2) * inv_h;
                    let grad = dr * kernel_gradient_factor(p, q);
                    let rhob = rho[b];
                    let prb = press[b] / (rhob * rhob);
                    let vab = va - vel_of(b);
                    let dvr = dot(vab, dr);
                    let dvr_r2 = dvr / (r2 + p.eta2);
                    visc = max(visc, abs(dvr_r2));
                    let inv_rab = 1.0 / (rhoa + rhob);
                    let pi = viscosity_pi(p, dvr, dvr_r2, ca, sound_speed(p, rhob), inv_rab);
                    f = f - grad * (p.mass * (prb + pra + pi));
                    d = d + p.mass * dot(vab, grad);
                    if (sweep.xsph != 0u && b >= first) {
                        xsph = xsph - vab * xsph_weight(p, q, inv_rab);
                    }
                    if (diffuse) {
                        let boundary_b = b < first;
                        near_wall = near_wall || boundary_b;
                        let off = none_near_walls && near_wall;
                        if (!off && (!boundary_b || boundary_pairs)) {
                            let psi = diffusion_psi(p, rhoa, rhob, dr[up], hydrostatic);
                            diffusion = diffusion + diffusion_pair(p, psi, dot(dr, grad), r2, rhob);
                        }
                    }
                }
            }
        }
    }
    let out = a;
    let total = f + p.gravity.xyz;
    set_acc(out, total);
    if (diffuse && !(none_near_walls && near_wall)) {
        drho[out] = d + p.ddt_coef * diffusion;
    } else {
        drho[out] = d;
    }
    visc_max[out] = visc;
    if (sweep.xsph != 0u) {
        let v = va + xsph * (2.0 * p.mass * p.xsph_eps);
        set_vel_move(out, v);
    }
    return n;
}
