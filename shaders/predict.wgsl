// Symplectic's predictor, the GPU twin of `systems/src/predict/cpu.rs`: state n saved,
// fluid particles to r, v, rho at n+1/2, boundary particles' densities (kept at or
// above rho0), and the EOS.
#include "common/params.wgsl"
#include "common/physics.wgsl"
#include "common/neighbours.wgsl"

// Group 0, generated from `BINDINGS` in `systems/src/predict/gpu.rs`:
#bindings

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let fluid = fluid_range();
    let step_dt = dt[0];
    if (!takes_step(i, step_dt)) {
        return;
    }
    let half = 0.5 * step_dt;
    let is_fluid = i >= fluid.x;
    if (is_fluid) {
        let r = pos_of(i);
        let v = vel_of(i);
        let a = acc_of(i);
        let r_half = r + v * half;
        let v_half = v + a * half;
        set_pos_prev(i, r);
        set_vel_prev(i, v);
        set_pos(i, r_half);
        set_vel(i, v_half);
    }
    let rho_n = rho[i];
    var rho_next = rho_n + drho[i] * half;
    // Boundary particles never fall below rho0 (PHYSICS.md, DBC); not `max`, which
    // could turn a NaN into rho0 and hide it.
    if (!is_fluid && rho_next < params.rho0) {
        rho_next = params.rho0;
    }
    rho_prev[i] = rho_n;
    rho[i] = rho_next;
    press[i] = pressure(params, rho_next);
}
