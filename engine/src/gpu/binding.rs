//! What each binding of a GPU twin's shader holds, declared once per twin
//! (`BINDINGS: &[Binding]`, binding i at index i). The shader's header of bindings is
//! generated from it (`#bindings`, see `shader.rs`), and the buffers of a dispatch are
//! bound by it (`Kernel`), so the two cannot disagree; a naga test checks that every
//! column a twin binds is one its system declares, written only if it declares it
//! written.

use crate::field::Field;

/// How a shader may use a storage buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Read,
    ReadWrite,
}

impl Access {
    fn wgsl(self) -> &'static str {
        match self {
            Access::Read => "read",
            Access::ReadWrite => "read_write",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// The run's `Params` (`params` in WGSL), shared by every twin.
    Params,
    /// The `Grid` uniform (`grid`), shared by every twin.
    Grid,
    /// A particle column the shader only reads, named in WGSL as `Field::as_str` names
    /// it.
    Read(Field),
    /// A particle column the shader writes (and may read).
    Write(Field),
    /// The step's `Counters` (`counters`).
    Counters,
    /// A uniform the twin owns (a per-pass value): its WGSL name and struct type.
    Uniform(&'static str, &'static str),
    /// A storage buffer the twin owns (a scratch column, a placeholder): its WGSL name,
    /// element type (the variable is a runtime-sized array of it) and access.
    Buffer(&'static str, &'static str, Access),
}

/// The WGSL element type of a column's buffer: vectors are packed `f32` triples, so a
/// vector column is an `array<f32>` of 3n, as a scalar one is of n.
fn element(f: Field) -> &'static str {
    match f {
        Field::Kind | Field::Id | Field::CellKey | Field::Order | Field::CellBegin => "u32",
        _ => "f32",
    }
}

impl Binding {
    /// The name of the shader variable bound here.
    pub fn name(self) -> &'static str {
        match self {
            Binding::Params => "params",
            Binding::Grid => "grid",
            Binding::Read(f) | Binding::Write(f) => f.as_str(),
            Binding::Counters => "counters",
            Binding::Uniform(name, _) | Binding::Buffer(name, _, _) => name,
        }
    }

    /// The column bound here, if a column is.
    pub fn field(self) -> Option<Field> {
        match self {
            Binding::Read(f) | Binding::Write(f) => Some(f),
            _ => None,
        }
    }

    /// The WGSL declaration of the variable bound at `index` of group 0.
    pub fn declaration(self, index: usize) -> String {
        let (space, ty) = match self {
            Binding::Params => ("uniform".to_owned(), "Params".to_owned()),
            Binding::Grid => ("uniform".to_owned(), "Grid".to_owned()),
            Binding::Read(f) => ("storage, read".to_owned(), format!("array<{}>", element(f))),
            Binding::Write(f) => (
                "storage, read_write".to_owned(),
                format!("array<{}>", element(f)),
            ),
            Binding::Counters => ("storage, read_write".to_owned(), "Counters".to_owned()),
            Binding::Uniform(_, ty) => ("uniform".to_owned(), ty.to_owned()),
            Binding::Buffer(_, ty, access) => (
                format!("storage, {}", access.wgsl()),
                format!("array<{ty}>"),
            ),
        };
        format!(
            "@group(0) @binding({index}) var<{space}> {}: {ty};",
            self.name()
        )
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

/// The header of a shader that binds `bindings`: one declaration a line, binding i at
/// index i, then the accessors of the vector columns (`pos_of(i)`, and `set_pos(i, v)`
/// where it is written), so that no shader writes out the packing of a vector.
pub fn header(bindings: &[Binding]) -> String {
    let mut out: String = bindings
        .iter()
        .enumerate()
        .map(|(i, b)| b.declaration(i) + "\n")
        .collect();
    for b in bindings {
        let Some(f) = b.field().filter(|f| f.words() == 3) else {
            continue;
        };
        let name = f.as_str();
        out += &format!(
            "fn {name}_of(i: u32) -> vec3<f32> {{\n    \
             return vec3<f32>({name}[3u * i], {name}[3u * i + 1u], {name}[3u * i + 2u]);\n}}\n"
        );
        if matches!(b, Binding::Write(_)) {
            out += &format!(
                "fn set_{name}(i: u32, v: vec3<f32>) {{\n    {name}[3u * i] = v.x;\n    \
                 {name}[3u * i + 1u] = v.y;\n    {name}[3u * i + 2u] = v.z;\n}}\n"
            );
        }
    }
    out
}

/// A twin's `BINDINGS` as a table, binding i the i-th entry: `Params`, `Grid`,
/// `Counters`, `read(Field)`, `write(Field)`, `uniform("name", "Struct")` and
/// `buffer("name", "type", Access)`. A declaration reads as a list of what the shader
/// sees, a few to a line, rather than a screen of enum paths.
#[macro_export]
macro_rules! bindings {
    (@one Params) => { $crate::gpu::Binding::Params };
    (@one Grid) => { $crate::gpu::Binding::Grid };
    (@one Counters) => { $crate::gpu::Binding::Counters };
    (@one read($f:ident)) => { $crate::gpu::Binding::Read($crate::Field::$f) };
    (@one write($f:ident)) => { $crate::gpu::Binding::Write($crate::Field::$f) };
    (@one uniform($name:literal, $ty:literal)) => { $crate::gpu::Binding::Uniform($name, $ty) };
    (@one buffer($name:literal, $ty:literal, $access:ident)) => {
        $crate::gpu::Binding::Buffer($name, $ty, $crate::gpu::Access::$access)
    };
    ($($kind:ident $(($($arg:tt)*))?),* $(,)?) => {
        &[$($crate::bindings!(@one $kind $(($($arg)*))?)),*]
    };
}
