//! The memory a run of a scene will take, known from the scene's exact particle count
//! and cell table before any column is allocated, held against what the process may
//! have: the machine's available memory, the cgroup's limit and the address-space
//! limit (`ulimit -v`). A scene that does not fit is refused with both figures and the
//! dp that would, instead of aborting when an allocation fails minutes later.

use std::path::Path;

use super::model::{BoundaryKind, Integrator, Scene};
use super::stages::Footprint;

/// The process before the particles: code, the thread pool's stacks, the allocator.
const BASE: u64 = 8 << 20;

/// Bytes a particle costs at the peak of a CPU run (every column, the sort's and
/// reorder's scratch, the pair loops' buffers), fitted to `spheric_test2` runs at
/// 36k, 111k and 459k particles (13.3, 25.0 and 82.6 MB peak resident): 165 per
/// particle over 6.75 MB, less the 12 of the split position columns the vector search
/// read before it searched packed neighbourhoods. Symplectic's `pos_prev` and mDBC's
/// ghost offsets add a column of 12 bytes each, and their copies in the sort, measured
/// at 207 per particle with both and density diffusion. The no-penetration correction's
/// column is counted as one more option (12 bytes, no sort copy: an over-estimate).
const PER_PARTICLE: u64 = 153;
const PER_OPTION: u64 = 21;

/// A cell of the table: its first index, at 4 bytes, in each of two halves.
const PER_CELL: u64 = 8;

/// Bytes a particle costs on a GPU besides its host columns: its device copies of the
/// columns, the sort's and the pair loops' buffers. Measured on lavapipe, whose device
/// memory is the process's, as the peak resident set of a GPU run less the CPU run's
/// at 17k, 60k, 111k and 242k particles of `spheric_test2`: 158 per particle, over a
/// fixed 90 MB that is the software adapter's own (its compiled shaders).
pub const GPU_PER_PARTICLE: u64 = 160;
const SOFTWARE_ADAPTER: u64 = 90 << 20;

/// The device memory a GPU run of `particles` takes, in bytes; on an adapter that
/// shares the host's memory (`shared`: software or integrated), with what the adapter
/// itself takes there.
pub fn gpu_need(particles: usize, shared: bool) -> u64 {
    particles as u64 * GPU_PER_PARTICLE + if shared { SOFTWARE_ADAPTER } else { 0 }
}

/// What a GPU run of `particles` on an adapter that shares the host's memory needs
/// of it, or that and the tightest of `limits` (taken after the host's columns are
/// allocated), where it does not fit.
pub fn gpu_fits_shared(particles: usize, limits: &[Limit]) -> Result<u64, (u64, Limit)> {
    let need = gpu_need(particles, true);
    match limits.iter().min_by_key(|l| l.bytes) {
        Some(tight) if need > tight.bytes => Err((need, tight.clone())),
        _ => Ok(need),
    }
}

/// The memory a CPU run of `scene` will reach at its peak, in bytes.
pub fn need(scene: &Scene, footprint: &Footprint) -> u64 {
    let p = &scene.physics;
    let options = (p.integrator == Integrator::Symplectic) as u64
        + (p.boundary == BoundaryKind::Modified) as u64
        + p.no_penetration as u64;
    BASE + footprint.particles() as u64 * (PER_PARTICLE + options * PER_OPTION)
        + footprint.cells * PER_CELL
}

/// What the process may use, and what says so.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    pub bytes: u64,
    pub what: &'static str,
}

/// The limits this process runs under, each where it can be read.
pub fn limits() -> Vec<Limit> {
    let mut out = Vec::new();
    if let Some(kib) = field("/proc/meminfo", "MemAvailable:") {
        out.push(Limit {
            bytes: kib * 1024,
            what: "the machine's available memory (MemAvailable)",
        });
    }
    let cgroup = |name: &str| -> Option<u64> {
        std::fs::read_to_string(Path::new("/sys/fs/cgroup").join(name))
            .ok()?
            .trim()
            .parse()
            .ok()
    };
    if let Some(max) = cgroup("memory.max") {
        let used = cgroup("memory.current").unwrap_or(0);
        out.push(Limit {
            bytes: max.saturating_sub(used),
            what: "the cgroup's memory limit (memory.max, less memory.current)",
        });
    }
    if let Some(limit) = address_space_limit() {
        let used = field("/proc/self/status", "VmSize:").unwrap_or(0) * 1024;
        out.push(Limit {
            bytes: limit.saturating_sub(used),
            what: "the address-space limit (ulimit -v, less what the process maps now)",
        });
    }
    out
}

/// A `name  value kB` line of a /proc file.
fn field(path: &str, name: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.starts_with(name))?;
    line[name.len()..].split_whitespace().next()?.parse().ok()
}

/// The soft limit on the address space, in bytes, where there is one.
fn address_space_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// A scene too big for the smallest limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{particles} particles at dp = {dp} need about {} of memory, and {what} allows {}: \
     a dp of about {fit:.4} or more would fit",
    gb(*need), gb(*allowed)
)]
pub struct TooBig {
    pub particles: usize,
    pub dp: f32,
    pub need: u64,
    pub allowed: u64,
    pub what: &'static str,
    pub fit: f32,
}

fn gb(bytes: u64) -> String {
    format!("{:.2} GB", bytes as f64 / 1e9)
}

/// The memory `scene` needs, or why it does not fit under `limits`.
pub fn fits(scene: &Scene, footprint: &Footprint, limits: &[Limit]) -> Result<u64, TooBig> {
    let need = need(scene, footprint);
    let Some(tight) = limits.iter().min_by_key(|l| l.bytes) else {
        return Ok(need);
    };
    if need <= tight.bytes {
        return Ok(need);
    }
    // The count falls as dp^-dim; what is left after the base is for the particles.
    let room = tight.bytes.saturating_sub(BASE).max(1) as f64;
    let ratio = (need - BASE) as f64 / room;
    let fit = footprint.dp * ratio.powf(1.0 / scene.dimension as f64) as f32 * 1.02;
    Err(TooBig {
        particles: footprint.particles(),
        dp: footprint.dp,
        need,
        allowed: tight.bytes,
        what: tight.what,
        fit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gpu_run_must_fit_what_the_host_has_left() {
        let limits = [
            Limit {
                bytes: 4 << 30,
                what: "the machine's available memory (MemAvailable)",
            },
            Limit {
                bytes: 1 << 30,
                what: "the cgroup's memory limit (memory.max, less memory.current)",
            },
        ];
        // A million particles: 160 MB and the adapter's 90 MB.
        assert_eq!(
            gpu_fits_shared(1_000_000, &limits),
            Ok(160_000_000 + (90 << 20))
        );
        let (need, tight) = gpu_fits_shared(10_000_000, &limits).unwrap_err();
        assert_eq!(need, 1_600_000_000 + (90 << 20));
        assert_eq!(tight, limits[1]);
        assert_eq!(gpu_need(10_000_000, false), 1_600_000_000);
        assert!(
            gpu_fits_shared(10_000_000, &[]).is_ok(),
            "no limit read: no refusal"
        );
    }
}
