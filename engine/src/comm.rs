//! How the ranks of a distributed run talk: a neighbour swap (each rank's slab touches
//! the one below and the one above it) and the global reductions a step needs (the dt
//! every rank must take, the counters the summary sums).
//!
//! `Solo` is one process. `Local` runs several ranks as threads of one process, over
//! channels: the distributed pipeline is tested with it on any machine, MPI or not, and
//! an MPI transport implements the same trait.

use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Barrier, Mutex};

pub trait Comm: Send + Sync {
    fn rank(&self) -> usize;
    fn size(&self) -> usize;

    /// This rank's index among those on its machine: which of its GPUs it takes. Every
    /// rank of a `Local` world is on one machine.
    fn local_rank(&self) -> usize {
        self.rank()
    }

    /// Sends `low` to rank - 1 and `high` to rank + 1 and returns what those two sent
    /// this rank (`(from_low, from_high)`; empty where there is no such rank, and what
    /// would go to it is dropped). Every rank calls it at the same point of the step.
    fn swap(&self, low: Vec<u8>, high: Vec<u8>) -> (Vec<u8>, Vec<u8>) {
        self.post(low, high);
        self.collect()
    }

    /// The first half of `swap`: sends `low` and `high` and returns without waiting for
    /// the neighbours, so the rank can work while the messages travel. Each `post` is
    /// followed by one `collect` before the next exchange of any kind.
    fn post(&self, low: Vec<u8>, high: Vec<u8>);

    /// The second half of `swap`: waits for what the neighbours posted and returns it.
    fn collect(&self) -> (Vec<u8>, Vec<u8>);

    /// The smallest `x` over all ranks.
    fn min_f32(&self, x: f32) -> f32;

    /// The sum of `x` over all ranks.
    fn sum_u64(&self, x: u64) -> u64;

    /// Each entry of `values` summed over all ranks (every rank passes as many): a gauge
    /// row, each gauge read by the rank that owns it and 0 elsewhere, or a partial sum.
    fn sum_f32s(&self, values: &mut [f32]);

    /// Each entry of `values` summed over all ranks, exactly: a count per rank, or per
    /// cell plane (`rebalance`).
    fn sum_u64s(&self, values: &mut [u64]);
}

/// One process: no neighbours, and every reduction is the value itself.
#[derive(Clone, Copy, Debug, Default)]
pub struct Solo;

impl Comm for Solo {
    fn rank(&self) -> usize {
        0
    }

    fn size(&self) -> usize {
        1
    }

    fn post(&self, _low: Vec<u8>, _high: Vec<u8>) {}

    fn collect(&self) -> (Vec<u8>, Vec<u8>) {
        (Vec::new(), Vec::new())
    }

    fn min_f32(&self, x: f32) -> f32 {
        x
    }

    fn sum_u64(&self, x: u64) -> u64 {
        x
    }

    fn sum_f32s(&self, _values: &mut [f32]) {}

    fn sum_u64s(&self, _values: &mut [u64]) {}
}

/// What the ranks of a `Local` world share for their reductions: one slot per rank,
/// read once all have written (the barrier), then free again (a second barrier).
struct Board {
    slots: Mutex<Vec<Vec<u8>>>,
    barrier: Barrier,
}

/// Where a rank sends to one neighbour (none at the ends of the world).
type Outbox = Option<Sender<Vec<u8>>>;
/// Where it hears from one (a `Receiver` is not `Sync`; only this rank locks it).
type Inbox = Option<Mutex<Receiver<Vec<u8>>>>;

/// What a rank of a `Local` world says when a neighbour's end of a channel is gone.
const LOST: &str = "a neighbouring rank stopped";

/// One rank of a world of threads.
pub struct Local {
    rank: usize,
    size: usize,
    /// To rank - 1 and rank + 1.
    send: (Outbox, Outbox),
    /// From rank - 1 and rank + 1.
    receive: (Inbox, Inbox),
    board: Arc<Board>,
}

