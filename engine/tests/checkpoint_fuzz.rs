//! Fuzzes the checkpoint reader with damaged checkpoints: a whole one in the current
//! format and in version 1, and a distributed run's manifest with its two pieces, each
//! put through bit flips, overwritten bytes, truncation, garbage appended or inserted,
//! length fields set huge or off by a few, headers of other versions, sections moved or
//! spliced in from another step's file, and pieces missing, doubled or of another step.
//! `Checkpoint::read` (what a restart calls) must never panic; a file changed anywhere
//! must be refused unless it is still a whole checkpoint (a version 1 file has no
//! checksums, so a changed one may still load); and every error must name its section
//! or say what is wrong, the very section a single change fell in where it can.
//!
//! The seed and the count are fixed, so CI runs the same cases every time; set
//! `CHECKPOINT_FUZZ_SEED` and `CHECKPOINT_FUZZ_COUNT` (cases in all) to explore further.
//! A failure prints the seed, the iteration and the mutations, which replay it alone.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_engine::output::{Checkpoint, Context, write_checkpoint, write_manifest};
use sluice_engine::{Exclusion, ExclusionReason, SimState, scene};

const SEED: u64 = 0x00C4_EC4B_0157;

/// Cases in all (each one to three mutations): under a second on two cores.
const COUNT: u64 = 10_000;

/// A case slower than this is taken for a hang (a case takes well under a millisecond).
const CASE_TIMEOUT: Duration = Duration::from_secs(20);

/// Small, so that a case is quick, but with tank and fluid particles both.
const SCENE: &str = "Scene(
    name: \"checkpoint_fuzz\",
    dimension: 2,
    domain: (min: [-0.05, -0.05], max: [0.5, 0.4]),
    resolution: Dp(0.02),
    bodies: [
        Tank(min: [0.0, 0.0], max: [0.4, 0.3]),
        Fluid(min: [0.0, 0.0], max: [0.2, 0.2]),
    ],
    run: (end_time: 0.1, output_interval: 0.01),
)";

const MAGIC: &[u8; 8] = b"SLUICECK";

/// The sections in file order, as the reader's errors name them.
const SECTIONS: [&str; 9] = [
    "header",
    "column `pos`",
    "column `vel`",
    "column `vel_prev`",
    "column `rho`",
    "column `rho_prev`",
    "column `press`",
    "column `kind`",
    "column `id`",
];

/// What an error that names no section says instead.
const PHRASES: &[&str] = &[
    "SLUICECK",
    "checkpoint version",
    "piece ",
    "after column `id`",
];

const STEP: u64 = 41;
const MANIFEST: &str = "checkpoint.bin";
const PIECES: [&str; 2] = [
    "checkpoint_pieces/0000000041/0000.bin",
    "checkpoint_pieces/0000000041/0001.bin",
];

/// Where a section lies: its length field from `start`, its bytes from `bytes` to
/// `end`, its checksum (version 2) up to `stop`.
#[derive(Clone, Copy, Debug)]
struct Span {
    name: &'static str,
    start: usize,
    bytes: usize,
    end: usize,
    stop: usize,
}

/// The sections of a whole file; `sealed`: with checksums (version 2).
fn layout(file: &[u8], sealed: bool) -> Vec<Span> {
    let mut at = MAGIC.len();
    let mut spans = Vec::new();
    for name in SECTIONS {
        let n = u64::from_le_bytes(file[at..at + 8].try_into().unwrap()) as usize;
        let stop = at + 8 + n + if sealed { 4 } else { 0 };
        spans.push(Span {
            name,
            start: at,
            bytes: at + 8,
            end: at + 8 + n,
            stop,
        });
        at = stop;
    }
    assert_eq!(at, file.len(), "a whole file");
    spans
}

/// A file of `sections`, in the layout of version 2 (`sealed`) or 1. The checksums
/// chain, as the writer's do: each is the CRC-32 of every length and byte so far.
fn assemble(sections: &[&[u8]], sealed: bool) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    let mut h = crc32fast::Hasher::new();
    for s in sections {
        let length = (s.len() as u64).to_le_bytes();
        out.extend_from_slice(&length);
        out.extend_from_slice(s);
        h.update(&length);
        h.update(s);
        if sealed {
            out.extend_from_slice(&h.clone().finalize().to_le_bytes());
        }
    }
    out
}

