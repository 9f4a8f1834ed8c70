//! What a system is: its declaration (name, category, the fields it reads and writes,
//! whether it has a GPU twin) and the trait its CPU and GPU twins implement.
//!
//! A system builds its declaration once, when it is constructed, from its own
//! configuration (XSPH on or off, mDBC's ghost offsets, the scheme's half step), so an
//! optional field is stated once, next to the condition that adds it. The executor
//! builds every view from it (`access.rs`), checks a pipeline's order with it, and keeps
//! each field's current copy (host or GPU) by it.

use std::fmt;

use crate::access::View;
use crate::error::StepError;
use crate::field::Field;
use crate::gpu::GpuColumns;

/// Profiling category (PHYSICS.md, "Profiling categories").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Category {
    /// Neighbour list.
    Nl,
    /// Particle interaction.
    Pi,
    /// System update.
    Su,
    /// What the ranks of a distributed run exchange and agree on.
    Comm,
}

impl Category {
    pub fn as_str(self) -> &'static str {
        match self {
            Category::Nl => "NL",
            Category::Pi => "PI",
            Category::Su => "SU",
            Category::Comm => "comm",
        }
    }
}

impl fmt::Display for Category {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Schedule {
    EveryStep,
    /// Steps N, 2N, 3N... (not step 0).
    Every(u32),
    /// The first step at or after each multiple of this many simulated seconds.
    Period(f64),
}

impl fmt::Display for Schedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Schedule::EveryStep => f.write_str("every step"),
            Schedule::Every(n) => write!(f, "every {n} steps"),
            Schedule::Period(t) => write!(f, "every {t} s"),
        }
    }
}

/// What a system is, independent of how it runs: built with [`declare!`] and the
/// builder methods below, held by the system.
#[derive(Clone, Debug)]
pub struct SystemInfo {
    /// One verb: the module, the shader, the span and the profile row share it.
    pub name: &'static str,
    pub category: Category,
    pub reads: Vec<Field>,
    pub writes: Vec<Field>,
    /// Whether the system has a GPU twin (`System::run_gpu`).
    pub gpu: bool,
    /// Opens the system's span. Tracing needs a span's name at compile time, so
    /// `declare!` writes it from the same literal as `name`: they cannot differ.
    span: fn() -> tracing::Span,
}

impl SystemInfo {
    /// Use [`declare!`], which builds the span from the name.
    #[doc(hidden)]
    pub fn with_span(name: &'static str, category: Category, span: fn() -> tracing::Span) -> Self {
        SystemInfo {
            name,
            category,
            reads: Vec::new(),
            writes: Vec::new(),
            gpu: false,
            span,
        }
    }

    pub fn reads(mut self, fields: &[Field]) -> Self {
        self.reads.extend_from_slice(fields);
        self
    }

    /// Reads `fields` too when `condition` holds (an option of the scene).
    pub fn reads_if(self, condition: bool, fields: &[Field]) -> Self {
        if condition { self.reads(fields) } else { self }
    }

    pub fn writes(mut self, fields: &[Field]) -> Self {
        self.writes.extend_from_slice(fields);
        self
    }

    /// Writes `fields` too when `condition` holds.
    pub fn writes_if(self, condition: bool, fields: &[Field]) -> Self {
        if condition { self.writes(fields) } else { self }
    }

    /// The system has a GPU twin: a pipeline may run it on the GPU.
    pub fn gpu(mut self) -> Self {
        self.gpu = true;
        self
    }

    /// Whether the system reads or writes `f`.
    pub fn touches(&self, f: Field) -> bool {
        self.reads.contains(&f) || self.writes.contains(&f)
    }

    /// The span the executor enters around each run of the system: named `name`, with
    /// its category (the profile's rows and its NL/PI/SU breakdown come from it).
    pub fn span(&self) -> tracing::Span {
        (self.span)()
    }
}

