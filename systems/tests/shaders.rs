//! The WGSL, checked without a GPU: every shader parses and validates, `shaders/` holds
//! exactly the embedded files, and the parameter structs match their Rust twins.

use std::collections::BTreeSet;
use std::mem::{offset_of, size_of};
use std::path::Path;

use sluice_engine::gpu::{Binding, SHADERS, StepCounters, source};
use sluice_engine::scene;
use sluice_engine::{GridUniform, Params, SystemInfo};

fn module(name: &str) -> naga::Module {
    let code = source(name).unwrap();
    naga::front::wgsl::parse_str(&code)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&code)))
}

/// Every system's shader, with its includes expanded; the shared files under `common/`
/// may use the bindings of the shaders that include them, so they are checked through
/// those, and each must be included by one.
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
        let m = module(name);
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&m)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    }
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
        pressures: [(name: \"P\", at: [1.0, 0.05], normal: [-1.0, 0.0])]),
    run: (end_time: 0.1))";

/// The full pipeline with each integrator: between them, every system.
fn full_pipelines() -> Vec<sluice_engine::Pipeline> {
    let path = Path::new("full.ron");
    let symplectic = FULL.replacen("(boundary:", "(integrator: Symplectic, boundary:", 1);
    [FULL.to_owned(), symplectic]
        .iter()
        .map(|text| {
            let setup = scene::build(&scene::parse(path, text).unwrap(), path).unwrap();
            sluice_systems::assemble(&setup)
        })
        .collect()
}

/// Every system of the full pipeline has a GPU twin and a shader named after it, and
/// every shader outside `common/` is some system's: removing either fails here.
#[test]
fn every_system_has_a_gpu_twin_and_its_own_shader() {
    let pipelines = full_pipelines();
    let names: BTreeSet<String> = pipelines
        .iter()
        .flat_map(|p| p.stages())
        .map(|s| {
            let name = s.system.info().name;
            assert!(s.system.has_gpu(), "`{name}` has no GPU twin");
            format!("{name}.wgsl")
        })
        .collect();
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

#[test]
fn params_struct_matches_its_wgsl_twin() {
    let m = module("common/params.wgsl");
    let (members, size) = layout(&m, "Params");
    let rust = [
        ("gravity", offset_of!(Params, gravity)),
        ("domain_min", offset_of!(Params, domain_min)),
        ("domain_max", offset_of!(Params, domain_max)),
        ("h", offset_of!(Params, h)),
        ("mass", offset_of!(Params, mass)),
        ("rho0", offset_of!(Params, rho0)),
        ("inv_rho0", offset_of!(Params, inv_rho0)),
        ("tait_b", offset_of!(Params, tait_b)),
        ("c0", offset_of!(Params, c0)),
        ("alpha", offset_of!(Params, alpha)),
        ("eta2", offset_of!(Params, eta2)),
        ("kernel_w", offset_of!(Params, kernel_w)),
        ("kernel_f", offset_of!(Params, kernel_f)),
        ("cfl", offset_of!(Params, cfl)),
        ("xsph_eps", offset_of!(Params, xsph_eps)),
        ("rho_min", offset_of!(Params, rho_min)),
        ("rho_max", offset_of!(Params, rho_max)),
        ("dt_min", offset_of!(Params, dt_min)),
        ("dp", offset_of!(Params, dp)),
        ("dim", offset_of!(Params, dim)),
        ("ddt_coef", offset_of!(Params, ddt_coef)),
        ("ddt_hydro", offset_of!(Params, ddt_hydro)),
        ("_pad2", offset_of!(Params, _pad2)),
    ];
    let rust: Vec<(String, u32)> = rust
        .iter()
        .map(|(n, o)| (n.to_string(), *o as u32))
        .collect();
    assert_eq!(members, rust);
    assert_eq!(size as usize, size_of::<Params>());

    let (members, size) = layout(&m, "Grid");
    let rust = [
        ("origin", offset_of!(GridUniform, origin)),
        ("dims", offset_of!(GridUniform, dims)),
        ("inv_cell", offset_of!(GridUniform, inv_cell)),
        ("ncells", offset_of!(GridUniform, ncells)),
        ("count", offset_of!(GridUniform, count)),
        ("reach", offset_of!(GridUniform, reach)),
    ];
    let rust: Vec<(String, u32)> = rust
        .iter()
        .map(|(n, o)| (n.to_string(), *o as u32))
        .collect();
    assert_eq!(members, rust);
    assert_eq!(size as usize, size_of::<GridUniform>());

    let (members, size) = layout(&m, "Counters");
    let rust = [
        ("pairs", offset_of!(StepCounters, pairs)),
        ("excluded", offset_of!(StepCounters, excluded)),
        ("bad_boundary", offset_of!(StepCounters, bad_boundary)),
        ("_pad", offset_of!(StepCounters, _pad)),
    ];
    let rust: Vec<(String, u32)> = rust
        .iter()
        .map(|(n, o)| (n.to_string(), *o as u32))
        .collect();
    assert_eq!(members, rust);
    assert_eq!(size as usize, size_of::<StepCounters>());
}

/// Every GPU twin's declared bindings, by its system's name.
fn twins() -> Vec<(&'static str, &'static [Binding])> {
    use sluice_systems::*;
    vec![
        ("bin", bin::BINDINGS),
        ("sort", sort::BINDINGS),
        ("reorder", reorder::BINDINGS),
        ("tabulate", tabulate::BINDINGS),
        ("filter", filter::BINDINGS),
        ("probe", probe::BINDINGS),
        ("interact", interact::BINDINGS),
        ("confine", confine::BINDINGS),
        ("mirror", mirror::BINDINGS),
        ("reduce", reduce::BINDINGS),
        ("integrate", integrate::BINDINGS),
        ("predict", predict::BINDINGS),
        ("correct", correct::BINDINGS),
        ("exclude", exclude::BINDINGS),
    ]
}

/// Whether binding i of `shader` is the variable `bindings[i]` names (every binding of
/// the shader declared, none declared that the shader lacks), and every column bound is
/// one the system reads or writes.
fn check_bindings(shader: &str, bindings: &[Binding], info: &SystemInfo) -> Result<(), String> {
    let m = module(shader);
    let mut seen = BTreeSet::new();
    for (_, var) in m.global_variables.iter() {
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
        if let Binding::Column(f) = b
            && !info.reads.contains(f)
            && !info.writes.contains(f)
        {
            return Err(format!(
                "{shader}: binds `{f}`, which `{}` does not declare",
                info.name
            ));
        }
    }
    Ok(())
}

/// Each twin's `BINDINGS` is what its shader binds, and binds only declared columns.
#[test]
fn every_shader_binds_what_its_twin_declares() {
    let twins = twins();
    for stage in full_pipelines().iter().flat_map(|p| p.stages()) {
        let info = stage.system.info();
        let (_, bindings) = twins
            .iter()
            .find(|(n, _)| *n == info.name)
            .unwrap_or_else(|| panic!("`{}` has no BINDINGS listed here", info.name));
        check_bindings(&format!("{}.wgsl", info.name), bindings, info).unwrap();
    }
}

/// The check catches a twin whose declaration disagrees with its shader: two columns
/// swapped, one missing, or a column the system does not declare.
#[test]
fn a_wrong_binding_declaration_is_caught() {
    use sluice_engine::Field;
    use sluice_engine::System;
    let bin = sluice_systems::bin::Bin::default();
    let info = bin.info();
    let swapped = [
        Binding::Grid,
        Binding::Column(Field::Kind),
        Binding::Column(Field::Position),
        Binding::Column(Field::CellKey),
    ];
    let err = check_bindings("bin.wgsl", &swapped, info).unwrap_err();
    assert!(err.contains("binding 1") && err.contains("`pos`"), "{err}");
    let short = &sluice_systems::bin::BINDINGS[..3];
    let err = check_bindings("bin.wgsl", short, info).unwrap_err();
    assert!(err.contains("binding 3"), "{err}");
    let undeclared = sluice_engine::declare!("bin", Nl)
        .reads(&[Field::Position])
        .writes(&[Field::CellKey]);
    let err = check_bindings("bin.wgsl", sluice_systems::bin::BINDINGS, &undeclared).unwrap_err();
    assert!(err.contains("`kind`"), "{err}");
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