/// The sections of a whole file.
fn sections(file: &[u8], sealed: bool) -> Vec<Vec<u8>> {
    layout(file, sealed)
        .iter()
        .map(|s| file[s.bytes..s.end].to_vec())
        .collect()
}

/// The same file with its header's version set to `version`, in either layout. The
/// number is replaced in the text, so that all else stays byte for byte the same.
fn with_version(file: &[u8], sealed: bool, version: u32, seal: bool) -> Vec<u8> {
    let mut parts = sections(file, sealed);
    let key = b"\"version\":";
    let at = parts[0]
        .windows(key.len())
        .position(|w| w == key)
        .expect("the header holds its version")
        + key.len();
    let digits = parts[0][at..]
        .iter()
        .take_while(|b| b.is_ascii_digit())
        .count();
    parts[0].splice(at..at + digits, version.to_string().into_bytes());
    let refs: Vec<&[u8]> = parts.iter().map(Vec::as_slice).collect();
    assemble(&refs, seal)
}

/// A file of the fuzzed set, in the two forms that hold its state whole.
#[derive(Clone)]
struct Seed {
    path: &'static str,
    v2: Vec<u8>,
    v1: Vec<u8>,
    /// The same file at another step (same particles): what is spliced in, and what a
    /// piece is swapped for.
    other_step: Vec<u8>,
}

/// The checkpoints every case starts from.
struct Seeds {
    state: SimState,
    whole: Seed,
    manifest: Seed,
    pieces: [Seed; 2],
}

fn context() -> Context<'static> {
    Context {
        scene: "checkpoint_fuzz",
        next_due: vec![("interact".into(), 0.0), ("snapshot".into(), 0.42)],
        snapshots: 4,
        wall_s: 2.5,
    }
}

fn written(write: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
    let mut out = Vec::new();
    write(&mut out);
    out
}

fn seed(path: &'static str, state: &SimState, write: impl Fn(&mut Vec<u8>, &SimState)) -> Seed {
    let v2 = written(|w| write(w, state));
    let mut other = state.clone();
    other.step = STEP - 1;
    other.time -= 1e-4;
    other.particles.vel[0].x += 0.5;
    Seed {
        path,
        v1: with_version(&v2, true, 1, false),
        other_step: written(|w| write(w, &other)),
        v2,
    }
}

fn seeds() -> Seeds {
    let path = Path::new("checkpoint_fuzz.ron");
    let scene = scene::parse(path, SCENE).unwrap_or_else(|e| panic!("{e}"));
    let mut state = scene::build(&scene, path)
        .unwrap_or_else(|e| panic!("{e}"))
        .state;
    let n = state.particles.len();
    assert!(n > 100, "{n} particles");
    state.step = STEP;
    state.time = 0.41;
    state.dt = 1e-4;
    state.stats.dt_min = 9e-5;
    state.particles.rho[n / 3] = 1002.5;
    state.particles.vel[n / 2].y = -0.25;
    state.exclusions.push(Exclusion {
        id: 5,
        step: 30,
        time: 0.3,
        reason: ExclusionReason::OutOfDomain([0.6, 0.1, 0.0]),
    });
    let whole = seed(MANIFEST, &state, |w, s| {
        write_checkpoint(w, s, context()).unwrap()
    });
    let half = |range: std::ops::Range<usize>, exclusions: bool| {
        let mut part = state.clone();
        part.particles = state.particles.take(&range.collect::<Vec<_>>());
        if !exclusions {
            part.exclusions.clear();
        }
        part
    };
    let parts = [half(0..n / 2, true), half(n / 2..n, false)];
    let pieces = [0, 1].map(|r| {
        seed(PIECES[r], &parts[r], |w, s| {
            write_checkpoint(w, s, context()).unwrap()
        })
    });
    let names: Vec<String> = PIECES.iter().map(|p| p.to_string()).collect();
    let manifest = seed(MANIFEST, &state, |w, s| {
        write_manifest(w, s, context(), 1234, names.clone()).unwrap()
    });
    Seeds {
        state,
        whole,
        manifest,
        pieces,
    }
}

