// Verlet update (an Euler step every N_s steps), the GPU twin of
// `systems/src/integrate/cpu.rs`: positions, velocities and densities of fluid particles,
// densities of boundary particles (kept at or above rho0), and the EOS.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"
#include "common/deflection.wgsl"

struct Step {
    euler: u32,
    xsph: u32,
    deflection: u32,
    _pad0: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/integrate/gpu.rs`:
#bindings

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let fluid = fluid_range();
    let step_dt = dt[0];
    if (!takes_step(i, step_dt)) {
        return;
    }
    let euler = step.euler != 0u;
    let is_fluid = i >= fluid.x;
    if (is_fluid) {
        let f = acc_of(i);
        let v = vel_of(i);
        var moved = v;
        if (step.xsph != 0u) {
            moved = vel_move_of(i);
        }
        let r0 = pos_of(i);
        let r = r0 + (moved * step_dt + f * (0.5 * step_dt * step_dt));
        var m = Motion(r, vel_prev_of(i) + f * (2.0 * step_dt));
        if (euler) {
            m.v = v + f * step_dt;
        }
        // On the axes `deflect` corrects (PHYSICS.md, no-penetration): v^n + delta.
        if (step.deflection != 0u) {
            m = deflected(deflection_of(i), r0, v, step_dt, m);
        }
        set_pos(i, m.r);
        set_vel_prev(i, v);
        set_vel(i, m.v);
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