impl Local {
    /// A world of `size` ranks, one for each thread that will run one.
    pub fn world(size: usize) -> Vec<Local> {
        let board = Arc::new(Board {
            slots: Mutex::new(vec![Vec::new(); size]),
            barrier: Barrier::new(size),
        });
        // up[r] carries r -> r + 1, down[r] carries r + 1 -> r.
        let (mut up_tx, mut up_rx): (Vec<_>, Vec<_>) = (0..size.saturating_sub(1))
            .map(|_| {
                let (t, r) = channel();
                (Some(t), Some(r))
            })
            .unzip();
        let (mut down_tx, mut down_rx): (Vec<_>, Vec<_>) = (0..size.saturating_sub(1))
            .map(|_| {
                let (t, r) = channel();
                (Some(t), Some(r))
            })
            .unzip();
        (0..size)
            .map(|r| {
                let below = r.checked_sub(1);
                let above = (r + 1 < size).then_some(r);
                Local {
                    rank: r,
                    size,
                    send: (
                        below.and_then(|b| down_tx[b].take()),
                        above.and_then(|a| up_tx[a].take()),
                    ),
                    receive: (
                        below.and_then(|b| up_rx[b].take()).map(Mutex::new),
                        above.and_then(|a| down_rx[a].take()).map(Mutex::new),
                    ),
                    board: board.clone(),
                }
            })
            .collect()
    }

    /// Each entry of `values` summed over the ranks, in rank order from 0.
    fn sum_each<T>(&self, values: &mut [T])
    where
        T: bytemuck::Pod + Default + std::ops::AddAssign,
    {
        let all = self.gather(bytemuck::cast_slice(values).to_vec());
        values.fill(T::default());
        for bytes in all {
            let theirs: Vec<T> = bytemuck::pod_collect_to_vec(&bytes);
            for (v, t) in values.iter_mut().zip(theirs) {
                *v += t;
            }
        }
    }

    /// Every rank's `x`, in rank order.
    fn gather(&self, x: Vec<u8>) -> Vec<Vec<u8>> {
        self.board.slots.lock().expect("a rank panicked")[self.rank] = x;
        self.board.barrier.wait();
        let all = self.board.slots.lock().expect("a rank panicked").clone();
        self.board.barrier.wait();
        all
    }
}

impl Comm for Local {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    /// A channel's send never waits for the receiver.
    fn post(&self, low: Vec<u8>, high: Vec<u8>) {
        if let Some(s) = &self.send.0 {
            s.send(low).expect(LOST);
        }
        if let Some(s) = &self.send.1 {
            s.send(high).expect(LOST);
        }
    }

    fn collect(&self) -> (Vec<u8>, Vec<u8>) {
        let take = |r: &Inbox| {
            r.as_ref()
                .map(|r| r.lock().expect(LOST).recv().expect(LOST))
        };
        (
            take(&self.receive.0).unwrap_or_default(),
            take(&self.receive.1).unwrap_or_default(),
        )
    }

    fn min_f32(&self, x: f32) -> f32 {
        self.gather(x.to_le_bytes().to_vec())
            .into_iter()
            .map(|b| f32::from_le_bytes(b[..4].try_into().expect("4 bytes")))
            .fold(
                f32::INFINITY,
                |a, b| if b < a || b.is_nan() { b } else { a },
            )
    }

    fn sum_u64(&self, x: u64) -> u64 {
        self.gather(x.to_le_bytes().to_vec())
            .into_iter()
            .map(|b| u64::from_le_bytes(b[..8].try_into().expect("8 bytes")))
            .sum()
    }

    /// In rank order, from 0.
    fn sum_f32s(&self, values: &mut [f32]) {
        self.sum_each(values);
    }

    fn sum_u64s(&self, values: &mut [u64]) {
        self.sum_each(values);
    }
}

#[cfg(test)]
mod tests {
    use super::{Comm, Local, Solo};