/// A file as a case leaves it.
struct File<'a> {
    seed: &'a Seed,
    /// None: not there.
    content: Option<Vec<u8>>,
    /// Made from a version 1 file: no checksums, so a change may go unseen.
    from_v1: bool,
}

/// The mutations whose first changed byte says which section the error must name.
const LOCAL: &[&str] = &[
    "bit flip",
    "byte overwrite",
    "zero run",
    "truncate",
    "extend",
    "insert",
    "delete",
    "huge length",
    "length off by a few",
];

/// A section's length field, or a place near a section's edges: where a reader that
/// miscounts goes wrong first.
fn structural(rng: &mut StdRng, spans: &[Span]) -> usize {
    let s = spans[rng.random_range(0..spans.len())];
    let at = match rng.random_range(0..5) {
        0 => s.start + rng.random_range(0..8),
        1 => s.bytes,
        2 => s.end.saturating_sub(1).max(s.bytes),
        3 => s.end,
        _ => s.stop.saturating_sub(1),
    };
    at.min(s.stop.saturating_sub(1))
}

fn offset(rng: &mut StdRng, file: &[u8], spans: Option<&[Span]>) -> usize {
    match spans {
        Some(spans) if rng.random_bool(0.3) => structural(rng, spans),
        _ => rng.random_range(0..file.len()),
    }
}

/// The layout of `content` if it is one of its seed's whole forms.
fn whole_layout(file: &File) -> Option<(Vec<Span>, bool)> {
    let content = file.content.as_ref()?;
    if *content == file.seed.v2 {
        Some((layout(content, true), true))
    } else if *content == file.seed.v1 {
        Some((layout(content, false), false))
    } else {
        None
    }
}

