//! What each binding of a GPU twin's shader holds, declared once per twin
//! (`BINDINGS: &[Binding]`, binding i at index i) and checked against the shader's
//! variable names by a naga test: a column bound in the wrong place, or one the system
//! does not declare, fails there rather than giving wrong numbers.

use super::GpuContext;
use crate::field::Field;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// The run's `Params` (`params` in WGSL), shared by every twin.
    Params,
    /// The `Grid` uniform (`grid`), shared by every twin.
    Grid,
    /// A particle column, named in WGSL as `Field::as_str` names it.
    Column(Field),
    /// The step's `Counters` (`counters`).
    Counters,
    /// A buffer the twin owns (a scratch column, a per-pass uniform), by its WGSL name.
    Own(&'static str),
}

impl Binding {
    /// The name of the shader variable bound here.
    pub fn name(self) -> &'static str {
        match self {
            Binding::Params => "params",
            Binding::Grid => "grid",
            Binding::Column(f) => f.as_str(),
            Binding::Counters => "counters",
            Binding::Own(name) => name,
        }
    }

    /// The binding number of `b` in `bindings`; a twin asks only for what it declares.
    pub fn at(bindings: &[Binding], b: Binding) -> u32 {
        bindings
            .iter()
            .position(|x| *x == b)
            .unwrap_or_else(|| panic!("{} is not among the twin's bindings", b.name()))
            as u32
    }
}

/// The fields of the columns among `bindings`, in binding order.
pub fn columns(bindings: &[Binding]) -> impl Iterator<Item = Field> + '_ {
    bindings.iter().filter_map(|b| match b {
        Binding::Column(f) => Some(*f),
        _ => None,
    })
}

/// The bind list of `bindings` (binding i holds `bindings[i]`): the shared uniforms from
/// `gpu`, the columns from `columns` (in the order `columns()` gives them), and the
/// counters and the twin's own buffers from `own`.
pub fn resolve<'a>(
    gpu: &'a GpuContext,
    bindings: &[Binding],
    columns: &[&'a wgpu::Buffer],
    own: impl Fn(Binding) -> wgpu::BufferBinding<'a>,
) -> Vec<(u32, wgpu::BufferBinding<'a>)> {
    let mut next = columns.iter();
    let list: Vec<(u32, wgpu::BufferBinding<'a>)> = bindings
        .iter()
        .zip(0..)
        .map(|(b, i)| {
            let buffer = match b {
                Binding::Params => gpu.uniforms.params().as_entire_buffer_binding(),
                Binding::Grid => gpu.uniforms.grid().as_entire_buffer_binding(),
                Binding::Column(f) => next
                    .next()
                    .unwrap_or_else(|| panic!("no buffer given for column {f}"))
                    .as_entire_buffer_binding(),
                Binding::Counters | Binding::Own(_) => own(*b),
            };
            (i, buffer)
        })
        .collect();
    assert!(next.next().is_none(), "more columns given than bound");
    list
}
