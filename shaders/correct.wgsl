// Symplectic's corrector, the GPU twin of `systems/src/correct/cpu.rs`: from the rates
// at n+1/2 and state n, fluid particles to r, v, rho at n+1 (the XSPH correction of the
// half step's velocity added to the displacement), boundary particles' densities (kept
// at or above rho0), and the EOS.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"
#include "common/deflection.wgsl"

struct Step {
    xsph: u32,
    deflection: u32,
    _pad0: u32,
    _pad1: u32,
}

// Group 0, generated from `BINDINGS` in `systems/src/correct/gpu.rs`:
#bindings

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let fluid = fluid_range();
    let step_dt = dt[0];
    if (!takes_step(i, step_dt)) {
        return;
    }
    let is_fluid = i >= fluid.x;
    if (is_fluid) {
        let rp = pos_prev_of(i);
        let vp = vel_prev_of(i);
        let a = acc_of(i);
        let next = vp + a * step_dt;
        var moved = rp + (vp + next) * (0.5 * step_dt);
        if (step.xsph != 0u) {
            let v_half = vel_of(i);
            let xsph = vel_move_of(i);
            moved += (xsph - v_half) * step_dt;
        }
        var m = Motion(moved, next);
        // On the axes `deflect` corrects (PHYSICS.md, no-penetration): v^n + delta.
        if (step.deflection != 0u) {
            m = deflected(deflection_of(i), rp, vp, step_dt, m);
        }
        set_pos(i, m.r);
        set_vel(i, m.v);
    }
    let eps = -(drho[i] / rho[i]) * step_dt;
    var rho_next = rho_prev[i] * (2.0 - eps) / (2.0 + eps);
    // Boundary particles never fall below rho0 (PHYSICS.md, DBC); not `max`, which
    // could turn a NaN into rho0 and hide it.
    if (!is_fluid && rho_next < params.rho0) {
        rho_next = params.rho0;
    }
    rho[i] = rho_next;
    press[i] = pressure(params, rho_next);
}