/// Applies one mutation to `files`; its name, and the file it changed.
fn mutate(rng: &mut StdRng, files: &mut [File], set_has_pieces: bool) -> (&'static str, usize) {
    loop {
        let f = rng.random_range(0..files.len());
        let is_piece = set_has_pieces && f > 0;
        let (manifest, other) = (files[0].seed, files[if is_piece { 3 - f } else { 0 }].seed);
        let whole = whole_layout(&files[f]);
        let spans = whole.as_ref().map(|(s, _)| s.as_slice());
        let file = &mut files[f];
        let Some(content) = file.content.as_mut() else {
            continue;
        };
        let len = content.len();
        if len == 0 {
            // Cut to nothing by an earlier mutation: only something new can follow.
            content.extend((0..rng.random_range(1..=16)).map(|_| rng.random::<u8>()));
            return ("extend", f);
        }
        let name = match rng.random_range(0..24) {
            0..=3 => {
                let at = offset(rng, content, spans);
                content[at] ^= 1 << rng.random_range(0..8);
                "bit flip"
            }
            4..=5 => {
                let at = offset(rng, content, spans);
                content[at] = match rng.random_range(0..3) {
                    0 => 0,
                    1 => 0xFF,
                    _ => rng.random(),
                };
                "byte overwrite"
            }
            6 => {
                let at = offset(rng, content, spans);
                let end = (at + rng.random_range(1..=64)).min(len);
                content[at..end].fill(0);
                "zero run"
            }
            7..=8 => {
                let at = offset(rng, content, spans);
                content.truncate(at);
                "truncate"
            }
            9 => {
                let n = rng.random_range(1..=100);
                content.extend((0..n).map(|_| rng.random::<u8>()));
                "extend"
            }
            10 => {
                let at = offset(rng, content, spans);
                let n = rng.random_range(1..=16);
                let garbage: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                content.splice(at..at, garbage);
                "insert"
            }
            11 => {
                let at = offset(rng, content, spans);
                let end = (at + rng.random_range(1..=16)).min(len);
                content.drain(at..end);
                "delete"
            }
            12..=13 => {
                let Some(spans) = spans else { continue };
                let s = spans[rng.random_range(0..spans.len())];
                let huge = match rng.random_range(0..6) {
                    0 => u64::MAX,
                    1 => 1 << 63,
                    2 => len as u64 + 1,
                    3 => 2 * len as u64,
                    4 => u32::MAX as u64 + 1,
                    _ => rng.random(),
                };
                content[s.start..s.start + 8].copy_from_slice(&huge.to_le_bytes());
                "huge length"
            }
            14 => {
                let Some(spans) = spans else { continue };
                let s = spans[rng.random_range(0..spans.len())];
                let n = u64::from_le_bytes(content[s.start..s.start + 8].try_into().unwrap());
                let by = rng.random_range(1..=8u64);
                let n = match rng.random_bool(0.5) {
                    true => n.wrapping_add(by),
                    false => n.wrapping_sub(by),
                };
                content[s.start..s.start + 8].copy_from_slice(&n.to_le_bytes());
                "length off by a few"
            }
            15..=16 => {
                let Some((_, sealed)) = whole else { continue };
                let version = [0, 1, 2, 3, 7, 255, u32::MAX][rng.random_range(0..7)];
                let seal = rng.random_bool(0.5);
                *content = with_version(content, sealed, version, seal);
                if !seal {
                    file.from_v1 = true;
                }
                "another version's header"
            }
            17 => {
                // Whole with its length and checksum, so only the chain can tell.
                let Some((spans, true)) = whole else { continue };
                let s = spans[rng.random_range(1..spans.len())];
                let theirs = layout(&file.seed.other_step, true)
                    [SECTIONS.iter().position(|&n| n == s.name).unwrap()];
                if theirs.stop - theirs.start != s.stop - s.start {
                    continue;
                }
                content.splice(
                    s.start..s.stop,
                    file.seed.other_step[theirs.start..theirs.stop]
                        .iter()
                        .copied(),
                );
                "column from another step"
            }
            18 => {
                let Some((spans, true)) = whole else { continue };
                let (a, b) = (rng.random_range(1..9), rng.random_range(1..9));
                let (a, b) = (spans[a.min(b)], spans[a.max(b)]);
                if a.start == b.start || a.stop - a.start != b.stop - b.start {
                    continue;
                }
                let mut moved = content[..a.start].to_vec();
                moved.extend_from_slice(&content[b.start..b.stop]);
                moved.extend_from_slice(&content[a.stop..b.start]);
                moved.extend_from_slice(&content[a.start..a.stop]);
                moved.extend_from_slice(&content[b.stop..]);
                *content = moved;
                "sections swapped"
            }
            19 => {
                *content = file.seed.v1.clone();
                file.from_v1 = true;
                "as version 1"
            }
            _ if is_piece => {
                let (bytes, name) = match rng.random_range(0..4) {
                    0 => {
                        file.content = None;
                        return ("piece missing", f);
                    }
                    1 => (file.seed.other_step.clone(), "piece of another step"),
                    2 => (other.v2.clone(), "piece doubled"),
                    _ => (manifest.v2.clone(), "piece is the manifest"),
                };
                *content = bytes;
                file.from_v1 = false;
                name
            }
            _ => continue,
        };
        return (name, f);
    }
}

/// How a case came out.
#[derive(Debug, Default)]
struct Tally {
    cases: u64,
    loaded: u64,
    refused: u64,
    /// Refused after a single mutation, so checked to name the very section changed.
    single: u64,
}

