//! The WGSL of `shaders/`, embedded, with `#include "file"` lines expanded: WGSL has no
//! includes, and the kernel, EOS and parameter structs must be written once.

/// Every shader file, by its path under `shaders/`.
pub const SHADERS: &[(&str, &str)] = &[
    (
        "common/params.wgsl",
        include_str!("../../../shaders/common/params.wgsl"),
    ),
    (
        "common/physics.wgsl",
        include_str!("../../../shaders/common/physics.wgsl"),
    ),
    (
        "common/neighbours.wgsl",
        include_str!("../../../shaders/common/neighbours.wgsl"),
    ),
    ("bin.wgsl", include_str!("../../../shaders/bin.wgsl")),
    ("sort.wgsl", include_str!("../../../shaders/sort.wgsl")),
    (
        "tabulate.wgsl",
        include_str!("../../../shaders/tabulate.wgsl"),
    ),
    ("filter.wgsl", include_str!("../../../shaders/filter.wgsl")),
    (
        "confine.wgsl",
        include_str!("../../../shaders/confine.wgsl"),
    ),
    ("probe.wgsl", include_str!("../../../shaders/probe.wgsl")),
    ("mirror.wgsl", include_str!("../../../shaders/mirror.wgsl")),
    (
        "reorder.wgsl",
        include_str!("../../../shaders/reorder.wgsl"),
    ),
    (
        "integrate.wgsl",
        include_str!("../../../shaders/integrate.wgsl"),
    ),
    ("reduce.wgsl", include_str!("../../../shaders/reduce.wgsl")),
    (
        "predict.wgsl",
        include_str!("../../../shaders/predict.wgsl"),
    ),
    (
        "correct.wgsl",
        include_str!("../../../shaders/correct.wgsl"),
    ),
    (
        "exclude.wgsl",
        include_str!("../../../shaders/exclude.wgsl"),
    ),
    (
        "interact.wgsl",
        include_str!("../../../shaders/interact.wgsl"),
    ),
];

fn raw(name: &str) -> Option<&'static str> {
    SHADERS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// The source of a shader with its includes expanded (each file once).
pub fn source(name: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut seen = Vec::new();
    expand(name, &mut out, &mut seen)?;
    Ok(out)
}

fn expand(name: &str, out: &mut String, seen: &mut Vec<String>) -> Result<(), String> {
    if seen.iter().any(|s| s == name) {
        return Ok(());
    }
    seen.push(name.to_owned());
    let text = raw(name).ok_or_else(|| format!("no shader `{name}` in shaders/"))?;
    for line in text.lines() {
        match line.trim().strip_prefix("#include") {
            Some(rest) => expand(rest.trim().trim_matches('"'), out, seen)?,
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    Ok(())
}
