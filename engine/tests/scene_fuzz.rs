//! Fuzzes the scene loader with mutations of the shipped scenes: whatever a user writes,
//! `parse`, `check` and `build` (what the command line calls) must never panic, every
//! error must say where the problem is, and a scene that builds must be one a run can
//! start from; and the lattice stage must count what the build makes.
//!
//! The seed and the count are fixed, so CI runs the same mutations every time; set
//! `SCENE_FUZZ_SEED` and `SCENE_FUZZ_COUNT` (mutations in all) to explore further.
//! A failure prints the seed, the scene, the iteration, the mutations and the text.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sluice_engine::scene::{
    self, Footprint, HeightProbe, PressureProbe, Resolution, Scene, SceneBody, Setup,
};
use sluice_engine::{Kind, SceneError};

const SEED: u64 = 0x51_0C_E5_EE_D0;

/// Mutations in all, shared evenly among the seed scenes so that more seeds do not
/// lengthen the run: about 10 s on two cores.
const COUNT: u64 = 60_000;

/// A scene that checks out but spans more lattice points than this is not built:
/// building visits every point, and a mutated dp can ask for up to 2^31 of them. The
/// largest shipped scene spans 5.1e5.
const BUILD_POINTS: u64 = 600_000;

/// Nor one with more cells: the cell table is allocated whole (2^30 cells is 8 GiB).
const BUILD_CELLS: u64 = 4_000_000;

/// A case slower than this is taken for a hang (a case takes milliseconds).
const CASE_TIMEOUT: Duration = Duration::from_secs(20);

/// The scene's own fields: the first name of every field path in an error.
const TOP_LEVEL: &[&str] = &[
    "name",
    "dimension",
    "domain",
    "resolution",
    "physics",
    "bodies",
    "gauges",
    "run",
    "backend",
];

/// Every other name a field path in an error may be made of (`bodies[1] (Tank).layers`).
const FIELD_NAMES: &[&str] = &[
    "min",
    "max",
    "Dp",
    "Particles",
    "Fluid",
    "Tank",
    "Solid",
    "Points",
    "positions",
    "velocity",
    "layers",
    "coef_h",
    "h",
    "rho0",
    "coef_sound",
    "sound_speed",
    "h_swl",
    "alpha",
    "cfl",
    "gravity",
    "shepard_every",
    "xsph",
    "euler_every",
    "rho_min",
    "rho_max",
    "density_diffusion",
    "kind",
    "delta",
    "MolteniColagrossi",
    "Fourtakas",
    "FourtakasFull",
    "boundary",
    "Dynamic",
    "Modified",
    "integrator",
    "Verlet",
    "Symplectic",
    "no_penetration",
    "interval",
    "heights",
    "pressures",
    "at",
    "from",
    "normal",
    "offset",
    "forces",
    "body",
    "end_time",
    "output_interval",
    "output",
    "dt_min",
    "max_excluded_fraction",
    "max_clamped_steps",
];

/// The literals the format knows besides its field and variant names.
const LITERALS: &[&str] = &["Scene", "Some", "None", "true", "false", "inf", "NaN"];

/// An identifier a rename may put in place of another: any field, variant or literal
/// the format knows, so that a rename often yields a different valid scene rather than
/// an error.
fn vocabulary(rng: &mut StdRng) -> &'static str {
    let all = [TOP_LEVEL, FIELD_NAMES, LITERALS];
    let n: usize = all.iter().map(|a| a.len()).sum();
    let mut i = rng.random_range(0..n);
    for words in all {
        if i < words.len() {
            return words[i];
        }
        i -= words.len();
    }
    unreachable!("i < n")
}

/// Numbers at the edges: zeros, signs, f32's limits and past them, u32 and u64 limits,
/// the non-finite floats as RON spells them, and numbers RON does not accept.
const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "-1",
    "1",
    "2",
    "3",
    "4",
    "16",
    "17",
    "1e-30",
    "-1e-30",
    "1e30",
    "-1e30",
    "1e300",
    "-1e300",
    "1e-300",
    "1e-45",
    "1e-38",
    "3.4e38",
    "3.5e38",
    "-3.4e38",
    "1e-6",
    "1e6",
    "1e9",
    "4294967295",
    "4294967296",
    "-4294967296",
    "9223372036854775807",
    "18446744073709551615",
    "18446744073709551616",
    "-18446744073709551616",
    "inf",
    "-inf",
    "+inf",
    "NaN",
    "-NaN",
    "inff64",
    "NaNf32",
    "nan",
    "Infinity",
    "1_000",
    "0x10",
    "0b11",
    "1.",
    ".5",
    "1e",
    "1e+",
    "--1",
    "+1",
    "1.0.0",
    "0.02",
    "0.005",
    "1.5",
    "100000000",
];

/// Stray text to insert: brackets, quotes, separators, comment starts, escapes and
/// characters outside ASCII (a byte order mark, a NUL, a combining mark, an emoji).
const STRAY: &[&str] = &[
    "(", ")", "[", "]", "{", "}", "\"", "'", ",", ":", ";", "//", "/*", "*/", "\\", "#", "-", ".",
    "e", " ", "\n", "\t", "\r", "é", "∞", "\u{0}", "\u{feff}", "\u{301}", "🦀", "r#\"", "b'a'",
    "Some(", "None", "()", "[]", ",,",
];