/// The reader must take a file back whole, and refuse one it cannot vouch for.
fn check(
    seeds: &Seeds,
    dir: &Path,
    files: &[File],
    applied: &[(&str, usize)],
) -> Result<bool, String> {
    let mut must_fail = false;
    let mut must_load = true;
    // Which file of the set each one holds whole: the two pieces swapped are still the
    // whole set, one piece twice is not.
    let mut seen = vec![false; files.len()];
    // A version 1 manifest changed may name other pieces, or none.
    let mut loose_manifest = false;
    for (k, file) in files.iter().enumerate() {
        let path = dir.join(file.seed.path);
        let Some(bytes) = &file.content else {
            let _ = std::fs::remove_file(&path);
            must_fail = true;
            must_load = false;
            continue;
        };
        std::fs::create_dir_all(path.parent().unwrap()).map_err(|e| e.to_string())?;
        // A new file, not the old one cut to nothing: ext4 flushes a file rewritten
        // that way on close, which made the run ten times slower.
        let _ = std::fs::remove_file(&path);
        std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
        match files
            .iter()
            .position(|f| *bytes == f.seed.v2 || *bytes == f.seed.v1)
        {
            Some(i) if (i == 0) == (k == 0) && !seen[i] => seen[i] = true,
            Some(_) => {
                must_load = false;
                must_fail = true;
            }
            None => {
                must_load = false;
                must_fail |= !file.from_v1;
                loose_manifest |= k == 0 && file.from_v1;
            }
        }
    }
    must_fail &= !loose_manifest;
    let read = Checkpoint::read(&dir.join(MANIFEST));
    let e = match read {
        Ok(c) => {
            if must_fail {
                return Err(format!(
                    "loaded a changed file, or a set with a piece gone ({} particles)",
                    c.particles.len()
                ));
            }
            let n = c.header.particles;
            let p = &c.particles;
            let lengths = [
                p.pos.len(),
                p.vel.len(),
                p.vel_prev.len(),
                p.rho.len(),
                p.rho_prev.len(),
                p.press.len(),
                p.kind.len(),
                p.id.len(),
            ];
            if lengths.iter().any(|&l| l != n) {
                return Err(format!("loaded {n} particles with columns of {lengths:?}"));
            }
            if must_load {
                // By id: with the pieces swapped, their particles come in another order.
                let by_id = |p: &sluice_engine::Particles| {
                    let mut all: Vec<_> = (0..p.len())
                        .map(|i| {
                            let bits = |v: glam::Vec3| v.to_array().map(f32::to_bits);
                            (p.id[i], bits(p.pos[i]), bits(p.vel[i]), p.rho[i].to_bits())
                        })
                        .collect();
                    all.sort_unstable();
                    all
                };
                if by_id(p) != by_id(&seeds.state.particles)
                    || c.header.step != STEP
                    || c.header.exclusions != seeds.state.exclusions
                {
                    return Err("loaded a whole set, but not the state written".into());
                }
            }
            return Ok(true);
        }
        Err(e) if must_load => return Err(format!("refused a whole set: {e}")),
        Err(e) => e.to_string(),
    };
    if e.trim().is_empty() {
        return Err("an empty error".into());
    }
    if !SECTIONS.iter().chain(PHRASES).any(|w| e.contains(w)) {
        return Err(format!("the error names no section: {e}"));
    }
    if let [(name, f)] = applied {
        located(files, name, *f, &e)?;
    }
    Ok(false)
}

