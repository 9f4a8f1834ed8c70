//! Output files, each written to a temporary file beside its target and renamed into
//! place, so an interrupted run leaves whole files or none.

mod atomic;
mod checkpoint;
mod pvd;
mod pvtp;
mod vtk;

pub use atomic::write_atomic;
pub use checkpoint::{
    Checkpoint, CheckpointError, Context, Header, Schedule, write_checkpoint, write_manifest,
};
pub use pvd::{CollectionEntry, read_collection, write_collection};
pub use pvtp::write_parallel_snapshot;
pub use vtk::write_snapshot;