/// Fields to insert, each with the struct it belongs in (the identifier before the
/// struct's parenthesis): a few values are sane, most sit at an edge.
const FIELDS: &[(&str, &str)] = &[
    ("physics", "h: Some(1e-7)"),
    ("physics", "h: Some(0.5)"),
    ("physics", "h: Some(1e30)"),
    ("physics", "h: Some(3e-5)"),
    ("physics", "h: Some(1e-38)"),
    ("physics", "coef_h: 1e-20"),
    ("physics", "coef_h: 1e20"),
    ("physics", "coef_h: 0.3"),
    ("physics", "sound_speed: Some(1e-25)"),
    ("physics", "sound_speed: Some(3e19)"),
    ("physics", "sound_speed: Some(10.0)"),
    ("physics", "coef_sound: 3e38"),
    ("physics", "h_swl: Some(3e38)"),
    ("physics", "h_swl: Some(1e-40)"),
    ("physics", "rho0: 1e-40"),
    ("physics", "rho0: 1e36"),
    ("physics", "rho0: 3e38"),
    ("physics", "rho_min: -inf"),
    ("physics", "rho_max: inf"),
    ("physics", "rho_max: 3e38"),
    ("physics", "rho_min: -3e38"),
    ("physics", "gravity: Some([0.0, -1e30])"),
    ("physics", "gravity: Some([0.0, 0.0, -3e38])"),
    ("physics", "gravity: Some([0.0, 0.0])"),
    ("physics", "gravity: Some([0.0, 9.81])"),
    ("physics", "gravity: None"),
    ("physics", "alpha: 1e30"),
    ("physics", "cfl: 1.0"),
    ("physics", "xsph: None"),
    ("physics", "xsph: Some(1.0)"),
    ("physics", "shepard_every: None"),
    ("physics", "shepard_every: Some(0)"),
    ("physics", "shepard_every: Some(4294967295)"),
    ("physics", "euler_every: 0"),
    ("physics", "euler_every: 4294967295"),
    ("Tank", "layers: 16"),
    ("Tank", "layers: 17"),
    ("Tank", "layers: 3"),
    ("Solid", "layers: 0"),
    ("Solid", "layers: 4294967295"),
    ("Solid", "layers: 2"),
    ("Fluid", "layers: 2"),
    ("Fluid", "velocity: Some([1.0, 0.0])"),
    ("Fluid", "velocity: Some([1e30, 0.0, 0.0])"),
    ("Fluid", "velocity: Some([NaN, 0.0])"),
    ("Fluid", "velocity: Some([1.0])"),
    ("Tank", "velocity: Some([1.0, 0.0])"),
    ("gauges", "interval: 0.0"),
    ("gauges", "interval: 1e-300"),
    ("gauges", "interval: NaN"),
    ("gauges", "heights: [(name: \"X\", at: [0.1])]"),
    (
        "gauges",
        "pressures: [(name: \"X\", at: [0.1, 0.1], normal: [0.0, 1.0])]",
    ),
    (
        "gauges",
        "pressures: [(name: \"X\", at: [3e38, 0.1], normal: [1.0, 0.0])]",
    ),
    ("", "offset: Some(3e38)"),
    ("", "offset: Some(inf)"),
    ("", "offset: Some(-1.0)"),
    ("", "from: Some(NaN)"),
    ("", "from: Some(-3e38)"),
    ("run", "dt_min: 1e30"),
    ("run", "dt_min: -1.0"),
    ("run", "max_excluded_fraction: 2.0"),
    ("run", "output_interval: 1e-300"),
    ("run", "end_time: 1e300"),
    ("run", "output: Some(\"\")"),
    ("run", "output: None"),
    ("run", "max_clamped_steps: Some(0)"),
    ("run", "max_clamped_steps: Some(18446744073709551615)"),
    ("run", "dt_min: 1e-9"),
    ("Scene", "backend: Some(\"gpu\")"),
    ("Scene", "backend: Some(\"\")"),
    ("Scene", "physics: ()"),
    ("Scene", "gauges: ()"),
    ("Scene", "resolution: Particles(1)"),
    ("Scene", "resolution: Particles(18446744073709551615)"),
    ("Scene", "resolution: Particles(5000)"),
    ("Scene", "resolution: Dp(1e-6)"),
    ("Scene", "resolution: Dp(3e38)"),
    ("Scene", "dimension: 3"),
    ("Scene", "domain: (min: [-1e30, -1e30], max: [1e30, 1e30])"),
    (
        "Scene",
        "domain: (min: [-3e38, -3e38, -3e38], max: [3e38, 3e38, 3e38])",
    ),
];

/// Bodies to insert at the head of `bodies`, for both dimensions: most are valid in
/// one of them, and the point sets hold the layouts a lattice never makes.
const BODIES: &[&str] = &[
    "Fluid(min: [0.1, 0.1], max: [0.2, 0.2])",
    "Fluid(min: [0.1, 0.1, 0.1], max: [0.2, 0.2, 0.2])",
    "Solid(min: [0.1, 0.1], max: [0.3, 0.3], layers: 16)",
    "Tank(min: [0.0, 0.0], max: [0.1, 0.1])",
    "Fluid(min: [0.1, 0.1], max: [0.1, 0.1])",
    "Points(positions: [[0.1, 0.1], [0.1, 0.1]])",
    "Points(positions: [[0.1, 0.1, 0.1]])",
    "Points(positions: [])",
    "Points(positions: [[0.1, 0.1]], velocity: Some([1e30, 0.0]))",
    "Points(positions: [[0.0, 0.0], [-0.05, -0.05]])",
    "Points(positions: [[3e38, 0.1]])",
    "Points(positions: [[0.1]])",
];

/// Values of another type to put in place of a number.
const OTHER_TYPES: &[&str] = &[
    "\"x\"",
    "\"\"",
    "()",
    "[]",
    "None",
    "Some(1.0)",
    "Some(Some(1.0))",
    "true",
    "'a'",
    "(min: [0.0], max: [1.0])",
    "Dp(0.01)",
    "[1.0, 2.0]",
];

