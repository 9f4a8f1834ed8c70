//! Output files, each written to a temporary file beside its target and renamed into
//! place, so an interrupted run leaves whole files or none. The files that grow with
//! the run (`gauges.csv`, `run.log`, the `.pvd` collection) are appended to instead,
//! at a length the writer keeps, and cut back to it when a write fails.

mod atomic;
mod checkpoint;
mod gauges;
mod pvd;
mod pvtp;
mod vtk;

pub use atomic::{append_at, write_atomic};
pub use checkpoint::{
    Checkpoint, CheckpointError, Context, Header, Schedule, write_checkpoint, write_manifest,
};
pub use gauges::{append_gauges, cut_back, read_gauges, whole_series};
pub use pvd::{CollectionEntry, append_collection, read_collection, write_collection};
pub use pvtp::write_parallel_snapshot;
pub use vtk::write_snapshot;
