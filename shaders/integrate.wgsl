// Verlet update (an Euler step every N_s steps), the GPU twin of
// `systems/src/integrate/cpu.rs`: positions, velocities and densities of fluid particles,
// densities of boundary particles (kept at or above rho0), and the EOS.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

struct Step {
    euler: u32,
    xsph: u32,
    _pad0: u32,
    _pad1: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/integrate/gpu.rs`:
#bindings

fn load3(i: u32, which: u32) -> vec3<f32> {
    let j = 3u * i;
    switch which {
        case 0u: { return vec3<f32>(acc[j], acc[j + 1u], acc[j + 2u]); }
        case 1u: { return vec3<f32>(vel_move[j], vel_move[j + 1u], vel_move[j + 2u]); }
        case 2u: { return vec3<f32>(vel[j], vel[j + 1u], vel[j + 2u]); }
        case 3u: { return vec3<f32>(vel_prev[j], vel_prev[j + 1u], vel_prev[j + 2u]); }
        default: { return vec3<f32>(pos[j], pos[j + 1u], pos[j + 2u]); }
    }
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let fluid = fluid_range();
    if (i >= fluid.y) {
        return;
    }
    let step_dt = dt[0];
    // A non-finite dt stops the run at the end of the step (`reduce`): leave the state
    // as it was, so that the host's search finds the particle at fault, not everyone.
    if (not_finite(step_dt)) {
        return;
    }
    let euler = step.euler != 0u;
    let is_fluid = i >= fluid.x;
    if (is_fluid) {
        let f = load3(i, 0u);
        let v = load3(i, 2u);
        var moved = v;
        if (step.xsph != 0u) {
            moved = load3(i, 1u);
        }
        let r = load3(i, 4u) + (moved * step_dt + f * (0.5 * step_dt * step_dt));
        var next = load3(i, 3u) + f * (2.0 * step_dt);
        if (euler) {
            next = v + f * step_dt;
        }
        let j = 3u * i;
        pos[j] = r.x;
        pos[j + 1u] = r.y;
        pos[j + 2u] = r.z;
        vel_prev[j] = v.x;
        vel_prev[j + 1u] = v.y;
        vel_prev[j + 2u] = v.z;
        vel[j] = next.x;
        vel[j + 1u] = next.y;
        vel[j + 2u] = next.z;
    }
    var rho_next = rho_prev[i] + drho[i] * (2.0 * step_dt);
    if (euler) {
        rho_next = rho[i] + drho[i] * step_dt;
    }
    // Boundary particles never fall below rho0 (PHYSICS.md, DBC); not `max`, which
    // could turn a NaN into rho0 and hide it.
    if (!is_fluid && rho_next < params.rho0) {
        rho_next = params.rho0;
    }
    rho_prev[i] = rho[i];
    rho[i] = rho_next;
    press[i] = pressure(params, rho_next);
}