#[derive(Clone, Copy, Debug, PartialEq)]
enum Tok {
    Space,
    Comment,
    Number,
    Ident,
    Str,
    Punct,
}

/// A token's kind and byte range.
#[derive(Clone, Copy, Debug)]
struct Token {
    kind: Tok,
    start: usize,
    end: usize,
}

/// Splits RON text into tokens, well enough to mutate it: every byte belongs to one
/// token, so any range of tokens is a valid `str` slice.
fn tokenize(text: &str) -> Vec<Token> {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let at = |i: usize| chars.get(i).map(|&(_, c)| c);
    let offset = |i: usize| chars.get(i).map_or(text.len(), |&(o, _)| o);
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i].1;
        let start = i;
        let kind = if c.is_whitespace() {
            while at(i).is_some_and(char::is_whitespace) {
                i += 1;
            }
            Tok::Space
        } else if c == '/' && at(i + 1) == Some('/') {
            while at(i).is_some_and(|c| c != '\n') {
                i += 1;
            }
            Tok::Comment
        } else if c == '/' && at(i + 1) == Some('*') {
            i += 2;
            while i < chars.len() && !(at(i) == Some('*') && at(i + 1) == Some('/')) {
                i += 1;
            }
            i = (i + 2).min(chars.len());
            Tok::Comment
        } else if c == '"' {
            i += 1;
            while let Some(c) = at(i) {
                i += if c == '\\' { 2 } else { 1 };
                if c == '"' {
                    break;
                }
            }
            i = i.min(chars.len());
            Tok::Str
        } else if c.is_ascii_digit()
            || (matches!(c, '-' | '+' | '.') && at(i + 1).is_some_and(|c| c.is_ascii_digit()))
        {
            i += 1;
            while let Some(c) = at(i) {
                let exponent_sign = matches!(c, '-' | '+') && matches!(at(i - 1), Some('e' | 'E'));
                if !(c.is_ascii_alphanumeric() || c == '.' || c == '_' || exponent_sign) {
                    break;
                }
                i += 1;
            }
            Tok::Number
        } else if c.is_alphabetic() || c == '_' {
            while at(i).is_some_and(|c| c.is_alphanumeric() || c == '_') {
                i += 1;
            }
            Tok::Ident
        } else {
            i += 1;
            Tok::Punct
        };
        tokens.push(Token {
            kind,
            start: offset(start),
            end: offset(i),
        });
    }
    tokens
}

fn splice(text: &str, start: usize, end: usize, with: &str) -> String {
    format!("{}{with}{}", &text[..start], &text[end..])
}

fn pick<'a, T>(rng: &mut StdRng, items: &'a [T]) -> Option<&'a T> {
    (!items.is_empty()).then(|| &items[rng.random_range(0..items.len())])
}

/// A random char boundary of `text`, its end included.
fn boundary(rng: &mut StdRng, text: &str) -> usize {
    let mut bounds: Vec<usize> = text.char_indices().map(|(i, _)| i).collect();
    bounds.push(text.len());
    bounds[rng.random_range(0..bounds.len())]
}

fn tokens_of(text: &str, kind: Tok) -> Vec<Token> {
    tokenize(text)
        .into_iter()
        .filter(|t| t.kind == kind)
        .collect()
}

/// The end of the value that starts at token `from`: the byte after it, and whether a
/// comma follows it at the same depth (then `end` is past that comma).
fn value_end(text: &str, tokens: &[Token], from: usize) -> (usize, bool) {
    let mut depth = 0i32;
    let mut end = tokens.get(from).map_or(text.len(), |t| t.start);
    for t in &tokens[from..] {
        if t.kind == Tok::Punct {
            match &text[t.start..t.end] {
                "(" | "[" | "{" => depth += 1,
                ")" | "]" | "}" => {
                    if depth == 0 {
                        return (end, false);
                    }
                    depth -= 1;
                }
                "," if depth == 0 => return (t.end, true),
                _ => {}
            }
        }
        end = t.end;
    }
    (end, false)
}

/// The byte range of a struct field `name: value,` picked at random, and whether it
/// ends with its comma.
fn field_span(rng: &mut StdRng, text: &str) -> Option<(usize, usize, bool)> {
    let tokens = tokenize(text);
    let solid: Vec<usize> = (0..tokens.len())
        .filter(|&i| !matches!(tokens[i].kind, Tok::Space | Tok::Comment))
        .collect();
    let fields: Vec<(usize, usize)> = solid
        .windows(2)
        .filter(|w| {
            tokens[w[0]].kind == Tok::Ident && &text[tokens[w[1]].start..tokens[w[1]].end] == ":"
        })
        .map(|w| (w[0], w[1]))
        .collect();
    let &(name, colon) = pick(rng, &fields)?;
    let (end, comma) = value_end(text, &tokens, colon + 1);
    Some((tokens[name].start, end, comma))
}

/// Byte offsets just inside the opening parenthesis of each struct named `name` (the
/// identifier before it, as in `Tank(` or `physics: (`), or of every struct.
fn struct_opens(text: &str, name: Option<&str>) -> Vec<usize> {
    let tokens: Vec<Token> = tokenize(text)
        .into_iter()
        .filter(|t| !matches!(t.kind, Tok::Space | Tok::Comment))
        .collect();
    let word = |i: usize| &text[tokens[i].start..tokens[i].end];
    (0..tokens.len())
        .filter(|&i| word(i) == "(")
        .filter(|&i| {
            let before = match i {
                0 => None,
                1 => Some(word(0)),
                _ if word(i - 1) == ":" => Some(word(i - 2)),
                _ => Some(word(i - 1)),
            };
            name.is_none_or(|n| before == Some(n))
        })
        .map(|i| tokens[i].end)
        .collect()
}