    /// Runs `f` on every rank of a world of `n` threads; its results in rank order.
    fn on_world<T: Send>(n: usize, f: impl Fn(&Local) -> T + Sync) -> Vec<T> {
        std::thread::scope(|s| {
            let handles: Vec<_> = Local::world(n)
                .into_iter()
                .map(|c| {
                    let f = &f;
                    s.spawn(move || f(&c))
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        })
    }

    #[test]
    fn neighbours_swap_and_reductions_agree_on_every_rank() {
        for n in [1, 2, 4] {
            let got = on_world(n, |c| {
                let r = c.rank();
                let (low, high) = c.swap(
                    format!("{r} down").into_bytes(),
                    format!("{r} up").into_bytes(),
                );
                // Twice, so a swap's messages cannot be taken for the next one's.
                let again = c.swap(vec![r as u8], vec![r as u8]);
                let min = c.min_f32(10.0 - r as f32);
                let sum = c.sum_u64(r as u64 + 1);
                let mut row = [r as f32, 1.0];
                c.sum_f32s(&mut row);
                assert_eq!(row, [(n * (n - 1) / 2) as f32, n as f32]);
                let mut counts = vec![0u64; n];
                counts[r] = u64::MAX / 8 - r as u64;
                c.sum_u64s(&mut counts);
                assert_eq!(
                    counts,
                    (0..n as u64).map(|k| u64::MAX / 8 - k).collect::<Vec<_>>()
                );
                (
                    String::from_utf8(low).unwrap(),
                    String::from_utf8(high).unwrap(),
                    again,
                    min,
                    sum,
                )
            });
            for (r, (low, high, again, min, sum)) in got.into_iter().enumerate() {
                let want_low = if r > 0 {
                    format!("{} up", r - 1)
                } else {
                    String::new()
                };
                let want_high = if r + 1 < n {
                    format!("{} down", r + 1)
                } else {
                    String::new()
                };
                assert_eq!((low, high), (want_low, want_high), "rank {r} of {n}");
                let byte = |x: Option<usize>| x.map_or(vec![], |x| vec![x as u8]);
                assert_eq!(
                    again,
                    (byte(r.checked_sub(1)), byte((r + 1 < n).then_some(r + 1)))
                );
                assert_eq!(min, 10.0 - (n - 1) as f32);
                assert_eq!(sum, (n * (n + 1) / 2) as u64);
            }
        }
    }

    /// Every rank posts, then meets the others in a reduction, and only then collects:
    /// a `post` that waited for its neighbour's `collect` would never get there.
    #[test]
    fn a_post_returns_before_the_neighbour_collects() {
        let (done, results) = std::sync::mpsc::channel();
        for c in Local::world(3) {
            let done = done.clone();
            std::thread::spawn(move || {
                let r = c.rank() as u8;
                c.post(vec![r, 0], vec![r, 1]);
                let met = c.sum_u64(1);
                let got = c.collect();
                done.send((r, met, got)).unwrap();
            });
        }
        let mut got: Vec<_> = (0..3)
            .map(|_| {
                results
                    .recv_timeout(std::time::Duration::from_secs(60))
                    .expect("a post waited for its neighbour to collect")
            })
            .collect();
        got.sort();
        assert_eq!(
            got,
            vec![
                (0, 3, (vec![], vec![1, 0])),
                (1, 3, (vec![0, 1], vec![2, 0])),
                (2, 3, (vec![1, 1], vec![])),
            ]
        );
    }

    #[test]
    fn a_nan_anywhere_is_the_minimum() {
        let got = on_world(3, |c| c.min_f32(if c.rank() == 1 { f32::NAN } else { 1.0 }));
        assert!(got.iter().all(|x| x.is_nan()), "{got:?}");
        assert_eq!(Solo.min_f32(2.0), 2.0);
        assert_eq!(Solo.swap(vec![1], vec![2]), (vec![], vec![]));
    }
}
