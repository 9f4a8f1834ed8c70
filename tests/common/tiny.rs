//! The tiny scene the command-line tests edit: 2D, a 0.2 m water square in a 0.4 m tank
//! at dp = 0.02 (100 fluid + 51 boundary particles), each part replaceable.

#[derive(Clone)]
pub struct Tiny<'a> {
    pub dimension: &'a str,
    pub domain: &'a str,
    pub resolution: &'a str,
    pub physics: &'a str,
    pub bodies: &'a str,
    pub run: &'a str,
}

impl Default for Tiny<'static> {
    fn default() -> Tiny<'static> {
        Tiny {
            dimension: "2",
            domain: "(min: [-0.05, -0.05], max: [0.45, 0.35])",
            resolution: "Dp(0.02)",
            physics: "()",
            bodies: "[\n        Tank(min: [0.0, 0.0], max: [0.4, 0.3]),\n        \
                     Fluid(min: [0.0, 0.0], max: [0.2, 0.2]),\n    ]",
            run: "(end_time: 0.01, output_interval: 0.005)",
        }
    }
}

impl Tiny<'_> {
    pub fn text(&self) -> String {
        format!(
            "// A tiny scene for the command-line tests.\n\
             Scene(\n    \
                 name: \"tiny\",\n    \
                 dimension: {},\n    \
                 domain: {},\n    \
                 resolution: {},\n    \
                 physics: {},\n    \
                 bodies: {},\n    \
                 run: {},\n\
             )\n",
            self.dimension, self.domain, self.resolution, self.physics, self.bodies, self.run
        )
    }
}

/// The base scene with `edits` made: `part = text` replaces a part (`physics = (cfl:
/// 1.5)`), `old ~> new` replaces text in the whole scene; `;` separates edits.
pub fn edited(edits: &str) -> String {
    let mut tiny = Tiny::default();
    let mut replacements = Vec::new();
    for edit in edits.split(';').map(str::trim).filter(|e| !e.is_empty()) {
        if let Some((old, new)) = edit.split_once(" ~> ") {
            replacements.push((old, new));
            continue;
        }
        let (part, text) = edit.split_once(" = ").expect("an edit is `part = text`");
        let slot = match part {
            "dimension" => &mut tiny.dimension,
            "domain" => &mut tiny.domain,
            "resolution" => &mut tiny.resolution,
            "physics" => &mut tiny.physics,
            "bodies" => &mut tiny.bodies,
            "run" => &mut tiny.run,
            _ => panic!("the tiny scene has no part {part:?}"),
        };
        *slot = text;
    }
    replacements
        .into_iter()
        .fold(tiny.text(), |text, (old, new)| {
            assert!(text.contains(old), "{old:?} is not in the scene");
            text.replace(old, new)
        })
}