/// Sets `field` (`name: value`) in the struct whose contents start at `at`: replaces
/// the value where the struct has that field, so that a set often stays valid RON, or
/// inserts it.
fn set_field(text: &str, at: usize, field: &str) -> (&'static str, String) {
    let (name, value) = field.split_once(": ").unwrap();
    let tokens: Vec<Token> = tokenize(text)
        .into_iter()
        .filter(|t| t.start >= at && !matches!(t.kind, Tok::Space | Tok::Comment))
        .collect();
    let word = |i: usize| &text[tokens[i].start..tokens[i].end];
    let mut depth = 0;
    for i in 0..tokens.len() {
        match word(i) {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" if depth == 0 => break,
            ")" | "]" | "}" => depth -= 1,
            w if depth == 0 && w == name && i + 2 < tokens.len() && word(i + 1) == ":" => {
                let start = tokens[i + 2].start;
                let (end, comma) = value_end(text, &tokens, i + 2);
                let end = if comma { end - 1 } else { end };
                return ("set a field", splice(text, start, end, value));
            }
            _ => {}
        }
    }
    (
        "insert a field",
        splice(text, at, at, &format!("{field}, ")),
    )
}

/// One mutation of `text`, and its name for the failure report.
fn mutate(rng: &mut StdRng, text: &str) -> (&'static str, String) {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let out = match rng.random_range(0..24) {
        0..=5 => {
            let numbers = tokens_of(text, Tok::Number);
            pick(rng, &numbers).map(|t| {
                let with = if rng.random_bool(0.7) {
                    pick(rng, EXTREMES).unwrap().to_string()
                } else {
                    // The same number scaled by a power of ten, or negated.
                    let x: f64 = text[t.start..t.end].parse().unwrap_or(1.0);
                    let k = rng.random_range(-40..=40);
                    let sign = if rng.random_bool(0.2) { -1.0 } else { 1.0 };
                    format!("{:e}", sign * x * 10f64.powi(k))
                };
                ("number", splice(text, t.start, t.end, &with))
            })
        }
        6 => {
            let numbers = tokens_of(text, Tok::Number);
            pick(rng, &numbers).map(|t| {
                let with = pick(rng, OTHER_TYPES).unwrap();
                ("number to another type", splice(text, t.start, t.end, with))
            })
        }
        7 | 8 => {
            let idents = tokens_of(text, Tok::Ident);
            pick(rng, &idents).map(|t| {
                let name = &text[t.start..t.end];
                let with = match rng.random_range(0..4) {
                    0 => {
                        let mut shorter = name.to_string();
                        shorter.pop();
                        shorter
                    }
                    1 => format!("{name}s"),
                    2 => name.to_uppercase(),
                    _ => vocabulary(rng).to_string(),
                };
                ("rename", splice(text, t.start, t.end, &with))
            })
        }
        9 => {
            let solid: Vec<Token> = tokenize(text)
                .into_iter()
                .filter(|t| t.kind != Tok::Space)
                .collect();
            pick(rng, &solid).map(|t| ("delete a token", splice(text, t.start, t.end, "")))
        }
        10 => {
            let solid: Vec<Token> = tokenize(text)
                .into_iter()
                .filter(|t| t.kind != Tok::Space)
                .collect();
            pick(rng, &solid).map(|t| {
                let token = &text[t.start..t.end];
                ("duplicate a token", splice(text, t.end, t.end, token))
            })
        }
        11 => {
            let solid: Vec<Token> = tokenize(text)
                .into_iter()
                .filter(|t| t.kind != Tok::Space)
                .collect();
            (solid.len() >= 2).then(|| {
                let i = rng.random_range(0..solid.len() - 1);
                let (a, b) = (solid[i], solid[i + 1]);
                let swapped = format!(
                    "{}{}{}{}{}",
                    &text[..a.start],
                    &text[b.start..b.end],
                    &text[a.end..b.start],
                    &text[a.start..a.end],
                    &text[b.end..]
                );
                ("swap two tokens", swapped)
            })
        }
        12 => {
            let mut lines = lines.clone();
            (!lines.is_empty()).then(|| {
                let i = rng.random_range(0..lines.len());
                match rng.random_range(0..3) {
                    0 => {
                        lines.remove(i);
                        ("delete a line", lines.concat())
                    }
                    1 => {
                        lines.insert(i, lines[i]);
                        ("duplicate a line", lines.concat())
                    }
                    _ => {
                        let j = rng.random_range(0..lines.len());
                        lines.swap(i, j);
                        ("swap two lines", lines.concat())
                    }
                }
            })
        }
        13 => {
            let at = boundary(rng, text);
            Some(("truncate", text[..at].to_string()))
        }
        14 => {
            let at = boundary(rng, text);
            let stray = pick(rng, STRAY).unwrap();
            Some(("insert a stray character", splice(text, at, at, stray)))
        }
        15 => {
            // Byte level: one char becomes any printable ASCII char.
            let at = boundary(rng, text);
            let len = text[at..].chars().next().map_or(0, char::len_utf8);
            let c = char::from(rng.random_range(0x20u8..0x7f));
            Some(("replace a char", splice(text, at, at + len, &c.to_string())))
        }
        16 => field_span(rng, text)
            .map(|(start, end, _)| ("drop a field", splice(text, start, end, ""))),
        17 => field_span(rng, text).map(|(start, end, comma)| {
            let field = &text[start..end];
            let copy = if comma {
                field.to_string()
            } else {
                format!(", {field}")
            };
            ("duplicate a field", splice(text, end, end, &copy))
        }),
        18 => {
            // A vector one component shorter or longer, or empty.
            let tokens = tokenize(text);
            let opens: Vec<usize> = (0..tokens.len())
                .filter(|&i| &text[tokens[i].start..tokens[i].end] == "[")
                .collect();
            pick(rng, &opens).map(|&i| {
                let (end, _) = value_end(text, &tokens, i + 1);
                let inner = &text[tokens[i].end..end];
                let parts: Vec<&str> = inner.split(',').filter(|p| !p.trim().is_empty()).collect();
                let resized = match rng.random_range(0..3) {
                    0 => parts[..parts.len().saturating_sub(1)].join(","),
                    1 => {
                        let extra = pick(rng, &parts).copied().unwrap_or("0.0");
                        let mut parts = parts.clone();
                        parts.push(extra);
                        parts.join(",")
                    }
                    _ => String::new(),
                };
                (
                    "resize a vector",
                    splice(text, tokens[i].end, end, &resized),
                )
            })
        }
        22 => {
            // A body at the head of the list.
            text.find("bodies: [").map(|at| {
                let at = at + "bodies: [".len();
                let body = pick(rng, BODIES).unwrap();
                ("insert a body", splice(text, at, at, &format!("{body}, ")))
            })
        }
        _ => {
            // A field put in the struct it belongs in, or where it does not belong; a
            // missing `physics` or `gauges` struct is added with it.
            let &(owner, field) = pick(rng, FIELDS).unwrap();
            let anywhere = rng.random_bool(0.2) || owner.is_empty();
            let opens = struct_opens(text, if anywhere { None } else { Some(owner) });
            match pick(rng, &opens) {
                Some(&at) => Some(set_field(text, at, field)),
                None => struct_opens(text, Some("Scene")).first().map(|&at| {
                    let wrapped = format!("{owner}: ({field}), ");
                    ("insert a struct", splice(text, at, at, &wrapped))
                }),
            }
        }
    };
    out.unwrap_or_else(|| ("none (nothing to mutate)", text.to_string()))
}

