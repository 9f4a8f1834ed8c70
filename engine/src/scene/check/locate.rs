//! Where a field a check names stands in the scene's RON text. The checks run on the
//! parsed scene, which keeps no spans (ron has none for values), so the field's path
//! (`bodies[1] (Fluid).max`, `resolution.Dp`, `physics.rho_min/rho_max`) is walked
//! through the text's tokens instead: struct keys, list elements, enum variants and
//! `Some(..)` wrappers, with strings and comments skipped.

/// A 1-based line and column (in characters), as ron gives a parse error's.
pub type Position = (usize, usize);

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// An identifier, number or other bare word (`Fluid`, `-0.5`, `1e-6`, `NaN`).
    Word,
    Open,
    Close,
    Colon,
    Comma,
    /// A string or character literal, or any other character.
    Other,
}

struct Token<'a> {
    kind: Kind,
    text: &'a str,
    at: Position,
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '_' | '.' | '+' | '-')
}

fn tokens(text: &str) -> Vec<Token<'_>> {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let mut places = Vec::with_capacity(chars.len());
    let (mut line, mut col) = (1, 1);
    for &(_, c) in &chars {
        places.push((line, col));
        if c == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    let byte = |i: usize| chars.get(i).map_or(text.len(), |&(b, _)| b);
    let char_at = |i: usize| chars.get(i).map(|&(_, c)| c);
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(c) = char_at(i) {
        let start = i;
        i += 1;
        let kind = match c {
            '(' | '[' | '{' => Kind::Open,
            ')' | ']' | '}' => Kind::Close,
            ':' => Kind::Colon,
            ',' => Kind::Comma,
            c if c.is_whitespace() => continue,
            '/' if char_at(i) == Some('/') => {
                while char_at(i).is_some_and(|d| d != '\n') {
                    i += 1;
                }
                continue;
            }
            '/' if char_at(i) == Some('*') => {
                i += 1;
                while char_at(i).is_some()
                    && !(char_at(i) == Some('*') && char_at(i + 1) == Some('/'))
                {
                    i += 1;
                }
                i += 2;
                continue;
            }
            '"' | '\'' => {
                while let Some(d) = char_at(i) {
                    i += if d == '\\' { 2 } else { 1 };
                    if d == c {
                        break;
                    }
                }
                Kind::Other
            }
            c if is_word(c) => {
                while char_at(i).is_some_and(is_word) {
                    i += 1;
                }
                Kind::Word
            }
            _ => Kind::Other,
        };
        out.push(Token {
            kind,
            text: &text[byte(start)..byte(i)],
            at: places[start],
        });
    }
    out
}

/// Past the value that starts at `i`: a word, a bracketed group, or a word naming the
/// group that follows it (`Fluid(..)`, `Some(..)`).
fn value_end(t: &[Token], mut i: usize) -> usize {
    if t.get(i).is_some_and(|x| x.kind == Kind::Word)
        && t.get(i + 1).is_some_and(|x| x.kind == Kind::Open)
    {
        i += 1;
    }
    if t.get(i).is_none_or(|x| x.kind != Kind::Open) {
        return i + 1;
    }
    let mut depth = 0;
    for (j, x) in t.iter().enumerate().skip(i) {
        match x.kind {
            Kind::Open => depth += 1,
            Kind::Close => {
                depth -= 1;
                if depth == 0 {
                    return j + 1;
                }
            }
            _ => {}
        }
    }
    t.len()
}

/// The starts of the items of the group that opens at `open`, up to its close.
fn items(t: &[Token], open: usize) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut i = open + 1;
    while t.get(i).is_some_and(|x| x.kind != Kind::Close) {
        starts.push(i);
        i = value_end(t, i);
        // A struct's item is `key: value`.
        if t.get(i).is_some_and(|x| x.kind == Kind::Colon) {
            i = value_end(t, i + 1);
        }
        if t.get(i).is_some_and(|x| x.kind == Kind::Comma) {
            i += 1;
        }
    }
    starts
}

/// The group a value opens, looking through `Some(..)` and a struct's name.
fn group(t: &[Token], mut i: usize) -> Option<usize> {
    loop {
        match (t.get(i)?.kind, t.get(i + 1).map(|x| x.kind)) {
            (Kind::Word, Some(Kind::Open)) if t[i].text == "Some" => i += 2,
            (Kind::Word, Some(Kind::Open)) => return Some(i + 1),
            (Kind::Open, _) if t[i].text == "(" && items(t, i).len() == 1 => {
                // `Some((..))`'s inner parentheses, or a struct's.
                let inner = i + 1;
                if t.get(inner + 1).is_some_and(|x| x.kind == Kind::Colon) {
                    return Some(i);
                }
                i = inner;
            }
            (Kind::Open, _) => return Some(i),
            _ => return None,
        }
    }
}