/// For one mutation: the error must be about the file and the section it changed.
fn located(files: &[File], name: &str, f: usize, e: &str) -> Result<(), String> {
    let file = &files[f];
    let pieces = files.len() > 1;
    let piece = file.seed.path;
    let within = if pieces && f > 0 {
        let prefix = format!("piece {piece}: ");
        match name {
            "piece missing" => return want(e.starts_with(&prefix), e),
            "piece of another step" => {
                return want(
                    e.contains(&format!("piece {piece} is of step {}", STEP - 1)),
                    e,
                );
            }
            "piece doubled" => return want(e.contains("a piece is there twice"), e),
            "piece is the manifest" => {
                return want(e.contains(&format!("piece {piece} names pieces")), e);
            }
            _ => {}
        }
        let Some(rest) = e.strip_prefix(&prefix) else {
            return Err(format!("the error does not name {piece}: {e}"));
        };
        rest
    } else {
        e
    };
    let Some(content) = &file.content else {
        return Ok(());
    };
    if name == "another version's header" {
        let version: Option<u64> = (|| {
            // The header is the first section whatever the layout.
            let n = u64::from_le_bytes(content.get(8..16)?.try_into().ok()?) as usize;
            let json: serde_json::Value = serde_json::from_slice(content.get(16..16 + n)?).ok()?;
            json["version"].as_u64()
        })();
        return match version {
            Some(v) if v != 1 && v != 2 => want(
                within.contains(&format!("checkpoint version {v}, this build reads")),
                e,
            ),
            _ => Ok(()),
        };
    }
    if !LOCAL.contains(&name) || file.from_v1 {
        return Ok(());
    }
    // What the mutation started from: the version 2 form, which it was if the file
    // is not from version 1.
    let original = &file.seed.v2;
    let first = original
        .iter()
        .zip(content)
        .position(|(a, b)| a != b)
        .unwrap_or(original.len().min(content.len()));
    if first >= original.len() {
        return want(within.contains("after column `id`"), e);
    }
    if first < MAGIC.len() {
        return want(within.contains("SLUICECK"), e);
    }
    let spans = layout(original, true);
    let span = spans
        .iter()
        .find(|s| s.start <= first && first < s.stop)
        .unwrap();
    if within.contains(span.name) {
        return Ok(());
    }
    // A header changed into one of another version is read as that version.
    if span.name == "header" {
        let json = content
            .get(span.bytes..span.end)
            .and_then(|j| serde_json::from_slice::<serde_json::Value>(j).ok());
        let version = json.as_ref().and_then(|j| j["version"].as_u64());
        if version.is_some_and(|v| v != 2) {
            return Ok(());
        }
    }
    Err(format!(
        "the first change is at byte {first}, in {}, but the error says: {e}",
        span.name
    ))
}

fn want(ok: bool, e: &str) -> Result<(), String> {
    match ok {
        true => Ok(()),
        false => Err(format!("the wrong error: {e}")),
    }
}

/// One case: which set, and one to three mutations, each iteration from its own
/// stream so that a failure replays alone.
fn case<'a>(seeds: &'a Seeds, seed: u64, iteration: u64) -> Case<'a> {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&iteration.to_le_bytes());
    let mut rng = StdRng::from_seed(key);
    let fresh = |s: &'a Seed, v1: bool| File {
        seed: s,
        content: Some(if v1 { s.v1.clone() } else { s.v2.clone() }),
        from_v1: v1,
    };
    let (set, mut files) = match rng.random_range(0..10) {
        0..=3 => ("whole", vec![fresh(&seeds.whole, false)]),
        4..=5 => ("whole, version 1", vec![fresh(&seeds.whole, true)]),
        _ => (
            "manifest and pieces",
            vec![
                fresh(&seeds.manifest, false),
                fresh(&seeds.pieces[0], false),
                fresh(&seeds.pieces[1], false),
            ],
        ),
    };
    let count = match rng.random_range(0..10) {
        0..=5 => 1,
        6..=8 => 2,
        _ => 3,
    };
    let pieces = files.len() > 1;
    let applied = (0..count)
        .map(|_| mutate(&mut rng, &mut files, pieces))
        .collect();
    Case {
        set,
        files,
        applied,
    }
}

struct Case<'a> {
    set: &'static str,
    files: Vec<File<'a>>,
    /// Each mutation, with the index in `files` of the file it changed.
    applied: Vec<(&'static str, usize)>,
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).map_or(default, |v| {
        v.parse()
            .unwrap_or_else(|_| panic!("{name} = {v:?}: expected an unsigned integer"))
    })
}

