//! The WGSL, checked without a GPU: every shader parses and validates with the bindings
//! its twin declares, `shaders/` holds exactly the embedded files, what a twin binds is
//! what its system declares, the parameter structs match their Rust twins, and the
//! shaders' constants the Rust ones they mirror.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use sluice_engine::gpu::{Binding, Constant, Layout, SHADERS, StepCounters, source};
use sluice_engine::scene;
use sluice_engine::{GridUniform, Params, SystemInfo};

fn module(name: &str, bindings: &[Binding]) -> naga::Module {
    let code = source(name, bindings).unwrap();
    naga::front::wgsl::parse_str(&code)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&code)))
}

fn validate(name: &str, m: &naga::Module) -> naga::valid::ModuleInfo {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(m)
    .unwrap_or_else(|e| panic!("{name}: {e:?}"))
}

/// The declared bindings of a system's shader.
fn bindings_of(shader: &str) -> &'static [Binding] {
    twins()
        .into_iter()
        .find(|t| format!("{}.wgsl", t.name) == shader)
        .unwrap_or_else(|| panic!("{shader} is no twin's shader"))
        .bindings
}

/// Every system's shader, with its includes expanded and its twin's bindings declared,
/// so a shader that writes a column its twin binds read-only fails here; the shared
/// files under `common/` may use the bindings of the shaders that include them, so they
/// are checked through those, and each must be included by one.
#[test]
fn every_shader_parses_and_validates() {
    assert!(!SHADERS.is_empty());
    for (common, _) in SHADERS.iter().filter(|(n, _)| n.starts_with("common/")) {
        let line = format!("#include \"{common}\"");
        assert!(
            SHADERS.iter().any(|(_, text)| text.contains(&line)),
            "{common} is included by no shader"
        );
    }
    for (name, _) in SHADERS.iter().filter(|(n, _)| !n.starts_with("common/")) {
        validate(name, &module(name, bindings_of(name)));
    }
}

/// No shader writes a binding out by hand: each system's shader has one `#bindings`
/// line, which its twin's `BINDINGS` fills, and a shader that lacks it, or binds with
/// no declaration, is refused.
#[test]
fn every_binding_is_generated_from_its_declaration() {
    for (name, text) in SHADERS {
        let lines = text.lines().map(str::trim);
        let generated = lines.clone().filter(|l| *l == "#bindings").count();
        let by_hand = lines.filter(|l| l.contains("@binding(")).count();
        let expected = usize::from(!name.starts_with("common/"));
        assert_eq!(generated, expected, "{name}: `#bindings` lines");
        assert_eq!(by_hand, 0, "{name} declares a binding by hand");
    }
    let err = source("common/params.wgsl", sluice_systems::bin::BINDINGS).unwrap_err();
    assert!(err.contains("no `#bindings` line"), "{err}");
}

#[test]
fn shaders_folder_holds_exactly_the_embedded_shaders() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shaders");
    let mut on_disk = BTreeSet::new();
    for dir in [root.clone(), root.join("common")] {
        for e in std::fs::read_dir(&dir).expect("shaders/ exists") {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "wgsl") {
                let rel = p
                    .strip_prefix(&root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                on_disk.insert(rel);
            }
        }
    }
    let embedded: BTreeSet<String> = SHADERS.iter().map(|(n, _)| n.to_string()).collect();
    assert_eq!(
        on_disk, embedded,
        "shaders/ and engine/src/gpu/shader.rs disagree"
    );
}

