//! Fuzzes the experiment reader (`sluice validate --experiment`) with damaged copies of
//! the shipped SPHERIC Test 2 file: columns deleted or added, text or non-finite values
//! in numbers, rows swapped or doubled, negative times, an empty file, a header alone
//! or none, very long lines, binary garbage, truncation. `Experiment::load` must never
//! panic, must take exactly the files that hold an increasing time and thirteen finite
//! numbers on every row, and every refusal must name the file and the line (and the
//! column, for a bad number) where the file first goes wrong.
//!
//! Most cases cut a window of rows out of the file, so that a case takes well under a
//! millisecond; a few take it whole. The seed and the count are fixed, so CI runs the
//! same cases every time; set `EXPERIMENT_FUZZ_SEED` and `EXPERIMENT_FUZZ_COUNT` to
//! explore further. A failure prints the seed, the iteration and the mutations.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use sluice_profiling::score::Experiment;

const SEED: u64 = 0xE7_9E_21_3E_47;

/// Cases in all: a few seconds on two cores.
const COUNT: u64 = 10_000;

/// A case slower than this is taken for a hang.
const CASE_TIMEOUT: Duration = Duration::from_secs(20);

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../scenes/data/spheric_test2/test_case_2_exp_data.dat"
);

/// Numbers on a row: time, P1-P8, four heights.
const COLUMNS: usize = 13;

/// No message may be longer: a reader that echoes a megabyte line is no help.
const LONGEST_MESSAGE: usize = 400;

/// Words that are not numbers, some of them nearly.
const TEXT: &[&str] = &[
    "abc",
    "1.5x",
    "1,5",
    "--1",
    "0x10",
    "1e",
    "e5",
    "+-3",
    "1.2.3",
    "∞",
    "١٢",
    "Time",
    "(s)",
    "P1",
    "-",
    ".",
    "1e5e5",
    "_1",
    "1_000",
    "\u{0}",
    "\u{feff}1",
    "🦀",
    "''",
    "\"1\"",
];

/// What Rust's float parser takes but a measurement must not hold.
const NON_FINITE: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "-Infinity",
    "1e309",
    "-1e400",
    "1e99999",
];

/// Numbers in other spellings that are still numbers.
const SPELLINGS: &[&str] = &["1e-3", "+0.5", ".25", "5.", "-0", "0.0000", "1E2", "007"];

/// SplitMix64: the profiling crate has no random number crate, and needs none more.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }

    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }

    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }
}

/// The file as lines of bytes; line 0 is the header.
type Lines = Vec<Vec<u8>>;

fn words(line: &[u8]) -> Vec<Vec<u8>> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
        .map(<[u8]>::to_vec)
        .collect()
}

fn join(words: &[Vec<u8>]) -> Vec<u8> {
    words.join(&b' ')
}

/// A line with at least one word, other than a header at the top: a row to damage.
fn a_row(rng: &mut Rng, lines: &Lines, header: bool) -> Option<usize> {
    let first = usize::from(header);
    let rows: Vec<usize> = (first..lines.len())
        .filter(|&i| !words(&lines[i]).is_empty())
        .collect();
    (!rows.is_empty()).then(|| rows[rng.below(rows.len())])
}

/// Replaces one word of a row.
fn set_word(rng: &mut Rng, lines: &mut Lines, header: bool, word: impl Fn(&mut Rng) -> Vec<u8>) {
    if let Some(i) = a_row(rng, lines, header) {
        let mut w = words(&lines[i]);
        let k = rng.below(w.len());
        w[k] = word(rng);
        lines[i] = join(&w);
    }
}

