//! Output files, each written to a temporary file beside its target and renamed into
//! place, so an interrupted run leaves whole files or none.

mod atomic;
mod vtk;

pub use atomic::write_atomic;
pub use vtk::write_snapshot;