#[derive(Default)]
struct Tally {
    mutations: u64,
    parse_errors: u64,
    invalid: u64,
    built: u64,
    too_big_to_build: u64,
}

impl Tally {
    fn add(&mut self, other: &Tally) {
        self.mutations += other.mutations;
        self.parse_errors += other.parse_errors;
        self.invalid += other.invalid;
        self.built += other.built;
        self.too_big_to_build += other.too_big_to_build;
    }
}

enum Outcome {
    ParseError,
    Invalid,
    Built,
    TooBigToBuild,
}

/// A parse error names the file, a line and a column that exist in the text, and a
/// message.
fn check_parse_error(e: &SceneError, path: &Path, text: &str) -> Result<(), String> {
    let SceneError::Parse {
        path: p,
        line,
        col,
        message,
    } = e
    else {
        return Err(format!("parse gave a non-parse error: {e}"));
    };
    let lines: Vec<&str> = text.split('\n').collect();
    if p != path {
        return Err(format!(
            "the parse error names {}, not {}",
            p.display(),
            path.display()
        ));
    }
    if message.trim().is_empty() {
        return Err(format!("the parse error has no message: {e}"));
    }
    if !(1..=lines.len()).contains(line) {
        return Err(format!("line {line} of a {}-line text: {e}", lines.len()));
    }
    let chars = lines[line - 1].chars().count();
    if !(1..=chars + 1).contains(col) {
        return Err(format!("column {col} of a {chars}-char line: {e}"));
    }
    let head = format!("{}:{line}:{col}: ", path.display());
    let shown = e.to_string();
    if !(shown.starts_with(&head) && shown.len() > head.len()) {
        return Err(format!(
            "the parse error should start with {head:?}: {shown}"
        ));
    }
    Ok(())
}

/// A validation error names the file and a field of the format, its value, and what
/// was expected.
fn check_invalid(e: &SceneError, path: &Path) -> Result<(), String> {
    let SceneError::Invalid {
        path: p,
        field,
        value,
        expected,
        ..
    } = e
    else {
        return Err(format!("validation gave a non-validation error: {e}"));
    };
    if p != path {
        return Err(format!(
            "the error names {}, not {}",
            p.display(),
            path.display()
        ));
    }
    let segments: Vec<&str> = field
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|s| !s.is_empty())
        .collect();
    let known = |s: &&str| {
        TOP_LEVEL.contains(s) || FIELD_NAMES.contains(s) || s.chars().all(|c| c.is_ascii_digit())
    };
    if !(segments.first().is_some_and(|s| TOP_LEVEL.contains(s)) && segments.iter().all(known)) {
        return Err(format!(
            "the error names no field of the format ({field:?}): {e}"
        ));
    }
    if value.is_empty() {
        return Err(format!("the error gives no value: {e}"));
    }
    if !expected.contains("expected") {
        return Err(format!("the error does not say what was expected: {e}"));
    }
    let head = format!("{}: `{field}` is {value}: ", path.display());
    let shown = e.to_string();
    if !(shown.starts_with(&head) && shown.len() > head.len()) {
        return Err(format!("the error should start with {head:?}: {shown}"));
    }
    Ok(())
}