/// Applies one mutation; its name.
fn mutate(
    rng: &mut Rng,
    lines: &mut Lines,
    header: &mut bool,
    original: &[Vec<u8>],
) -> &'static str {
    match rng.below(20) {
        0..=1 => {
            if let Some(i) = a_row(rng, lines, *header) {
                let mut w = words(&lines[i]);
                let n = if rng.chance(0.8) {
                    1
                } else {
                    1 + rng.below(w.len())
                };
                for _ in 0..n.min(w.len()) {
                    let k = rng.below(w.len());
                    w.remove(k);
                }
                lines[i] = join(&w);
            }
            "delete a column"
        }
        2 => {
            if let Some(i) = a_row(rng, lines, *header) {
                let mut w = words(&lines[i]);
                let k = rng.below(w.len() + 1);
                w.insert(k, b"12.5".to_vec());
                lines[i] = join(&w);
            }
            "add a column"
        }
        3..=4 => {
            set_word(rng, lines, *header, |r| r.pick(TEXT).as_bytes().to_vec());
            "text in a number"
        }
        5 => {
            set_word(rng, lines, *header, |r| {
                r.pick(NON_FINITE).as_bytes().to_vec()
            });
            "NaN or inf"
        }
        6 => {
            set_word(rng, lines, *header, |r| {
                r.pick(SPELLINGS).as_bytes().to_vec()
            });
            "a number spelt otherwise"
        }
        7..=8 => {
            if let (Some(a), Some(b)) = (a_row(rng, lines, *header), a_row(rng, lines, *header)) {
                let b = if rng.chance(0.5) && a + 1 < lines.len() {
                    a + 1
                } else {
                    b
                };
                lines.swap(a, b);
            }
            "swap two rows"
        }
        9 => {
            if let Some(i) = a_row(rng, lines, *header) {
                let copy = lines[i].clone();
                let at = if rng.chance(0.7) {
                    i + 1
                } else {
                    rng.below(lines.len() + 1)
                };
                lines.insert(at, copy);
            }
            "duplicate a row"
        }
        10 => {
            if let Some(i) = a_row(rng, lines, *header) {
                let mut w = words(&lines[i]);
                w[0] = match rng.chance(0.5) {
                    true => [b"-".as_slice(), &w[0]].concat(),
                    false => b"-0.5".to_vec(),
                };
                lines[i] = join(&w);
            }
            "negative time"
        }
        11 => {
            *lines = match rng.below(3) {
                0 => Vec::new(),
                1 => vec![Vec::new()],
                _ => vec![b"   ".to_vec(), b"\t".to_vec(), Vec::new()],
            };
            "empty file"
        }
        12 => {
            *lines = vec![original[0].clone()];
            if rng.chance(0.5) {
                lines.push(b" ".to_vec());
            }
            *header = true;
            "header only"
        }
        13 => {
            if let Some(i) = a_row(rng, lines, *header) {
                let line = &mut lines[i];
                match rng.below(4) {
                    0 => {
                        for _ in 0..50_000 {
                            line.extend_from_slice(b" 1.25");
                        }
                    }
                    1 => {
                        line.push(b' ');
                        line.extend(std::iter::repeat_n(b'9', 100_000));
                    }
                    2 => {
                        let at = rng.below(line.len() + 1);
                        let long: Vec<u8> = (0..200_000).map(|k| b'a' + (k % 26) as u8).collect();
                        line.splice(at..at, long);
                    }
                    _ => {
                        let row = line.clone();
                        for _ in 0..1000 {
                            line.push(b' ');
                            line.extend_from_slice(&row);
                        }
                    }
                }
            }
            "very long line"
        }
        14..=15 => {
            if rng.chance(0.1) {
                let n = 1 + rng.below(4096);
                *lines = rng
                    .bytes(n)
                    .split(|&b| b == b'\n')
                    .map(<[u8]>::to_vec)
                    .collect();
                *header = false;
            } else if !lines.is_empty() {
                let i = rng.below(lines.len());
                let at = rng.below(lines[i].len() + 1);
                let n = 1 + rng.below(64);
                let garbage = rng.bytes(n);
                lines[i].splice(at..at, garbage);
            }
            "binary garbage"
        }
        16 => {
            if *header && !lines.is_empty() {
                lines.remove(0);
                *header = false;
            }
            "no header"
        }
        17 => {
            if !lines.is_empty() {
                let i = rng.below(lines.len());
                let at = rng.below(lines[i].len() + 1);
                lines[i].truncate(at);
                lines.truncate(i + 1);
            }
            "truncate"
        }
        18 => {
            if let Some(i) = a_row(rng, lines, *header) {
                let w = words(&lines[i]);
                let k = 1 + rng.below(w.len().max(2) - 1);
                let (a, b) = w.split_at(k.min(w.len()));
                lines[i] = join(a);
                lines.insert(i + 1, join(b));
            }
            "split a row over two lines"
        }
        _ => match rng.below(3) {
            0 => {
                let at = 1 + rng.below(lines.len().max(1));
                lines.insert(at.min(lines.len()), original[0].clone());
                "the header again"
            }
            1 => {
                let at = rng.below(lines.len() + 1);
                lines.insert(at, [b"  ".as_slice(), b"\t", b""][rng.below(3)].to_vec());
                "blank line"
            }
            _ => {
                if let Some(i) = a_row(rng, lines, *header) {
                    lines[i] = lines[i]
                        .iter()
                        .map(|&b| if b == b' ' { b'\t' } else { b })
                        .collect();
                    lines[i].insert(0, b' ');
                }
                "tabs and leading space"
            }
        },
    }
}

