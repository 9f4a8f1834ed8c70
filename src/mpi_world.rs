//! The MPI transport of a distributed run (`--features mpi`): `comm::Comm` over rsmpi's
//! world communicator.

use mpi::collective::SystemOperation;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use sluice_engine::comm::Comm;
use std::sync::Mutex;

use crate::CliError;

/// Tags of the two directions of a swap, so a message down is never taken for one up.
const DOWN: i32 = 1;
const UP: i32 = 2;

/// Bytes MPI keeps beside each buffered message (`MPI_BSEND_OVERHEAD` in Open MPI's
/// `mpi.h` is 128; twice that leaves room for other builds).
const BSEND_OVERHEAD: usize = 256;

pub struct Mpi {
    world: SimpleCommunicator,
    /// This rank's index among the ranks on its node (its GPU, under `--backend gpu`).
    local: usize,
    /// Finalizes MPI when dropped, after the run; holds the buffer `post`'s buffered
    /// sends are copied into.
    universe: Mutex<Universe>,
    /// What `post` could not buffer (past MPI's 2 GiB buffer), sent by `collect`'s
    /// blocking swap instead.
    unposted: Mutex<Option<(Vec<u8>, Vec<u8>)>>,
}

// SAFETY: MPI is initialized at the `Serialized` threading level, and every call goes
// through this type from the thread that runs the step's systems, one at a time (the
// pipeline runs them in order; rayon's workers never touch the communicator).
unsafe impl Send for Mpi {}
unsafe impl Sync for Mpi {}

impl Mpi {
    pub fn init() -> Result<Mpi, CliError> {
        let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Serialized)
            .ok_or_else(|| CliError::Other("MPI was already initialized".into()))?;
        let world = universe.world();
        let local = world.split_shared(world.rank()).rank() as usize;
        Ok(Mpi {
            world,
            local,
            universe: Mutex::new(universe),
            unposted: Mutex::new(None),
        })
    }

    /// What rank - 1 sent up and rank + 1 sent down (empty where there is none),
    /// waiting for each.
    fn receive(&self) -> (Vec<u8>, Vec<u8>) {
        let (r, n) = (self.world.rank(), self.world.size());
        let from_low = match r > 0 {
            true => self.world.process_at_rank(r - 1).receive_vec_with_tag(UP).0,
            false => Vec::new(),
        };
        let from_high = match r + 1 < n {
            true => {
                self.world
                    .process_at_rank(r + 1)
                    .receive_vec_with_tag(DOWN)
                    .0
            }
            false => Vec::new(),
        };
        (from_low, from_high)
    }
}

impl Comm for Mpi {
    fn local_rank(&self) -> usize {
        self.local
    }

    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn swap(&self, low: Vec<u8>, high: Vec<u8>) -> (Vec<u8>, Vec<u8>) {
        let (r, n) = (self.world.rank(), self.world.size());
        mpi::request::scope(|scope| {
            let down = (r > 0).then(|| {
                self.world
                    .process_at_rank(r - 1)
                    .immediate_send_with_tag(scope, &low[..], DOWN)
            });
            let up = (r + 1 < n).then(|| {
                self.world
                    .process_at_rank(r + 1)
                    .immediate_send_with_tag(scope, &high[..], UP)
            });
            let came = self.receive();
            for request in [down, up].into_iter().flatten() {
                request.wait();
            }
            came
        })
    }

    /// Buffered sends (`MPI_Bsend`): each returns once its message is copied into the
    /// attached buffer, whether or not the neighbour has posted its receive. The buffer
    /// grows to twice the largest pair of messages yet, so it is attached again rarely;
    /// growing waits for the messages still in it, which their neighbours take in the
    /// `collect` before their own next `post`.
    fn post(&self, low: Vec<u8>, high: Vec<u8>) {
        let (r, n) = (self.world.rank(), self.world.size());
        let need = low.len() + high.len() + 2 * BSEND_OVERHEAD;
        let mut universe = self.universe.lock().expect("one thread posts");
        if universe.buffer_size() < need {
            let size = 2 * need;
            if i32::try_from(size).is_err() {
                *self.unposted.lock().expect("one thread posts") = Some((low, high));
                return;
            }
            universe.set_buffer_size(size);
        }
        if r > 0 {
            self.world
                .process_at_rank(r - 1)
                .buffered_send_with_tag(&low[..], DOWN);
        }
        if r + 1 < n {
            self.world
                .process_at_rank(r + 1)
                .buffered_send_with_tag(&high[..], UP);
        }
    }

    fn collect(&self) -> (Vec<u8>, Vec<u8>) {
        if let Some((low, high)) = self.unposted.lock().expect("one thread posts").take() {
            return self.swap(low, high);
        }
        self.receive()
    }

    fn min_f32(&self, x: f32) -> f32 {
        let mut all = vec![0u32; self.size()];
        self.world.all_gather_into(&x.to_bits(), &mut all[..]);
        all.into_iter()
            .map(f32::from_bits)
            .fold(
                f32::INFINITY,
                |a, b| if b < a || b.is_nan() { b } else { a },
            )
    }

    fn sum_f32s(&self, values: &mut [f32]) {
        let mine = values.to_vec();
        self.world
            .all_reduce_into(&mine[..], values, SystemOperation::sum());
    }

    fn sum_u64(&self, x: u64) -> u64 {
        let mut sum = 0u64;
        self.world
            .all_reduce_into(&x, &mut sum, SystemOperation::sum());
        sum
    }

    fn sum_u64s(&self, values: &mut [u64]) {
        let mine = values.to_vec();
        self.world
            .all_reduce_into(&mine[..], values, SystemOperation::sum());
    }
}