/// What a built scene must be for a run to start from it.
fn check_setup(scene: &Scene, footprint: &Footprint, setup: &Setup) -> Result<(), String> {
    let state = &setup.state;
    let p = &state.params;
    let dim = scene.dimension as usize;
    let mut floats: Vec<(&str, f32)> = vec![
        ("h", p.h),
        ("mass", p.mass),
        ("rho0", p.rho0),
        ("inv_rho0", p.inv_rho0),
        ("tait_b", p.tait_b),
        ("c0", p.c0),
        ("eta2", p.eta2),
        ("kernel_w", p.kernel_w),
        ("cfl", p.cfl),
        ("dp", p.dp),
    ];
    if let Some((name, x)) = floats.iter().find(|(_, x)| !(x.is_finite() && *x > 0.0)) {
        return Err(format!("params.{name} = {x}, expected finite and > 0"));
    }
    floats.extend([
        ("alpha", p.alpha),
        ("kernel_f", p.kernel_f),
        ("xsph_eps", p.xsph_eps),
        ("rho_min", p.rho_min),
        ("rho_max", p.rho_max),
        ("dt_min", p.dt_min),
    ]);
    for a in 0..4 {
        floats.extend([
            ("gravity", p.gravity[a]),
            ("domain_min", p.domain_min[a]),
            ("domain_max", p.domain_max[a]),
        ]);
    }
    if let Some((name, x)) = floats.iter().find(|(_, x)| !x.is_finite()) {
        return Err(format!("params.{name} = {x}, expected finite"));
    }
    if p.dim != scene.dimension || p.dp != footprint.dp || p.h != footprint.h {
        return Err(format!(
            "params {p:?} disagree with the footprint {footprint:?}"
        ));
    }

    let parts = &state.particles;
    let n = parts.len();
    if n != setup.fluid + setup.boundary || setup.fluid == 0 {
        return Err(format!(
            "{n} particles for {} fluid + {} boundary",
            setup.fluid, setup.boundary
        ));
    }
    if n as u64 > footprint.lattice_points {
        return Err(format!("{n} particles, over the footprint {footprint:?}"));
    }
    // The lattice stage counts without placing a particle; the build must make exactly
    // what it counted, body by body.
    if (setup.fluid, setup.boundary) != (footprint.fluid, footprint.boundary) {
        return Err(format!(
            "built {} fluid + {} boundary, the lattice counted {footprint:?}",
            setup.fluid, setup.boundary
        ));
    }
    let mut built = vec![None; scene.bodies.len()];
    for b in setup.world.query::<&SceneBody>().iter() {
        built[b.index] = Some(b.particles());
    }
    let counted: Vec<Option<usize>> = footprint.per_body.iter().copied().map(Some).collect();
    if built != counted {
        return Err(format!("bodies built {built:?}, counted {counted:?}"));
    }
    let xsph_len = if setup.xsph { n } else { 0 };
    let lengths = [
        parts.vel.len(),
        parts.vel_prev.len(),
        parts.rho.len(),
        parts.rho_prev.len(),
        parts.press.len(),
        parts.kind.len(),
        parts.id.len(),
        parts.key.len(),
        parts.acc.len(),
        parts.drho.len(),
        parts.visc_max.len(),
    ];
    if lengths.iter().any(|&l| l != n) || parts.vel_move.len() != xsph_len {
        return Err(format!("columns of lengths {lengths:?} for {n} particles"));
    }
    let (lo, hi) = (&scene.domain.min, &scene.domain.max);
    for i in 0..n {
        let kind = if i < setup.boundary {
            Kind::BOUNDARY
        } else {
            Kind::FLUID
        };
        let pos = parts.pos[i].to_array();
        let inside = (0..dim).all(|a| {
            let slack = 1e-3 * p.dp + 1e-6 * pos[a].abs();
            pos[a] >= lo[a] - slack && pos[a] <= hi[a] + slack
        });
        if parts.id[i] != i as u32 || parts.kind[i] != kind {
            return Err(format!(
                "particle {i} has id {} and {:?}",
                parts.id[i], parts.kind[i]
            ));
        }
        if !(inside && (dim == 3 || pos[2] == 0.0)) {
            return Err(format!(
                "particle {i} at {pos:?} is outside the domain {lo:?}..{hi:?}"
            ));
        }
        let (rho, press) = (parts.rho[i], parts.press[i]);
        if !(rho.is_finite() && rho > 0.0 && press.is_finite() && parts.rho_prev[i] == rho) {
            return Err(format!("particle {i} starts with rho = {rho}, p = {press}"));
        }
        if !(parts.vel[i].is_finite() && parts.vel_prev[i] == parts.vel[i]) {
            return Err(format!(
                "particle {i} starts with v = {}, v_prev = {}",
                parts.vel[i], parts.vel_prev[i]
            ));
        }
    }

    let grid = &state.grid;
    let cells: u64 = grid.dims.iter().map(|&d| d as u64).product();
    if grid.dims.contains(&0) || (dim == 2 && grid.dims[2] != 1) || cells > scene::MAX_CELLS {
        return Err(format!("grid of {:?} cells", grid.dims));
    }
    if !(grid.cell.is_finite() && grid.cell > 0.0 && grid.inv_cell.is_finite()) {
        return Err(format!("grid cell of side {}", grid.cell));
    }
    if state.cell_begin.len() != grid.nkeys() as usize + 1 {
        return Err(format!(
            "cell table of {} entries for {} keys",
            state.cell_begin.len(),
            grid.nkeys()
        ));
    }
    if !(setup.h_swl.is_finite() && setup.h_swl > 0.0) {
        return Err(format!("h_swl = {}", setup.h_swl));
    }
    if !(setup.gauge_interval.is_finite() && setup.gauge_interval > 0.0) {
        return Err(format!("gauge interval {}", setup.gauge_interval));
    }
    let heights: Vec<HeightProbe> = setup
        .world
        .query::<&HeightProbe>()
        .iter()
        .cloned()
        .collect();
    let pressures: Vec<PressureProbe> = setup
        .world
        .query::<&PressureProbe>()
        .iter()
        .cloned()
        .collect();
    if heights.len() != scene.gauges.heights.len()
        || pressures.len() != scene.gauges.pressures.len()
    {
        return Err("the probes are not the scene's gauges".into());
    }
    if let Some(h) = heights.iter().find(|h| !h.at.is_finite()) {
        return Err(format!("height probe {h:?}"));
    }
    if let Some(pr) = pressures
        .iter()
        .find(|pr| !(pr.at.is_finite() && pr.fluid_at.is_finite()))
    {
        return Err(format!("pressure probe {pr:?}"));
    }
    Ok(())
}