/// One case: a window of the file (now and then all of it) after one to three
/// mutations, each iteration from its own stream so that a failure replays alone.
fn case(seed: u64, iteration: u64, original: &[Vec<u8>]) -> (Vec<&'static str>, Vec<u8>) {
    let mut rng = Rng(seed ^ iteration.wrapping_mul(0xD134_2543_DE82_EF95));
    rng.next();
    let rows = &original[1..original.len() - 1];
    let mut header = rng.chance(0.9);
    let mut lines: Lines = Vec::new();
    if header {
        lines.push(original[0].clone());
    }
    if rng.chance(0.015) {
        lines.extend_from_slice(rows);
    } else {
        let k = match rng.below(4) {
            0 => 1 + rng.below(3),
            1..=2 => 1 + rng.below(30),
            _ => 1 + rng.below(300),
        };
        let start = rng.below(rows.len() - k);
        lines.extend_from_slice(&rows[start..start + k]);
    }
    if rng.chance(0.5) {
        lines.push(b" ".to_vec());
    }
    let count = match rng.below(10) {
        0..=5 => 1,
        6..=8 => 2,
        _ => 3,
    };
    let applied = (0..count)
        .map(|_| mutate(&mut rng, &mut lines, &mut header, original))
        .collect();
    let newline: &[u8] = if rng.chance(0.05) { b"\r\n" } else { b"\n" };
    let mut text = lines.join(newline);
    if rng.chance(0.8) && !text.is_empty() {
        text.extend_from_slice(newline);
    }
    (applied, text)
}

/// What the reader must make of a file: the rules it documents, checked in their own
/// words.
#[derive(Debug, PartialEq)]
enum Expect {
    Rows {
        rows: usize,
        first: f64,
        last: f64,
    },
    Empty,
    /// Wrong at this line (1-based), and this column for a word that is not a number.
    Line {
        line: usize,
        column: Option<usize>,
    },
}

fn expect(bytes: &[u8]) -> Expect {
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let before = &bytes[..e.valid_up_to()];
            let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
            return Expect::Line { line, column: None };
        }
    };
    let (mut rows, mut first, mut last) = (0, 0.0, f64::NEG_INFINITY);
    let mut header_seen = false;
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let w: Vec<&str> = raw.split_whitespace().collect();
        if w.is_empty() {
            continue;
        }
        if !header_seen {
            header_seen = true;
            if w.iter().all(|t| t.parse::<f64>().is_err()) {
                continue;
            }
        }
        for (c, t) in w.iter().take(COLUMNS).enumerate() {
            if !t.parse::<f64>().is_ok_and(f64::is_finite) {
                return Expect::Line {
                    line,
                    column: Some(c + 1),
                };
            }
        }
        let t: f64 = w[0].parse().unwrap();
        if w.len() != COLUMNS || (rows > 0 && t <= last) {
            return Expect::Line { line, column: None };
        }
        if rows == 0 {
            first = t;
        }
        rows += 1;
        last = t;
    }
    match rows {
        0 => Expect::Empty,
        rows => Expect::Rows { rows, first, last },
    }
}

