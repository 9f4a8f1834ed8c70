use glam::Vec3;
use rayon::prelude::*;
use sluice_engine::{Grid, Kind};

pub fn bin(grid: &Grid, pos: &[Vec3], kind: &[Kind], key: &mut [u32]) {
    key.par_iter_mut()
        .zip(pos.par_iter().zip(kind.par_iter()))
        .for_each(|(k, (&p, &kind))| *k = grid.key(kind, p));
}