/// Parses, checks and, when it is small enough, builds one text, as the command line
/// does; every error must be one a user can act on.
fn exercise(path: &Path, text: &str) -> Result<Outcome, String> {
    let scene = match scene::parse(path, text) {
        Ok(scene) => scene,
        Err(e) => return check_parse_error(&e, path, text).map(|()| Outcome::ParseError),
    };
    let footprint = match scene::check(&scene, path) {
        Ok(f) => f,
        Err(e) => {
            check_invalid(&e, path)?;
            // `build` must refuse it too, with the same words: it runs `check` first.
            return match scene::build(&scene, path) {
                Ok(_) => Err(format!("check refused the scene ({e}) but build took it")),
                Err(b) if b.to_string() != e.to_string() => {
                    Err(format!("check said {e}, build said {b}"))
                }
                Err(_) => Ok(Outcome::Invalid),
            };
        }
    };
    if footprint.lattice_points > scene::MAX_LATTICE_POINTS || footprint.cells > scene::MAX_CELLS {
        return Err(format!("check let {footprint:?} through, over the limits"));
    }
    if footprint.lattice_points > BUILD_POINTS || footprint.cells > BUILD_CELLS {
        return Ok(Outcome::TooBigToBuild);
    }
    match scene::build(&scene, path) {
        Ok(setup) => check_setup(&scene, &footprint, &setup).map(|()| Outcome::Built),
        Err(e) => check_invalid(&e, path).map(|()| Outcome::Invalid),
    }
}

/// One case: the scene's text after 1 to 4 mutations, each iteration from its own
/// stream so that a failure replays alone.
fn case(seed: u64, scene_index: u64, iteration: u64, text: &str) -> (Vec<&'static str>, String) {
    // The three numbers side by side as the key: every case its own ChaCha stream.
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&scene_index.to_le_bytes());
    key[16..24].copy_from_slice(&iteration.to_le_bytes());
    let mut rng = StdRng::from_seed(key);
    let count = match rng.random_range(0..10) {
        0..=4 => 1,
        5..=7 => 2,
        8 => 3,
        _ => 4,
    };
    let mut text = text.to_string();
    let mut applied = Vec::new();
    for _ in 0..count {
        let (name, next) = mutate(&mut rng, &text);
        applied.push(name);
        text = next;
    }
    (applied, text)
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).map_or(default, |v| {
        v.parse()
            .unwrap_or_else(|_| panic!("{name} = {v:?}: expected an unsigned integer"))
    })
}

/// The `.ron` files of `scenes/` and `scenes/stress/` that hold a scene: those whose
/// first token is `Scene` or the unnamed struct's `(`. Others (the stress suite's case
/// list) are left out by name, for the summary.
fn seed_scenes() -> (Vec<(String, String)>, Vec<String>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in [root.clone(), root.join("stress")] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        files.extend(
            entries
                .map(|e| e.expect("read the scenes folder").path())
                .filter(|p| p.extension().is_some_and(|e| e == "ron")),
        );
    }
    files.sort();
    let (mut scenes, mut others) = (Vec::new(), Vec::new());
    for f in &files {
        let name = f.strip_prefix(&root).unwrap().display().to_string();
        let text = std::fs::read_to_string(f).expect("read a scene");
        let first = tokenize(&text)
            .into_iter()
            .find(|t| !matches!(t.kind, Tok::Space | Tok::Comment))
            .map(|t| &text[t.start..t.end]);
        if matches!(first, Some("Scene" | "(")) {
            scenes.push((name, text));
        } else {
            others.push(name);
        }
    }
    (scenes, others)
}

