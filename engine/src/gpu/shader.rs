//! The WGSL of `shaders/`, embedded, with `#include "file"` lines expanded (WGSL has no
//! includes, and the kernel, EOS and parameter structs must be written once) and the
//! `#bindings` line of a system's shader replaced by the declarations of its twin's
//! `BINDINGS`, so that what a shader binds is stated once, in Rust.

use super::Binding;

/// `(name, text)` of each file named, read from `shaders/` at build time.
macro_rules! embedded {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../../../shaders/", $name)))),*]
    };
}

/// Every shader file, by its path under `shaders/`.
pub const SHADERS: &[(&str, &str)] = embedded![
    "common/params.wgsl",
    "common/physics.wgsl",
    "common/neighbours.wgsl",
    "common/counters.wgsl",
    "common/pick.wgsl",
    "common/deflection.wgsl",
    "bin.wgsl",
    "sort.wgsl",
    "tabulate.wgsl",
    "filter.wgsl",
    "confine.wgsl",
    "probe.wgsl",
    "mirror.wgsl",
    "deflect.wgsl",
    "reorder.wgsl",
    "integrate.wgsl",
    "reduce.wgsl",
    "predict.wgsl",
    "correct.wgsl",
    "exclude.wgsl",
    "interact.wgsl",
    "exchange.wgsl",
    "migrate.wgsl",
    "refresh.wgsl",
];

fn raw(name: &str) -> Option<&'static str> {
    SHADERS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// The line a shader writes where its bindings are declared.
const BINDINGS_LINE: &str = "#bindings";

/// The source of a shader with its includes expanded (each file once) and its
/// `#bindings` line replaced by the declarations of `bindings`. A shader that binds
/// anything has exactly one such line, in its own file; an included one has none.
pub fn source(name: &str, bindings: &[Binding]) -> Result<String, String> {
    let mut out = String::new();
    let mut seen = Vec::new();
    let mut header = Some(super::binding::header(bindings));
    expand(name, &mut out, &mut seen, &mut header)?;
    match header {
        Some(_) if !bindings.is_empty() => Err(format!(
            "`{name}` has no `{BINDINGS_LINE}` line for its {} bindings",
            bindings.len()
        )),
        _ => Ok(out),
    }
}

/// Appends `name` to `out`; `header` is the text of the `#bindings` line, taken where
/// it is met (`None` inside an include, or once used).
fn expand(
    name: &str,
    out: &mut String,
    seen: &mut Vec<String>,
    header: &mut Option<String>,
) -> Result<(), String> {
    if seen.iter().any(|s| s == name) {
        return Ok(());
    }
    seen.push(name.to_owned());
    let text = raw(name).ok_or_else(|| format!("no shader `{name}` in shaders/"))?;
    for line in text.lines() {
        let trimmed = line.trim();
        if let Some(rest) = trimmed.strip_prefix("#include") {
            expand(rest.trim().trim_matches('"'), out, seen, &mut None)?;
        } else if trimmed == BINDINGS_LINE {
            let declarations = header
                .take()
                .ok_or_else(|| format!("`{name}`: a `{BINDINGS_LINE}` line out of place"))?;
            out.push_str(&declarations);
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(())
}
