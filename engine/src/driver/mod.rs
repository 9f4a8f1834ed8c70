//! The run driver: one step loop (`drive`), the observers that see a run through it,
//! the clock they fire on, and the files a run leaves.

mod clock;
mod disk;
mod error;
mod interrupt;
mod lock;
mod observer;
mod profile;
mod recorder;
mod restart;
mod run_log;
mod simulate;
mod summary;

pub use clock::{Clock, next_multiple};
pub use disk::{Writes, estimate as estimate_writes};
pub use error::RunError;
pub use interrupt::{requests as interrupt_requests, stopped_at};
pub use lock::{PARTIAL, remove_partial};
pub use observer::{Observer, Stop, drive};
pub use profile::{profile_report, write_profile};
pub use recorder::{COLLECTION, GAUGES, Recorder, SnapshotFile};
pub use restart::{
    Resume, fingerprint, kept as kept_checkpoints, load as load_checkpoint, restore, resume,
    save as save_checkpoint, save_manifest, save_piece, target as restart_target,
};
pub use run_log::RunLog;
pub use simulate::{Finished, Options, Origin, install_profiler, prepare_output, simulate};
pub use summary::{Counted, RankShare, Share, Summary, peak_rss};
