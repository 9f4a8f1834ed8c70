use std::sync::Arc;

use sluice_engine::scene::{BoundaryKind, Integrator, Setup};
use sluice_engine::{Backend, Pipeline, Schedule};

use crate::link::{Link, columns};
use crate::{
    agree::Agree, collect::Collect, exchange::Exchange, migrate::Migrate, rebalance::Rebalance,
    refresh::Refresh,
};

use crate::reduce::Role;
use crate::{
    bin::Bin,
    confine::Confine,
    correct::Correct,
    deflect::Deflect,
    exclude::Exclude,
    filter::Filter,
    integrate::Integrate,
    interact::{DiffusionRule, Interact, Part},
    mirror::Mirror,
    predict::Predict,
    probe::Probe,
    reduce::Reduce,
    reorder::Reorder,
    sort::Sort,
    tabulate::Tabulate,
};

/// The step, as DualSPHysics' `ComputeStep_Ver` (or, with Symplectic, `ComputeStep_Sym`)
/// writes it, one system a line. What the scene does not need is not pushed at all.
pub fn assemble(setup: &Setup) -> Pipeline {
    assemble_for(setup, None)
}

/// The same step on one rank of a distributed run, with the systems that exchange what
/// crosses its cuts: `exchange` (the halo in) first, `agree` after `reduce` (one dt
/// for every rank; `interact` leaves the halo's rates zero, so a rank's dt comes from
/// its own particles), `migrate` (the halo out, the particles that moved
/// across a cut) and `rebalance` last. The halo's densities are `refresh`ed from their
/// owners after `mirror` and `filter` rewrite them; Symplectic refreshes the halo with
/// its owners' half-step state before the second sweep, and agrees on the next step's dt after the
/// corrector's reduction. Gauges are read by the rank that owns them and `collect`ed.
pub fn assemble_distributed(setup: &Setup, link: Arc<Link>) -> Pipeline {
    assemble_for(setup, Some(link))
}

