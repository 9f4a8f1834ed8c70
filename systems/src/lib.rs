//! The SPH systems, one module per system, each named by one verb. A module holds the
//! system's declaration (`system.rs`: name, category, the fields it reads and writes,
//! which are all its code can reach, through the executor's `View`), its CPU twin
//! (`cpu.rs`, rayon) and its GPU twin (`gpu.rs`, `shaders/<verb>.wgsl`), which the
//! parity tests hold to the CPU's results.

mod assemble;
pub mod lanes;
pub mod link;
pub mod neighbours;
pub mod packed;
pub mod pick;
mod runnable;
pub mod score_run;

pub mod agree;
pub mod bin;
pub mod collect;
pub mod confine;
pub mod correct;
pub mod deflect;
pub mod exchange;
pub mod exclude;
pub mod filter;
pub mod integrate;
pub mod interact;
pub mod migrate;
pub mod mirror;
pub mod predict;
pub mod probe;
pub mod rebalance;
pub mod reduce;
pub mod refresh;
pub mod reorder;
pub mod sort;
pub mod stress;
pub mod tabulate;

pub use assemble::{apply_backends, assemble, assemble_distributed};
pub use runnable::{apply_backend_spec, backend_spec, simulation, simulation_on_ranks};
