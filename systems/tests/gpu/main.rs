//! CPU/GPU parity of every system with a GPU twin, on a real adapter (Mesa's lavapipe
//! in CI), one module per system. Without an adapter the tests print a SKIPPED line,
//! unless SLUICE_REQUIRE_GPU is set, which makes "no adapter" a failure. `lanes` is the
//! one CPU-only module: the vectorised CPU loops against the scalar one they mirror.

mod common;

mod bin;
mod confine;
mod correct;
mod counters;
mod declared;
mod deflect;
mod diffusion;
mod exclude;
mod filter;
mod integrate;
mod interact;
mod lanes;
mod mirror;
mod predict;
mod probe;
mod recording;
mod reduce;
mod reduce_halves;
mod reorder;
mod sort;
mod tabulate;
