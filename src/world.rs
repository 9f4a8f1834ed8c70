//! The MPI world a process was started in, read from the launcher's environment: Open
//! MPI's `mpirun` sets `OMPI_COMM_WORLD_SIZE`, MPICH's Hydra and Slurm's PMI set
//! `PMI_SIZE`.
//!
//! Built with the `mpi` feature, a process that is one of several ranks joins the MPI
//! world and runs its part of the domain. Built without it, it refuses to start: each
//! copy would run the whole scene into the same output folder.

use std::sync::Arc;

use sluice_engine::comm::Comm;

use crate::CliError;

/// The world size and the variable that gave it, where a launcher set one.
fn world_size(var: impl Fn(&str) -> Option<String>) -> Option<(usize, &'static str)> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"]
        .into_iter()
        .find_map(|name| Some((var(name)?.trim().parse().ok()?, name)))
}

/// The transport to the other ranks where this process is one of several; `None` for
/// a process on its own.
pub fn join() -> Result<Option<Arc<dyn Comm>>, CliError> {
    match world_size(|name| std::env::var(name).ok()) {
        Some((n, name)) if n > 1 => several(n, name),
        _ => Ok(None),
    }
}

#[cfg(feature = "mpi")]
fn several(_n: usize, _name: &str) -> Result<Option<Arc<dyn Comm>>, CliError> {
    Ok(Some(Arc::new(crate::mpi_world::Mpi::init()?)))
}

#[cfg(not(feature = "mpi"))]
fn several(n: usize, name: &str) -> Result<Option<Arc<dyn Comm>>, CliError> {
    Err(CliError::Usage(format!(
        "started as one of {n} MPI ranks ({name}={n}), but this sluice was built without \
         the `mpi` feature and runs one process: the {n} copies would each run the whole \
         scene into one output folder. Build it with `cargo build --release --features \
         mpi`, or run it without mpirun (or with -np 1); `sluice plan SCENE --ranks {n}` \
         shows how a distributed run cuts the domain"
    )))
}

#[cfg(test)]
mod tests {
    use super::world_size;

    #[test]
    fn the_launchers_variables_give_the_world_size() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(world_size(env(&[])), None);
        assert_eq!(
            world_size(env(&[("OMPI_COMM_WORLD_SIZE", "4")])),
            Some((4, "OMPI_COMM_WORLD_SIZE"))
        );
        assert_eq!(
            world_size(env(&[("PMI_SIZE", " 2\n")])),
            Some((2, "PMI_SIZE"))
        );
        assert_eq!(world_size(env(&[("PMI_SIZE", "two")])), None);
    }
}