#[test]
fn mutated_scenes_never_panic_and_every_error_says_where() {
    let seed = env_u64("SCENE_FUZZ_SEED", SEED);
    let total = env_u64("SCENE_FUZZ_COUNT", COUNT);
    let (scenes, others) = seed_scenes();
    assert!(
        scenes.len() >= 4,
        "expected the shipped scenes as seeds, found {}",
        scenes.len()
    );
    // The seeds themselves must build and pass what a built mutation must, or the
    // mutations start from nothing.
    for (name, text) in &scenes {
        let path = Path::new(name);
        let scene = scene::parse(path, text).unwrap_or_else(|e| panic!("{e}"));
        let footprint = scene::check(&scene, path).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            footprint.lattice_points <= BUILD_POINTS && footprint.cells <= BUILD_CELLS,
            "{name} is over the fuzz test's build caps: {footprint:?}"
        );
        let setup = scene::build(&scene, path).unwrap_or_else(|e| panic!("{e}"));
        check_setup(&scene, &footprint, &setup).unwrap_or_else(|why| panic!("{name}: {why}"));
    }

    let per_scene = total.div_ceil(scenes.len() as u64);
    let started = Instant::now();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()) as u64;
    let jobs: Vec<(u64, u64)> = (0..scenes.len() as u64)
        .flat_map(|s| (0..per_scene).map(move |i| (s, i)))
        .collect();
    let mut tally = Tally::default();
    let mut failures: Vec<String> = Vec::new();
    // What each worker is running, and since when, for the watchdog.
    let running: Vec<Mutex<Option<(Instant, String)>>> =
        (0..threads).map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|t| {
                let (jobs, scenes, slot) = (&jobs, &scenes, &running[t as usize]);
                scope.spawn(move || {
                    let mut tally = Tally::default();
                    let mut failures = Vec::new();
                    for &(s, i) in jobs.iter().skip(t as usize).step_by(threads as usize) {
                        let (name, base) = &scenes[s as usize];
                        let (applied, text) = case(seed, s, i, base);
                        let what = format!(
                            "SCENE_FUZZ_SEED={seed:#x}, scene {name} (#{s}), iteration {i}, \
                             mutations {applied:?}"
                        );
                        *slot.lock().unwrap() =
                            Some((Instant::now(), format!("{what}\n--- text ---\n{text}")));
                        let path = PathBuf::from(format!("fuzz/{i}/{name}"));
                        let outcome = catch_unwind(AssertUnwindSafe(|| exercise(&path, &text)))
                            .unwrap_or_else(|panic| {
                                let message = panic
                                    .downcast_ref::<String>()
                                    .cloned()
                                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                                    .unwrap_or_default();
                                Err(format!("panicked: {message}"))
                            });
                        *slot.lock().unwrap() = None;
                        tally.mutations += 1;
                        match outcome {
                            Ok(Outcome::ParseError) => tally.parse_errors += 1,
                            Ok(Outcome::Invalid) => tally.invalid += 1,
                            Ok(Outcome::Built) => tally.built += 1,
                            Ok(Outcome::TooBigToBuild) => tally.too_big_to_build += 1,
                            Err(why) => failures
                                .push(format!("{what}: {why}\n--- text ---\n{text}\n------------")),
                        }
                    }
                    (tally, failures)
                })
            })
            .collect();
        // A hung case cannot be stopped, only reported: the process then exits.
        while !workers.iter().all(|w| w.is_finished()) {
            std::thread::sleep(Duration::from_millis(50));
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
            tally.add(&t);
            failures.extend(f);
        }
    });
    let elapsed = started.elapsed().as_secs_f64();
    println!(
        "{} mutations (seed {seed:#x}, {per_scene} per scene, {threads} threads) in {elapsed:.1} s: \
         {} parse errors, {} validation errors, {} built, {} checked but too big to build; \
         seeds: {} scenes, not scenes: {others:?}",
        tally.mutations,
        tally.parse_errors,
        tally.invalid,
        tally.built,
        tally.too_big_to_build,
        scenes.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {} mutations failed; the first:\n{}",
        failures.len(),
        tally.mutations,
        failures[0]
    );
    // A fuzzer whose mutations all die in the parser tests nothing past it.
    let share = |n: u64| n as f64 / tally.mutations as f64;
    assert!(
        share(tally.parse_errors) > 0.05
            && share(tally.invalid) > 0.05
            && share(tally.built) > 0.05,
        "too few mutations reach each stage: {} parse errors, {} validation errors, {} built",
        tally.parse_errors,
        tally.invalid,
        tally.built
    );
}

/// The lattice stage's counts, which the bench and `Resolution::Particles` rely on
/// without building, against what the build makes: every shipped scene, at its own
/// spacing and at others that move the bodies' faces on and off lattice planes.
#[test]
fn the_lattice_counts_what_the_build_makes_for_every_shipped_scene() {
    let (scenes, _) = seed_scenes();
    assert!(scenes.len() >= 5, "{} shipped scenes", scenes.len());
    for (name, text) in &scenes {
        let path = Path::new(name);
        let base = scene::parse(path, text).unwrap_or_else(|e| panic!("{e}"));
        let own = scene::check(&base, path)
            .unwrap_or_else(|e| panic!("{e}"))
            .dp;
        for scale in [1.0, 1.37, 2.0, 3.1] {
            let mut s = base.clone();
            s.resolution = Resolution::Dp(own * scale);
            let what = format!("{name} at dp = {}", own * scale);
            // A coarser lattice may leave a narrow scene without a cell or a body
            // without a particle: then both stages must say so.
            let counted = match scene::check(&s, path) {
                Ok(footprint) => footprint,
                Err(e) if scale > 1.0 => {
                    assert!(scene::build(&s, path).is_err(), "{what}: {e}");
                    continue;
                }
                Err(e) => panic!("{e}"),
            };
            let setup = scene::build(&s, path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(counted.fluid, setup.fluid, "{what}");
            assert_eq!(counted.boundary, setup.boundary, "{what}");
            assert_eq!(counted.particles(), setup.state.particles.len(), "{what}");
            let mut built = vec![0; s.bodies.len()];
            for b in setup.world.query::<&SceneBody>().iter() {
                built[b.index] = b.particles();
            }
            assert_eq!(counted.per_body, built, "{what}");
        }
    }
}

/// `Particles(n)` lands within 1% of n on a shipped scene, at the dp of the one rule
/// the bench calls too.
#[test]
fn a_particle_count_resolves_to_the_dp_of_the_shared_rule() {
    let (scenes, _) = seed_scenes();
    let (name, text) = scenes
        .iter()
        .find(|(name, _)| name == "dam_break_2d.ron")
        .expect("the dam break ships");
    let path = Path::new(name);
    let mut s = scene::parse(path, text).unwrap();
    for target in [500, 3_000, 40_000] {
        s.resolution = Resolution::Particles(target);
        let footprint = scene::check(&s, path).unwrap();
        assert_eq!(footprint.dp, scene::dp_for_count(&s, path, target).unwrap());
        let off = (footprint.particles() as f64 / target as f64 - 1.0).abs();
        assert!(
            off < 0.01,
            "{} particles for {target}",
            footprint.particles()
        );
    }
}