/// A system's declaration: `declare!("bin", Nl, reads [Position, Kind], writes
/// [CellKey], gpu)`, fields named as `Field`'s variants, the category as `Category`'s,
/// `gpu` when the system has a GPU twin. What an option adds follows as builder calls:
/// `declare!(..).reads_if(xsph, &[Field::MoveVelocity])`.
#[macro_export]
macro_rules! declare {
    ($name:literal, $category:ident
        $(, reads [$($read:ident),* $(,)?])?
        $(, writes [$($write:ident),* $(,)?])?, gpu $(,)?) => {
        $crate::declare!(
            $name, $category $(, reads [$($read),*])? $(, writes [$($write),*])?
        )
        .gpu()
    };
    ($name:literal, $category:ident
        $(, reads [$($read:ident),* $(,)?])?
        $(, writes [$($write:ident),* $(,)?])? $(,)?) => {
        $crate::SystemInfo::with_span($name, $crate::Category::$category, || {
            $crate::tracing::info_span!(
                $name,
                category = $crate::Category::$category.as_str()
            )
        })
        $(.reads(&[$($crate::Field::$read),*]))?
        $(.writes(&[$($crate::Field::$write),*]))?
    };
}

/// `info` for a system whose declaration depends on nothing but its type, inside its
/// `impl System`: `declared!("sort", Nl, reads [CellKey], writes [Order], gpu);` (as
/// `declare!`). The declaration is built on first use and shared by every instance.
/// A system that builds its own from its options holds it in a field and names it:
/// `declared!(field info);`.
#[macro_export]
macro_rules! declared {
    (field $field:ident) => {
        fn info(&self) -> &$crate::SystemInfo {
            &self.$field
        }
    };
    ($($declaration:tt)*) => {
        fn info(&self) -> &$crate::SystemInfo {
            static INFO: std::sync::LazyLock<$crate::SystemInfo> =
                std::sync::LazyLock::new(|| $crate::declare!($($declaration)*));
            &INFO
        }
    };
}

/// What a GPU twin's step left for the host once the step's counters are back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finish {
    /// Nothing more to do.
    Done,
    /// The host must look at the result (an exclusion to log, a non-finite value to
    /// diagnose): the executor brings the system's fields to the host and calls
    /// `finish_on_host`.
    OnHost,
}

pub trait System: Send {
    /// The declaration the system was built with; it does not change afterwards.
    fn info(&self) -> &SystemInfo;

    fn schedule(&self) -> Schedule {
        Schedule::EveryStep
    }

    /// The CPU twin, on the view of the state that `info()` declares.
    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError>;

    /// Runs the GPU twin on the columns `gpu` holds; the executor has made every field the
    /// system reads or writes current on the GPU. `v` holds the host-side fields the system
    /// declares (the constants, the logs). Only called when `info().gpu` is true.
    fn run_gpu(&mut self, v: &mut View, gpu: &mut GpuColumns) -> Result<(), StepError> {
        let _ = (v, gpu);
        unreachable!(
            "{} has no GPU twin; the pipeline's assembly checks",
            self.info().name
        )
    }

    /// After a step in which this system ran on the GPU, once the step's counters are
    /// back on the host (`gpu.last`): where a GPU twin hands the host what it must act
    /// on (a dt to record) without a readback of its own, or asks for one.
    fn finish_gpu(&mut self, v: &mut View, gpu: &GpuColumns) -> Result<Finish, StepError> {
        let _ = (v, gpu);
        Ok(Finish::Done)
    }

    /// Hands the host what the GPU twin still holds back for it (gauge samples kept on
    /// the GPU until a batch of them is full). The executor calls it whenever it makes
    /// the host's copies current (`Pipeline::sync`: before every output and at the end
    /// of a run), so whatever reads the state then finds it complete.
    fn flush_gpu(&mut self, v: &mut View, gpu: &GpuColumns) {
        let _ = (v, gpu);
    }

    /// After `finish_gpu` asked for it, on host copies of every field the system
    /// declares: by default the CPU twin runs again there, to log or diagnose what the
    /// GPU found.
    fn finish_on_host(&mut self, v: &mut View) -> Result<(), StepError> {
        self.run_cpu(v)
    }
}

impl dyn System + '_ {
    /// Whether the system has a GPU twin, as it declares.
    pub fn has_gpu(&self) -> bool {
        self.info().gpu
    }

    /// The span the executor enters around each run, from the declaration.
    pub fn span(&self) -> tracing::Span {
        self.info().span()
    }
}