fn check(path: &Path, text: &[u8]) -> Result<bool, String> {
    // A new file, not the old one cut to nothing: ext4 flushes a file rewritten that
    // way on close, which made the run ten times slower.
    let _ = std::fs::remove_file(path);
    std::fs::write(path, text).map_err(|e| e.to_string())?;
    let want = expect(text);
    let got = Experiment::load(path);
    match (got, want) {
        (Ok(exp), Expect::Rows { rows, first, last }) => {
            let t = &exp.time;
            if t.len() != rows || t[0] != first || t[rows - 1] != last {
                return Err(format!(
                    "read {} rows from {:?} to {:?}, expected {rows} from {first} to {last}",
                    t.len(),
                    t.first(),
                    t.last()
                ));
            }
            if !t.windows(2).all(|w| w[0] < w[1]) || exp.signals.len() != COLUMNS - 1 {
                return Err("times out of order, or signals missing".into());
            }
            for (name, s) in &exp.signals {
                if s.len() != rows || !s.iter().all(|v| v.is_finite()) {
                    return Err(format!("signal {name}: {} samples, or not finite", s.len()));
                }
            }
            Ok(true)
        }
        (Ok(exp), want) => Err(format!(
            "took {} rows, expected it refused: {want:?}",
            exp.time.len()
        )),
        (Err(e), want) => {
            let message = e.to_string();
            let name = path.file_name().unwrap().to_string_lossy();
            if !message.contains(&*name) {
                return Err(format!("the error does not name the file: {message}"));
            }
            if message.len() > LONGEST_MESSAGE {
                return Err(format!("an error of {} characters", message.len()));
            }
            let located = match &want {
                Expect::Rows { .. } => false,
                Expect::Empty => message.ends_with(")") && message.contains(": no data rows"),
                Expect::Line { line, column } => {
                    message.contains(&format!(", line {line}: "))
                        && column.is_none_or(|c| message.contains(&format!(": column {c} (")))
                }
            };
            match located {
                true => Ok(false),
                false => Err(format!("expected {want:?}, the error says: {message}")),
            }
        }
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).map_or(default, |v| {
        v.parse()
            .unwrap_or_else(|_| panic!("{name} = {v:?}: expected an unsigned integer"))
    })
}

#[test]
fn damaged_experiment_files_never_panic_and_every_error_says_where() {
    let seed = env_u64("EXPERIMENT_FUZZ_SEED", SEED);
    let total = env_u64("EXPERIMENT_FUZZ_COUNT", COUNT);
    let bytes = std::fs::read(DATA).expect("the shipped experiment file");
    let original: Lines = bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    // 7,397 lines and the newline after the last: header, rows, one space, nothing.
    assert_eq!(original.len(), 7398, "the shipped file's lines");
    let original = &original[..original.len() - 1];
    let scratch = tempfile::tempdir().unwrap();
    check(&scratch.path().join("whole.dat"), &bytes).expect("the shipped file as it is");

    let started = Instant::now();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()) as u64;
    let running: Vec<Mutex<Option<(Instant, String)>>> =
        (0..threads).map(|_| Mutex::new(None)).collect();
    let (mut accepted, mut refused) = (0u64, 0u64);
    let mut failures: Vec<String> = Vec::new();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|t| {
                let slot = &running[t as usize];
                let path = scratch.path().join(format!("fuzz-{t}.dat"));
                scope.spawn(move || {
                    let (mut accepted, mut refused, mut failures) = (0u64, 0u64, Vec::new());
                    for i in (t..total).step_by(threads as usize) {
                        let (applied, text) = case(seed, i, original);
                        let what = format!(
                            "EXPERIMENT_FUZZ_SEED={seed:#x}, iteration {i}, mutations {applied:?}"
                        );
                        *slot.lock().unwrap() = Some((Instant::now(), what.clone()));
                        let outcome = catch_unwind(AssertUnwindSafe(|| check(&path, &text)))
                            .unwrap_or_else(|panic| {
                                let message = panic
                                    .downcast_ref::<String>()
                                    .cloned()
                                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                                    .unwrap_or_default();
                                Err(format!("panicked: {message}"))
                            });
                        *slot.lock().unwrap() = None;
                        match outcome {
                            Ok(true) => accepted += 1,
                            Ok(false) => refused += 1,
                            Err(why) => {
                                let shown = String::from_utf8_lossy(&text[..text.len().min(2000)])
                                    .into_owned();
                                failures.push(format!(
                                    "{what}: {why}\n--- text (first 2000 bytes) ---\n{shown}"
                                ));
                            }
                        }
                    }
                    (accepted, refused, failures)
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
            let (a, r, f) = w.join().expect("a fuzz worker died outside catch_unwind");
            accepted += a;
            refused += r;
            failures.extend(f);
        }
    });
    let elapsed = started.elapsed().as_secs_f64();
    println!(
        "{total} cases (seed {seed:#x}, {threads} threads) in {elapsed:.1} s: {accepted} \
         accepted, {refused} refused"
    );
    assert!(
        failures.is_empty(),
        "{} of {total} cases failed; the first:\n{}",
        failures.len(),
        failures[0]
    );
    // A fuzzer whose cases are all refused (or all taken) tests half the reader.
    assert!(
        accepted * 20 > total && refused * 2 > total,
        "{accepted} accepted, {refused} refused"
    );
}
