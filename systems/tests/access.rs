//! A system's declaration is its access: the view hands it what it declares and nothing
//! else. These tests plant systems whose code and declaration disagree and show that a
//! run names them, and audit every shipped system over real steps: each field it
//! declares, it uses as declared (a write it never makes would move columns between the
//! host and the GPU for nothing).

use std::path::Path;

use sluice_engine::{
    Field, Pipeline, SimState, StepError, System, SystemInfo, View, declare, scene,
};

/// A system with a declaration and a CPU twin given apart, so that they can disagree.
struct Planted {
    info: SystemInfo,
    run: fn(&mut View),
}

impl System for Planted {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        (self.run)(v);
        Ok(())
    }
}

/// Declares that it reads positions, then reads velocities too.
fn reads_undeclared() -> Planted {
    Planted {
        info: declare!("planted", Su, reads[Position]),
        run: |v| {
            let moving = v.vel.get().iter().filter(|u| u.length() > 0.0).count();
            assert!(moving <= v.pos.get().len());
        },
    }
}

/// Declares that it reads densities, then writes them.
fn writes_read_only() -> Planted {
    Planted {
        info: declare!("planted", Su, reads[Density]),
        run: |v| v.rho.get_mut().iter_mut().for_each(|r| *r *= 1.0),
    }
}

/// Keeps the first half of the particles, through the live count.
fn keeps_half(info: SystemInfo) -> Planted {
    Planted {
        info,
        run: |v| *v.live.get_mut() = v.len / 2,
    }
}

const DAM: &str = "Scene(name: \"access\", dimension: 2,
    domain: (min: [-0.05, -0.05], max: [1.65, 1.2]), resolution: Dp(0.02),
    bodies: [Tank(min: [0.0, 0.0], max: [1.6, 0.7]), Fluid(min: [0.0, 0.0], max: [0.4, 0.3])],
    PHYSICS run: (end_time: 1.0))";

fn state(text: &str) -> (SimState, Pipeline) {
    let path = Path::new("access.ron");
    let setup = scene::build(&scene::parse(path, text).expect("parses"), path).expect("builds");
    let pipeline = sluice_systems::assemble(&setup);
    pipeline.check_order().expect("ordered");
    (setup.state, pipeline)
}

/// The message `run` panics with.
fn panic_message(run: impl FnOnce()) -> String {
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(run));
    let payload = caught.expect_err("the planted system panics");
    payload
        .downcast_ref::<String>()
        .cloned()
        .unwrap_or_default()
}

/// A read outside the declaration, and a write to a field declared read, are caught and
/// named at the first step of a pipeline with the planted system at its end.
#[test]
fn an_access_outside_the_declaration_is_caught_and_named() {
    for (planted, says) in [
        (
            reads_undeclared(),
            "system `planted` reads `vel`, which it does not declare",
        ),
        (
            writes_read_only(),
            "system `planted` writes `rho`, which it does not declare",
        ),
    ] {
        let (mut s, mut pipeline) = state(&DAM.replace("PHYSICS", ""));
        pipeline.push(planted, sluice_engine::Backend::Cpu);
        let message = panic_message(|| drop(pipeline.run(&mut s)));
        assert!(message.contains(says), "{message}");
    }
}

/// A system drops particles by declaring the live count, not by shortening columns:
/// the executor shortens every column to it, and a system that sets it undeclared is
/// named.
#[test]
fn a_declared_live_count_shortens_every_column() {
    let (mut s, _) = state(&DAM.replace("PHYSICS", ""));
    let n = s.particles.len();
    let mut keeps = keeps_half(declare!("planted", Su, writes[Live]));
    sluice_engine::run_alone(&mut keeps, &mut s).expect("runs");
    let p = &s.particles;
    assert_eq!(p.len(), n / 2);
    let lengths = [
        p.vel.len(),
        p.rho.len(),
        p.press.len(),
        p.kind.len(),
        p.id.len(),
    ];
    assert!(lengths.iter().all(|&l| l == n / 2), "{lengths:?}");
    let mut pipeline = Pipeline::default();
    pipeline.push(
        keeps_half(declare!("planted", Su)),
        sluice_engine::Backend::Cpu,
    );
    let message = panic_message(|| drop(pipeline.run(&mut s)));
    assert!(
        message.contains("system `planted` writes `live`, which it does not declare"),
        "{message}"
    );
}

/// Fields a system reads only to name the particle at fault when a step fails: declared,
/// so that they are current on the host then, but untouched by a step that succeeds.
const DIAGNOSIS: &[(&str, Field)] = &[
    ("reduce", Field::Density),
    ("reduce", Field::Id),
    ("reduce", Field::Kind),
];

/// Every system of a pipeline, over `steps` steps, used every field it declares: read
/// what it declares read, wrote what it declares written.
fn audit(text: &str, steps: usize) -> Vec<&'static str> {
    let (mut s, mut pipeline) = state(text);
    for _ in 0..steps {
        pipeline.run(&mut s).expect("a step");
        s.advance();
    }
    let mut audited = Vec::new();
    let mut unused = Vec::new();
    for stage in pipeline.stages() {
        let info = stage.system.info();
        let used = |f: Field| {
            stage
                .uses()
                .iter()
                .find(|(g, _)| *g == f)
                .map(|(_, u)| *u)
                .unwrap_or_else(|| panic!("`{}` never ran in {steps} steps", info.name))
        };
        for &f in &info.writes {
            if !used(f).written {
                unused.push(format!("`{}` never writes `{f}`", info.name));
            }
        }
        for &f in info.reads.iter().filter(|f| !info.writes.contains(f)) {
            if !used(f).read && !DIAGNOSIS.contains(&(info.name, f)) {
                unused.push(format!("`{}` never reads `{f}`", info.name));
            }
        }
        audited.push(info.name);
    }
    assert!(unused.is_empty(), "declared but unused: {unused:?}");
    audited
}

#[test]
fn every_system_uses_exactly_what_it_declares() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let gauged = std::fs::read_to_string(scenes.join("spheric_test2_2d.ron"))
        .expect("the 2D slice")
        .replace("Dp(0.01)", "Dp(0.04)");
    let all = audit(&gauged, 40);
    for name in [
        "bin",
        "sort",
        "reorder",
        "tabulate",
        "probe",
        "filter",
        "interact",
        "confine",
        "reduce",
        "integrate",
        "exclude",
    ] {
        assert!(all.contains(&name), "{name} not in {all:?}");
    }
    // Without XSPH and the filter, interact and integrate declare less.
    let plain = DAM.replace("PHYSICS", "physics: (xsph: None, shepard_every: None),");
    audit(&plain, 5);
}

/// The span each system opens carries its declared name: the profile's rows are the
/// systems' names.
#[test]
fn every_span_is_named_after_its_system() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let gauged =
        std::fs::read_to_string(scenes.join("spheric_test2_2d.ron")).expect("the 2D slice");
    let (_, pipeline) = state(&gauged.replace("Dp(0.01)", "Dp(0.05)"));
    // The process-wide subscriber, not a scoped one: a scoped one leaves the other
    // tests' threads without a subscriber, and a span callsite they reach first can be
    // cached as disabled, which gives a span without metadata here now and then.
    tracing::subscriber::set_global_default(tracing_subscriber::registry())
        .expect("no other test of this binary sets a subscriber");
    for stage in pipeline.stages() {
        let info = stage.system.info();
        let span = stage.system.span();
        let name = span.metadata().map(|m| m.name());
        assert_eq!(name, Some(info.name), "{}", info.name);
    }
}
