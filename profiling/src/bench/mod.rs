//! `sluice bench`'s figures: a case per particle count, pipeline and thread count, its
//! table row and the scaling chart (the paper's Figure 11). The command line runs the
//! cases, each in a child process of its own, and prints what these make of them.

mod case;
mod chart;
mod table;

pub use case::{Case, Figures, RunSummary, backend_list, fastest, parse_count, speedups};
pub use chart::scaling_svg;
pub use table::{header, row, table};