/// One step of a field's path: a key, a variant, or a list index.
enum Step<'a> {
    Name(&'a str),
    Index(usize),
}

/// `bodies[1] (Fluid).max` as `bodies`, `1`, `max`: the `(Fluid)` that names the
/// body's kind is not in the text's path. `a/b` (a rule on two fields) is its first.
fn steps(field: &str) -> Option<Vec<Step<'_>>> {
    let mut out = Vec::new();
    for part in field.split('.') {
        let part = part.split(" (").next()?;
        let mut pieces = part.split('[');
        let name = pieces.next()?;
        out.push(Step::Name(name.split('/').next()?));
        for index in pieces {
            out.push(Step::Index(index.strip_suffix(']')?.parse().ok()?));
        }
    }
    Some(out)
}

/// The position of `field` in `text`: of its key, list element or variant; where the
/// text stops short of the field (one left at its default), that of the deepest part
/// of its path the text gives. None where the text gives no part of it.
pub(in crate::scene) fn position(text: &str, field: &str) -> Option<Position> {
    let t = tokens(text);
    let mut value = 0;
    let mut found = None;
    for step in steps(field)? {
        let next = match step {
            Step::Name(name) if t.get(value).is_some_and(|x| x.text == name) => {
                // A variant (`resolution.Dp`): the value is what it wraps.
                Some((value, group(&t, value).map_or(value, |g| g + 1)))
            }
            Step::Name(name) => group(&t, value).and_then(|g| {
                items(&t, g)
                    .into_iter()
                    .find(|&k| {
                        t[k].text == name && t.get(k + 1).is_some_and(|x| x.kind == Kind::Colon)
                    })
                    .map(|k| (k, k + 2))
            }),
            Step::Index(n) => group(&t, value)
                .filter(|&g| t[g].text == "[")
                .and_then(|g| items(&t, g).get(n).copied())
                .map(|k| (k, k)),
        };
        let Some((at, inner)) = next else { break };
        found = Some(t[at].at);
        value = inner;
    }
    found
}

#[cfg(test)]
mod tests {
    use super::position;

    const SCENE: &str = "// a \"quoted\" comment: bodies: [\n\
        Scene(\n    \
            name: \"a (tricky): name [\",\n    \
            resolution: Dp(0.02),\n    \
            /* physics: (cfl: 2.0) */\n    \
            physics: (cfl: 1.5, gravity: Some([0.0, -9.81]), rho_min: 900.0),\n    \
            bodies: [\n        \
                Tank(min: [0.0, 0.0], max: [0.4, 0.3]),\n        \
                Fluid(min: [0.0, 0.0], max: [0.2, 0.2], velocity: Some([1.0, 0.0])),\n    \
            ],\n    \
            gauges: Some((heights: [(name: \"H1\", at: [0.5])])),\n\
        )\n";

    /// Where `needle` first stands in the scene outside a comment, counted by hand.
    fn at(needle: &str) -> Option<(usize, usize)> {
        SCENE.match_indices(needle).find_map(|(i, _)| {
            let before = &SCENE[..i];
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            let line = &SCENE[line_start..SCENE[i..].find('\n').map_or(SCENE.len(), |e| i + e)];
            (!line.contains("//") && !line.contains("/*")).then(|| {
                (
                    before.matches('\n').count() + 1,
                    before[line_start..].chars().count() + 1,
                )
            })
        })
    }

    #[test]
    fn keys_elements_and_variants() {
        for (field, needle) in [
            ("resolution", "resolution"),
            ("resolution.Dp", "Dp(0.02)"),
            ("physics.cfl", "cfl: 1.5"),
            ("physics.gravity", "gravity"),
            ("physics.rho_min/rho_max", "rho_min"),
            ("bodies", "bodies: [\n"),
            ("bodies[0] (Tank)", "Tank"),
            ("bodies[1] (Fluid).max", "max: [0.2"),
            ("bodies[1] (Fluid).velocity", "velocity"),
            ("gauges.heights[0].at", "at: [0.5]"),
        ] {
            assert_eq!(position(SCENE, field), at(needle), "{field}");
        }
    }

    #[test]
    fn a_field_the_text_leaves_out_is_placed_at_what_holds_it() {
        assert_eq!(position(SCENE, "physics.sound_speed"), at("physics: ("));
        assert_eq!(position(SCENE, "bodies[1] (Fluid).layers"), at("Fluid"));
        assert_eq!(position(SCENE, "bodies[5] (Fluid)"), at("bodies: [\n"));
        assert_eq!(position(SCENE, "run.end_time"), None);
        assert_eq!(position("", "run"), None);
    }
}
