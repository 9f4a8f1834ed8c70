// The physics parameters: the twin of `engine/src/params.rs` (`Params`), checked member
// by member (names, offsets, size) by `systems/tests/shaders.rs`.
struct Params {
    gravity: vec4<f32>,
    domain_min: vec4<f32>,
    domain_max: vec4<f32>,
    h: f32,
    mass: f32,
    rho0: f32,
    inv_rho0: f32,
    tait_b: f32,
    c0: f32,
    alpha: f32,
    eta2: f32,
    kernel_w: f32,
    kernel_f: f32,
    cfl: f32,
    xsph_eps: f32,
    rho_min: f32,
    rho_max: f32,
    dt_min: f32,
    dp: f32,
    dim: u32,
    ddt_coef: f32,
    ddt_hydro: f32,
    _pad2: u32,
}

// The neighbour-list grid: the twin of `engine/src/grid.rs` (`GridUniform`).
struct Grid {
    origin: vec4<f32>,
    dims: vec4<u32>,
    inv_cell: f32,
    ncells: u32,
    count: u32,
    reach: u32,
}

// What GPU stages count during a step: the twin of `StepCounters`
// (`engine/src/gpu/columns.rs`), read back once at the end of the step.
// `pairs` is 64-bit as two words (WGSL has no 64-bit atomics): a u32 overflows at
// about 35M particles per step. `count_pairs` (`common/counters.wgsl`) carries into
// `pairs_hi`.
struct Counters {
    pairs_lo: atomic<u32>,
    pairs_hi: atomic<u32>,
    excluded: atomic<u32>,
    bad_boundary: atomic<u32>,
}

// Particle kinds (`engine/src/particles.rs`, `Kind`).
const KIND_BOUNDARY: u32 = 0u;
const KIND_FLUID: u32 = 1u;
const KIND_EXCLUDED: u32 = 2u;
