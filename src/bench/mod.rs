//! `sluice bench`: steps/s and PIPS against particle count and pipeline (the paper's
//! Figure 11), each case in a child process of its own.

mod cases;
mod target;

pub use cases::{backend_list, bench};