/// A scene that needs every system: boundaries (mDBC's), density diffusion, Shepard,
/// XSPH and gauges.
const FULL: &str = "Scene(name: \"full\", dimension: 2,
    domain: (min: [-0.05, -0.05], max: [1.05, 0.8]), resolution: Dp(0.02),
    physics: (boundary: Modified, density_diffusion: Some((kind: Fourtakas, delta: 0.1))),
    bodies: [Tank(min: [0.0, 0.0], max: [1.0, 0.6]), Fluid(min: [0.0, 0.0], max: [0.3, 0.2])],
    gauges: (heights: [(name: \"H\", at: [0.5])],
        pressures: [(name: \"P\", at: [1.0, 0.05], normal: [-1.0, 0.0])],
        forces: [(name: \"tank\", body: 0)]),
    run: (end_time: 0.1))";

/// The full pipeline with each integrator, and with dynamic boundaries (whose
/// continuity, `confine`, mDBC does without): between them, every system.
fn full_pipelines() -> Vec<sluice_engine::Pipeline> {
    let path = Path::new("full.ron");
    let symplectic = FULL.replacen("(boundary:", "(integrator: Symplectic, boundary:", 1);
    let dynamic = FULL.replacen("boundary: Modified", "boundary: Dynamic", 1);
    // `deflect`, and the updates that read what it writes.
    let deflected = |text: &str| {
        text.replacen(
            "boundary: Modified",
            "no_penetration: true, boundary: Modified",
            1,
        )
    };
    let (verlet_np, symplectic_np) = (deflected(FULL), deflected(&symplectic));
    [
        FULL.to_owned(),
        symplectic,
        dynamic,
        verlet_np,
        symplectic_np,
    ]
    .iter()
    .map(|text| {
        let setup = scene::build(&scene::parse(path, text).unwrap(), path).unwrap();
        sluice_systems::assemble(&setup)
    })
    .collect()
}

/// The full pipeline as one rank of two runs it, Symplectic (for `refresh`).
fn distributed_pipeline() -> sluice_engine::Pipeline {
    use std::sync::Arc;

    use sluice_engine::comm::{Comm, Local};
    let path = Path::new("full.ron");
    let text = FULL.replacen("(boundary:", "(integrator: Symplectic, boundary:", 1);
    let mut setup = scene::build(&scene::parse(path, &text).unwrap(), path).unwrap();
    let comm = Local::world(2).swap_remove(0);
    let link = sluice_systems::link::partition(&mut setup, Arc::new(comm) as Arc<dyn Comm>);
    sluice_systems::assemble_distributed(&setup, link.unwrap())
}

/// Every system of the full pipeline, and of a distributed one, has a GPU twin and a
/// shader named after it, but the comm systems that compute nothing on the GPU
/// (`agree` and `collect` talk to the other ranks about a few numbers; `rebalance`'s
/// twin only moves the columns when it cuts again); every shader outside `common/` is
/// some system's: removing either fails here.
#[test]
fn every_system_has_a_gpu_twin_and_its_own_shader() {
    let mut pipelines = full_pipelines();
    pipelines.push(distributed_pipeline());
    let host_only = ["agree", "collect", "rebalance"];
    let names: BTreeSet<String> = pipelines
        .iter()
        .flat_map(|p| p.stages())
        .filter(|s| !host_only.contains(&s.system.info().name))
        .map(|s| {
            let name = s.system.info().name;
            assert!(s.system.has_gpu(), "`{name}` has no GPU twin");
            format!("{name}.wgsl")
        })
        .collect();
    let comm: Vec<&str> = pipelines
        .last()
        .unwrap()
        .stages()
        .iter()
        .map(|s| s.system.info().name)
        .filter(|n| host_only.contains(n))
        .collect();
    assert_eq!(comm, ["collect", "agree", "rebalance"]);
    assert!(names.len() >= 11, "the full pipeline has {names:?}");
    let shaders: BTreeSet<String> = SHADERS
        .iter()
        .map(|(n, _)| n.to_string())
        .filter(|n| !n.starts_with("common/"))
        .collect();
    assert_eq!(names, shaders, "systems and their shaders differ");
}

/// (name, offset) of every member of a WGSL struct, and its size.
fn layout(m: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(m.to_ctx()).unwrap();
    let (handle, ty) = m
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    let members = members
        .iter()
        .map(|mm| (mm.name.clone().unwrap(), mm.offset))
        .collect();
    (members, layouter[handle].size)
}

/// Whether the WGSL struct `host.wgsl` of `m` lays out as the host's: every member that
/// carries a value at the same offset (padding only in the size), and the same size.
fn check_layout(m: &naga::Module, host: &Layout) -> Result<(), String> {
    let (members, size) = layout(m, host.wgsl);
    let wgsl: Vec<(String, u32)> = members
        .into_iter()
        .filter(|(n, _)| !n.starts_with('_'))
        .collect();
    let rust: Vec<(String, u32)> = host
        .members
        .iter()
        .map(|&(n, o)| (n.to_string(), o as u32))
        .collect();
    if wgsl != rust || size as usize != host.size {
        return Err(format!(
            "{}: WGSL {wgsl:?} in {size} bytes, the host {rust:?} in {}",
            host.wgsl, host.size
        ));
    }
    Ok(())
}

#[test]
fn params_struct_matches_its_wgsl_twin() {
    let m = module("common/params.wgsl", &[]);
    for host in [
        sluice_engine::layout!(
            "Params",
            Params {
                gravity,
                domain_min,
                domain_max,
                h,
                mass,
                rho0,
                inv_rho0,
                tait_b,
                c0,
                alpha,
                eta2,
                kernel_w,
                kernel_f,
                cfl,
                xsph_eps,
                rho_min,
                rho_max,
                dt_min,
                dp,
                dim,
                ddt_coef,
                ddt_hydro
            }
        ),
        sluice_engine::layout!(
            "Grid",
            GridUniform {
                origin,
                dims,
                inv_cell,
                ncells,
                count,
                reach
            }
        ),
        sluice_engine::layout!(
            "Counters",
            StepCounters {
                pairs_lo,
                pairs_hi,
                excluded,
                bad_boundary
            }
        ),
    ] {
        check_layout(&m, &host).unwrap();
    }
}

/// Every struct a twin binds (a uniform of its own, a buffer of structs) has the layout
/// of the host struct its twin writes there.
#[test]
fn every_bound_struct_matches_its_host_layout() {
    for Twin {
        name,
        bindings,
        layouts,
        ..
    } in twins()
    {
        let shader = format!("{name}.wgsl");
        let m = module(&shader, bindings);
        for b in bindings {
            let ty = match *b {
                Binding::Uniform(_, ty) | Binding::Buffer(_, ty, _) => ty,
                _ => continue,
            };
            let is_struct = m.types.iter().any(|(_, t)| {
                t.name.as_deref() == Some(ty) && matches!(t.inner, naga::TypeInner::Struct { .. })
            });
            if !is_struct {
                continue;
            }
            let host = layouts
                .iter()
                .find(|l| l.wgsl == ty)
                .unwrap_or_else(|| panic!("{shader}: `{ty}` has no host layout in LAYOUTS"));
            check_layout(&m, host).unwrap();
        }
    }
}

/// A member out of place on the host side is caught, as is a size that differs.
#[test]
fn a_wrong_host_layout_is_caught() {
    let m = module("exchange.wgsl", sluice_systems::exchange::BINDINGS);
    let band = sluice_systems::exchange::LAYOUTS[0];
    check_layout(&m, &band).unwrap();
    let mut swapped = band.members.to_vec();
    swapped.swap(3, 4);
    let swapped = Layout {
        members: swapped.leak(),
        ..band
    };
    assert!(check_layout(&m, &swapped).is_err());
    let short = Layout {
        size: band.size - 8,
        ..band
    };
    assert!(check_layout(&m, &short).is_err());
}

/// Constants a shader keeps to itself, which no Rust code mirrors: a tile's words
/// (`TILE / 32u`) and the force gauge's workgroup.
const SHADER_OWN: &[(&str, &str)] = &[("sort", "WORDS"), ("probe", "FORCE_THREADS")];

/// A literal as naga evaluated it, or as a `Constant` declares it.
#[derive(Debug, PartialEq)]
enum Literal {
    F32(f32),
    U32(u32),
}

fn literals(m: &naga::Module, e: naga::Handle<naga::Expression>) -> Vec<Literal> {
    match &m.global_expressions[e] {
        naga::Expression::Literal(naga::Literal::F32(x)) => vec![Literal::F32(*x)],
        naga::Expression::Literal(naga::Literal::U32(x)) => vec![Literal::U32(*x)],
        naga::Expression::Compose { components, .. } => {
            components.iter().flat_map(|&c| literals(m, c)).collect()
        }
        other => panic!("a constant's value that is no literal: {other:?}"),
    }
}

fn declared(c: &Constant) -> Vec<Literal> {
    match *c {
        Constant::F32(_, values) => values.iter().map(|&x| Literal::F32(x)).collect(),
        Constant::U32(_, value) => vec![Literal::U32(value)],
    }
}

/// The names of `m`'s constants that mirror one of `mirrored`, each checked to the bit;
/// an error for one that differs, or that mirrors nothing and is not `own`.
fn check_constants(
    shader: &str,
    m: &naga::Module,
    mirrored: &[Constant],
    own: &[&str],
) -> Result<BTreeSet<&'static str>, String> {
    let mut met = BTreeSet::new();
    for (_, c) in m.constants.iter() {
        let name = c.name.as_deref().unwrap_or("?");
        if own.contains(&name) {
            continue;
        }
        let Some(rust) = mirrored.iter().find(|k| k.name() == name) else {
            return Err(format!(
                "{shader}: `{name}` mirrors no Rust constant (declare it in its twin's \
                 CONSTANTS, or as the shader's own)"
            ));
        };
        let (wgsl, host) = (literals(m, c.init), declared(rust));
        if wgsl != host {
            return Err(format!("{shader}: `{name}` is {wgsl:?}, in Rust {host:?}"));
        }
        met.insert(rust.name());
    }
    Ok(met)
}

/// Every `const` of every shader is the Rust constant it mirrors, to the bit, or one the
/// shader keeps to itself; and every constant declared as mirrored is in its shader.
#[test]
fn every_shader_constant_is_the_rust_one_it_mirrors() {
    let mut common: BTreeSet<&str> = BTreeSet::new();
    for twin in twins() {
        let shader = format!("{}.wgsl", twin.name);
        let own: Vec<&str> = SHADER_OWN
            .iter()
            .filter(|(t, _)| *t == twin.name)
            .map(|(_, n)| *n)
            .collect();
        let met = check_constants(
            &shader,
            &module(&shader, twin.bindings),
            &twin.constants,
            &own,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        for c in twin.constants {
            let is_common = sluice_engine::gpu::CONSTANTS.contains(&c);
            if is_common {
                common.extend(met.get(c.name()).copied());
            } else {
                assert!(met.contains(c.name()), "{shader} lacks `{}`", c.name());
            }
        }
    }
    for c in sluice_engine::gpu::CONSTANTS {
        assert!(common.contains(c.name()), "no shader has `{}`", c.name());
    }
}

/// A threshold changed on one side is caught, as is a constant nothing mirrors.
#[test]
fn a_constant_that_parts_from_its_rust_twin_is_caught() {
    let m = module("deflect.wgsl", sluice_systems::deflect::BINDINGS);
    let mirrored = twins()
        .into_iter()
        .find(|t| t.name == "deflect")
        .unwrap()
        .constants;
    check_constants("deflect.wgsl", &m, &mirrored, &[]).unwrap();
    let moved: Vec<Constant> = mirrored
        .iter()
        .map(|c| match *c {
            Constant::F32("REACH", _) => Constant::F32("REACH", &[1.2500001]),
            other => other,
        })
        .collect();
    let err = check_constants("deflect.wgsl", &m, &moved, &[]).unwrap_err();
    assert!(err.contains("`REACH`"), "{err}");
    let fewer: Vec<Constant> = mirrored
        .into_iter()
        .filter(|c| c.name() != "AXIS")
        .collect();
    let err = check_constants("deflect.wgsl", &m, &fewer, &[]).unwrap_err();
    assert!(err.contains("`AXIS` mirrors no Rust constant"), "{err}");
}

/// What a GPU twin declares beside its shader, by its system's name.
struct Twin {
    name: &'static str,
    bindings: &'static [Binding],
    /// The host structs it binds (pick's for the two systems that use its lists).
    layouts: Vec<Layout>,
    /// The constants its shader mirrors: its own and those of `shaders/common/`.
    constants: Vec<Constant>,
}

/// Every GPU twin.
fn twins() -> Vec<Twin> {
    use sluice_systems::*;
    let twin = |name, bindings, layouts: &[&[Layout]], constants: &[Constant]| Twin {
        name,
        bindings,
        layouts: layouts.concat(),
        constants: [constants, sluice_engine::gpu::CONSTANTS].concat(),
    };
    vec![
        twin("bin", bin::BINDINGS, &[], &[]),
        twin("sort", sort::BINDINGS, &[sort::LAYOUTS], sort::CONSTANTS),
        twin("reorder", reorder::BINDINGS, &[reorder::LAYOUTS], &[]),
        twin("tabulate", tabulate::BINDINGS, &[tabulate::LAYOUTS], &[]),
        twin("filter", filter::BINDINGS, &[], &[]),
        twin("probe", probe::BINDINGS, &[probe::LAYOUTS], &[]),
        twin("interact", interact::BINDINGS, &[interact::LAYOUTS], &[]),
        twin("confine", confine::BINDINGS, &[confine::LAYOUTS], &[]),
        twin("mirror", mirror::BINDINGS, &[], mirror::CONSTANTS),
        twin("deflect", deflect::BINDINGS, &[], deflect::CONSTANTS),
        twin("reduce", reduce::BINDINGS, &[reduce::LAYOUTS], &[]),
        twin("integrate", integrate::BINDINGS, &[integrate::LAYOUTS], &[]),
        twin("predict", predict::BINDINGS, &[], &[]),
        twin("correct", correct::BINDINGS, &[correct::LAYOUTS], &[]),
        twin("exclude", exclude::BINDINGS, &[], &[]),
        twin(
            "exchange",
            exchange::BINDINGS,
            &[exchange::LAYOUTS, pick::LAYOUTS],
            pick::CONSTANTS,
        ),
        twin(
            "migrate",
            migrate::BINDINGS,
            &[migrate::LAYOUTS, pick::LAYOUTS],
            pick::CONSTANTS,
        ),
        twin("refresh", refresh::BINDINGS, &[refresh::LAYOUTS], &[]),
    ]
}

/// The generated header is WGSL as it was written by hand: vector columns are `f32`
/// arrays (three words a particle), keys `u32`, the counters their struct, each with the
/// access its binding declares.
#[test]
fn the_generated_header_declares_each_binding_as_wgsl_would() {
    let bin = source("bin.wgsl", sluice_systems::bin::BINDINGS).unwrap();
    for line in [
        "@group(0) @binding(0) var<uniform> grid: Grid;",
        "@group(0) @binding(1) var<storage, read> pos: array<f32>;",
        "@group(0) @binding(2) var<storage, read> kind: array<u32>;",
        "@group(0) @binding(3) var<storage, read_write> key: array<u32>;",
    ] {
        assert!(bin.lines().any(|l| l == line), "bin.wgsl lacks `{line}`");
    }
    let reduce = source("reduce.wgsl", sluice_systems::reduce::BINDINGS).unwrap();
    for line in [
        "@group(0) @binding(0) var<uniform> params: Params;",
        "@group(0) @binding(6) var<storage, read_write> partials: array<vec4<f32>>;",
        "@group(0) @binding(8) var<uniform> reduction: Reduction;",
    ] {
        assert!(
            reduce.lines().any(|l| l == line),
            "reduce.wgsl lacks `{line}`"
        );
    }
    let confine = source("confine.wgsl", sluice_systems::confine::BINDINGS).unwrap();
    let counters = "@group(0) @binding(9) var<storage, read_write> counters: Counters;";
    assert!(confine.lines().any(|l| l == counters), "{counters}");
}

/// Whether binding i of `shader` is the variable `bindings[i]` names with the access it
/// declares (every binding of the shader declared, none declared that the shader lacks),
/// every column bound read is one the system reads or writes, every column bound for
/// writing one it writes, and every binding declared for writing is written by some
/// entry point (a read_write binding the shader only reads hides a read-only one).
fn check_bindings(shader: &str, bindings: &[Binding], info: &SystemInfo) -> Result<(), String> {
    let m = module(shader, bindings);
    let valid = validate(shader, &m);
    let mut seen = BTreeSet::new();
    for (handle, var) in m.global_variables.iter() {
        let Some(at) = &var.binding else { continue };
        let name = var.name.as_deref().unwrap_or("?");
        let i = at.binding as usize;
        let declared = bindings
            .get(i)
            .ok_or_else(|| format!("{shader}: binding {i} ({name}) is not declared"))?;
        if at.group != 0 || declared.name() != name {
            return Err(format!(
                "{shader}: binding {} of group {} is `{name}`, declared as `{}`",
                i,
                at.group,
                declared.name()
            ));
        }
        let writable = matches!(
            var.space,
            naga::AddressSpace::Storage { access } if access.contains(naga::StorageAccess::STORE)
        );
        let written = (0..m.entry_points.len()).any(|e| {
            let uses = valid.get_entry_point(e)[handle];
            uses.intersects(naga::valid::GlobalUse::WRITE | naga::valid::GlobalUse::ATOMIC)
        });
        if writable && !written {
            return Err(format!(
                "{shader}: `{name}` is bound read_write, and no entry point writes it"
            ));
        }
        seen.insert(i);
    }
    if seen.len() != bindings.len() {
        return Err(format!(
            "{shader}: declares {} bindings, the shader has {}",
            bindings.len(),
            seen.len()
        ));
    }
    for b in bindings {
        let undeclared = match b {
            Binding::Read(f) => !info.reads.contains(f) && !info.writes.contains(f),
            Binding::Write(f) => !info.writes.contains(f),
            _ => false,
        };
        if undeclared {
            return Err(format!(
                "{shader}: binds `{}` {}, which `{}` does not declare",
                b.name(),
                if matches!(b, Binding::Write(_)) {
                    "for writing"
                } else {
                    "for reading"
                },
                info.name
            ));
        }
    }
    Ok(())
}

/// Each twin's `BINDINGS` is what its shader binds, and binds only declared columns:
/// those of the system with every option on. An option's inputs that a scene leaves
/// off (XSPH's velocity, `deflect`'s correction) are bound to a placeholder instead,
/// which the twins' parity tests check.
#[test]
fn every_shader_binds_what_its_twin_declares() {
    let twins = twins();
    let pipelines = full_pipelines();
    let mut widest: BTreeMap<&str, &SystemInfo> = BTreeMap::new();
    for stage in pipelines.iter().flat_map(|p| p.stages()) {
        let info = stage.system.info();
        let entry = widest.entry(info.name).or_insert(info);
        if info.reads.len() + info.writes.len() > entry.reads.len() + entry.writes.len() {
            *entry = info;
        }
    }
    for info in widest.into_values() {
        let Twin { bindings, .. } = twins
            .iter()
            .find(|t| t.name == info.name)
            .unwrap_or_else(|| panic!("`{}` has no BINDINGS listed here", info.name));
        check_bindings(&format!("{}.wgsl", info.name), bindings, info).unwrap();
    }
}

/// The checks catch a twin whose declaration disagrees with its shader or its system:
/// a column missing, one the system does not declare, one bound for writing that the
/// system only reads, one bound for writing that the shader only reads, and one bound
/// read-only that the shader writes. (Two columns swapped in `BINDINGS` are harmless:
/// the header and the dispatch both follow it.)
#[test]
fn a_wrong_binding_declaration_is_caught() {
    use sluice_engine::Field;
    use sluice_engine::gpu::Access;
    let parses = |bindings: &[Binding]| {
        let code = source("bin.wgsl", bindings).unwrap();
        naga::front::wgsl::parse_str(&code)
            .map_err(|e| e.emit_to_string(&code))
            .and_then(|m| {
                naga::valid::Validator::new(
                    naga::valid::ValidationFlags::all(),
                    naga::valid::Capabilities::all(),
                )
                .validate(&m)
                .map(|_| ())
                .map_err(|e| format!("{e:?}"))
            })
    };
    let short = &sluice_systems::bin::BINDINGS[..3];
    let err = parses(short).unwrap_err();
    assert!(err.contains("key"), "{err}");
    let undeclared = sluice_engine::declare!("bin", Nl)
        .reads(&[Field::Position])
        .writes(&[Field::CellKey]);
    let err = check_bindings("bin.wgsl", sluice_systems::bin::BINDINGS, &undeclared).unwrap_err();
    assert!(err.contains("`kind` for reading"), "{err}");
    let read_only =
        sluice_engine::declare!("bin", Nl).reads(&[Field::Position, Field::Kind, Field::CellKey]);
    let err = check_bindings("bin.wgsl", sluice_systems::bin::BINDINGS, &read_only).unwrap_err();
    assert!(err.contains("`key` for writing"), "{err}");
    let kind_written = [
        Binding::Grid,
        Binding::Read(Field::Position),
        Binding::Write(Field::Kind),
        Binding::Write(Field::CellKey),
    ];
    let writes_kind = sluice_engine::declare!("bin", Nl)
        .reads(&[Field::Position])
        .writes(&[Field::Kind, Field::CellKey]);
    let err = check_bindings("bin.wgsl", &kind_written, &writes_kind).unwrap_err();
    assert!(err.contains("`kind` is bound read_write"), "{err}");
    let key_read = [
        Binding::Grid,
        Binding::Read(Field::Position),
        Binding::Read(Field::Kind),
        Binding::Buffer("key", "u32", Access::Read),
    ];
    assert!(parses(&key_read).is_err(), "the shader writes `key`");
}

/// The kernel's coefficients appear only in `common/physics.wgsl`: a shader that writes
/// the kernel, its gradient or the XSPH weight out inline names one of them.
#[test]
fn only_the_common_physics_writes_the_kernel() {
    for (name, text) in SHADERS.iter().filter(|(n, _)| *n != "common/physics.wgsl") {
        for coefficient in ["kernel_w", "kernel_f"] {
            let inline = text
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .any(|l| l.contains(&format!(".{coefficient}")));
            assert!(
                !inline,
                "{name} uses {coefficient} outside common/physics.wgsl"
            );
        }
    }
}
