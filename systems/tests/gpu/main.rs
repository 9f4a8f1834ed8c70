//! CPU/GPU parity of every system with a GPU twin, on a real adapter (Mesa's lavapipe
//! in CI), one module per system. Without an adapter the tests print a SKIPPED line,
//! unless SLUICE_REQUIRE_GPU is set, which makes "no adapter" a failure.

mod common;

mod bin;
mod confine;
mod exclude;
mod filter;
mod integrate;
mod interact;
mod mirror;
mod probe;
mod recording;
mod reduce;
mod reorder;
mod sort;
mod tabulate;