fn assemble_for(setup: &Setup, link: Option<Arc<Link>>) -> Pipeline {
    let cpu = Backend::Cpu;
    let mut p = Pipeline::default();
    let modified = setup.boundary_kind == BoundaryKind::Modified;
    let all = columns(
        modified,
        setup.xsph,
        setup.integrator == Integrator::Symplectic,
        setup.no_penetration,
    );
    if let Some(link) = &link {
        p.push(Exchange::new(link.clone(), &all), cpu);
    }
    p.push(Bin::default(), cpu);
    p.push(Sort::default(), cpu);
    p.push(Reorder::new(modified), cpu);
    p.push(Tabulate::default(), cpu);
    // On a rank with `run.overlap`, the refresh just before a sweep is split around it:
    // its messages travel while the interior interacts (`Part`), and the cut layers
    // wait for them. Without it, the refresh runs whole just before the sweep.
    let mut before_sweep = None;
    if modified && setup.boundary > 0 {
        p.push(Mirror::default(), cpu);
        if let Some(link) = &link {
            before_sweep = Some(Refresh::density(link.clone(), Schedule::EveryStep));
        }
    }
    // Split around the sweep, the mirror's refresh leaves the halo current only after
    // it; the probe reads the halo near a cut, so there it goes after the sweep, which
    // writes no column it reads.
    let mut probe = Some(Probe::from_setup(setup)).filter(|p| !p.is_empty());
    let probe_after_sweep =
        setup.overlap && before_sweep.is_some() && setup.shepard_every.is_none();
    let push_probe = |p: &mut Pipeline, probe: Option<Probe>| {
        let Some(probe) = probe else { return };
        match &link {
            Some(link) => {
                p.push(probe.on_rank(link.clone()), cpu);
                p.push(Collect::new(link.clone()), cpu);
            }
            None => p.push(probe, cpu),
        }
    };
    if !probe_after_sweep {
        if let Some(refresh) = before_sweep.take() {
            p.push(refresh, cpu);
        }
        push_probe(&mut p, probe.take());
    }
    if let Some(every) = setup.shepard_every {
        p.push(Filter::new(every), cpu);
        if let Some(link) = &link {
            before_sweep = Some(Refresh::density(link.clone(), Schedule::Every(every)));
        }
    }
    let diffusion = setup
        .density_diffusion
        .map(|d| DiffusionRule::of(d.kind, modified));
    // Deviation from DualSPHysics, which integrates the boundary's continuity between
    // mDBC corrections: under mDBC `confine` runs only where some wall particle within
    // the fluid's reach has no ghost, which `mirror` leaves dynamic
    // (`Setup::dynamic_walls`); there it gives every wall particle its rate, as
    // DualSPHysics does. That rate reaches nothing the fluid sees with Verlet (the next
    // `mirror` overwrites it) and only the half-step sweep's walls with Symplectic,
    // where in the 2D dam break at dp 0.01 it put a wall particle at 3.1 times the
    // fluid around it and its ghost node when the front hit the far wall (2.1
    // without); still water to 5 s is no worse without it (docs/validation.md).
    let confine = setup.boundary > 0 && (!modified || setup.dynamic_walls);
    // `refresh`: the one before the sweep (on a rank only), split around it with
    // `run.overlap`.
    let sweep = |p: &mut Pipeline, refresh: Option<Refresh>| {
        let interact = || Interact::new(setup.xsph).with_diffusion(diffusion);
        let confine_ = Confine::default();
        match &link {
            Some(link) => {
                let on_rank = || interact().on_rank(link.clone());
                match refresh {
                    Some(refresh) if setup.overlap => {
                        let (post, land) = refresh.split();
                        p.push(post, cpu);
                        p.push(on_rank().part(Part::Interior), cpu);
                        p.push(land, cpu);
                        p.push(on_rank().part(Part::CutLayers), cpu);
                    }
                    Some(refresh) => {
                        p.push(refresh, cpu);
                        p.push(on_rank(), cpu);
                    }
                    None => p.push(on_rank(), cpu),
                }
                if confine {
                    p.push(confine_.on_rank(link.clone()), cpu);
                }
            }
            None => {
                p.push(interact(), cpu);
                if confine {
                    p.push(confine_, cpu);
                }
            }
        }
    };
    // DualSPHysics sums its no-penetration correction in every sweep and applies the
    // corrector's: `deflect` runs once, after the sweep whose update applies it.
    let deflection = setup.no_penetration;
    let deflect = |p: &mut Pipeline| {
        if deflection {
            p.push(Deflect::default(), cpu);
        }
    };
    sweep(&mut p, before_sweep);
    push_probe(&mut p, probe);
    match setup.integrator {
        Integrator::Verlet => {
            deflect(&mut p);
            p.push(Reduce::with_clamp_limit(setup.max_clamped_steps), cpu);
            if let Some(link) = &link {
                p.push(Agree::new(link.clone()), cpu);
            }
            p.push(Integrate::new(setup.xsph).with_deflection(deflection), cpu);
        }
        // The second sweep is on the same neighbour list (no re-bin between the halves,
        // as DualSPHysics): a particle moves dt/2 |v|, a small part of a cell.
        Integrator::Symplectic => {
            let limit = setup.max_clamped_steps;
            p.push(Reduce::symplectic(Role::Predictor, limit), cpu);
            p.push(Predict::default(), cpu);
            let half_step = link.as_ref().map(|l| Refresh::half_step(l.clone()));
            sweep(&mut p, half_step);
            deflect(&mut p);
            p.push(Reduce::symplectic(Role::Corrector, limit), cpu);
            if let Some(link) = &link {
                p.push(Agree::next(link.clone()), cpu);
            }
            p.push(Correct::new(setup.xsph).with_deflection(deflection), cpu);
        }
    }
    p.push(Exclude::default(), cpu);
    if let Some(link) = link {
        p.push(Migrate::new(link.clone(), &all), cpu);
        p.push(Rebalance::new(link, &all), cpu);
    }
    p
}

/// Sets each stage's backend from a spec: a default (`cpu` or `gpu`), then
/// `system=backend` overrides, comma separated: `gpu,interact=cpu`.
pub fn apply_backends(p: &mut Pipeline, spec: &str) -> Result<(), String> {
    let parse = |s: &str| match s.trim() {
        "cpu" => Ok(Backend::Cpu),
        "gpu" => Ok(Backend::Gpu),
        other => Err(format!("`{other}` is not a backend (expected cpu or gpu)")),
    };
    let mut parts = spec.split(',');
    let default = parse(parts.next().unwrap_or("cpu"))?;
    let mut overrides = Vec::new();
    for part in parts {
        let (name, backend) = part
            .split_once('=')
            .ok_or_else(|| format!("`{part}` should be system=backend, as in interact=gpu"))?;
        let name = name.trim();
        if !p.contains(name) {
            let names: Vec<&str> = p.stages().iter().map(|s| s.system.info().name).collect();
            return Err(format!(
                "this scene's pipeline has no system `{name}` (it has {})",
                names.join(", ")
            ));
        }
        overrides.push((name.to_owned(), parse(backend)?));
    }
    let mut missing = Vec::new();
    for stage in p.stages_mut() {
        let name = stage.system.info().name;
        // The comm systems without a GPU twin are host work between ranks: the default
        // leaves them there.
        let host = stage.system.info().category == sluice_engine::Category::Comm
            && !stage.system.has_gpu();
        stage.backend = overrides
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map_or(if host { Backend::Cpu } else { default }, |(_, b)| *b);
        if stage.backend == Backend::Gpu && !stage.system.has_gpu() {
            missing.push(name);
        }
    }
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "no GPU twin for {}; run those on the CPU",
            missing.join(", ")
        ))
    }
}