#[test]
fn damaged_checkpoints_never_panic_never_load_and_every_error_says_where() {
    let seed = env_u64("CHECKPOINT_FUZZ_SEED", SEED);
    let total = env_u64("CHECKPOINT_FUZZ_COUNT", COUNT);
    let seeds = seeds();
    let scratch = tempfile::tempdir().unwrap();
    // The seeds themselves must load, or every refusal below is for nothing.
    for (files, what) in [
        (vec![&seeds.whole], "the whole checkpoint"),
        (
            vec![&seeds.manifest, &seeds.pieces[0], &seeds.pieces[1]],
            "the manifest",
        ),
    ] {
        for v1 in [false, true] {
            let files: Vec<File> = files
                .iter()
                .map(|s| File {
                    seed: s,
                    content: Some(if v1 { s.v1.clone() } else { s.v2.clone() }),
                    from_v1: v1,
                })
                .collect();
            let dir = scratch.path().join(format!("seed-{v1}-{}", files.len()));
            check(&seeds, &dir, &files, &[]).unwrap_or_else(|why| panic!("{what}: {why}"));
        }
    }

    let started = Instant::now();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()) as u64;
    let mut tally = Tally::default();
    let mut failures: Vec<String> = Vec::new();
    // What each worker is running, and since when, for the watchdog.
    let running: Vec<Mutex<Option<(Instant, String)>>> =
        (0..threads).map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|t| {
                let (seeds, slot) = (&seeds, &running[t as usize]);
                let dir = scratch.path().join(format!("worker-{t}"));
                scope.spawn(move || {
                    let mut tally = Tally::default();
                    let mut failures = Vec::new();
                    for i in (t..total).step_by(threads as usize) {
                        let Case {
                            set,
                            files,
                            applied,
                        } = case(seeds, seed, i);
                        let steps: Vec<String> = applied
                            .iter()
                            .map(|(m, f)| format!("{m} ({})", files[*f].seed.path))
                            .collect();
                        let what = format!(
                            "CHECKPOINT_FUZZ_SEED={seed:#x}, iteration {i}, {set}, mutations {steps:?}"
                        );
                        *slot.lock().unwrap() = Some((Instant::now(), what.clone()));
                        let dir = dir.join(if files.len() == 1 { "whole" } else { "set" });
                        let outcome =
                            catch_unwind(AssertUnwindSafe(|| check(seeds, &dir, &files, &applied)))
                                .unwrap_or_else(|panic| {
                                    let message = panic
                                        .downcast_ref::<String>()
                                        .cloned()
                                        .or_else(|| {
                                            panic.downcast_ref::<&str>().map(|s| s.to_string())
                                        })
                                        .unwrap_or_default();
                                    Err(format!("panicked: {message}"))
                                });
                        *slot.lock().unwrap() = None;
                        tally.cases += 1;
                        match outcome {
                            Ok(true) => tally.loaded += 1,
                            Ok(false) => {
                                tally.refused += 1;
                                tally.single += u64::from(applied.len() == 1);
                            }
                            Err(why) => failures.push(format!("{what}: {why}")),
                        }
                    }
                    (tally, failures)
                })
            })
            .collect();
        // A hung case cannot be stopped, only reported: the process then exits.
        while !workers.iter().all(|w| w.is_finished()) {
            std::thread::sleep(Duration::from_millis(20));
            for slot in &running {
                if let Some((since, what)) = &*slot.lock().unwrap()
                    && since.elapsed() > CASE_TIMEOUT
                {
                    eprintln!("a case ran for over {CASE_TIMEOUT:?} (a hang?): {what}");
                    std::process::exit(1);
                }
            }
        }
        for w in workers {
            let (t, f) = w.join().expect("a fuzz worker died outside catch_unwind");
            tally.cases += t.cases;
            tally.loaded += t.loaded;
            tally.refused += t.refused;
            tally.single += t.single;
            failures.extend(f);
        }
    });
    let elapsed = started.elapsed().as_secs_f64();
    println!(
        "{} cases (seed {seed:#x}, {threads} threads) in {elapsed:.1} s: {} loaded, {} refused \
         ({} of them single mutations checked for the section they hit)",
        tally.cases, tally.loaded, tally.refused, tally.single
    );
    assert!(
        failures.is_empty(),
        "{} of {} cases failed; the first:\n{}",
        failures.len(),
        tally.cases,
        failures[0]
    );
    // A fuzzer whose cases all load, or all die at the magic, tests little.
    assert!(
        tally.loaded * 50 > tally.cases && tally.refused * 2 > tally.cases,
        "{tally:?}"
    );
}
