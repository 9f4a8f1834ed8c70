use glam::Vec3;
use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, StepError, System, SystemInfo, View};

/// Reorder: applies the sort's permutation to every particle column, then drops the
/// excluded particles the sort moved to the end.
#[derive(Default)]
pub struct Reorder {
    /// Whether the state has mDBC's ghost offsets to carry along.
    ghost: bool,
    vec3: Vec<Vec3>,
    f32: Vec<f32>,
    u32: Vec<u32>,
    gpu: Option<super::ReorderGpu>,
}

impl Reorder {
    /// A reorder that also permutes the ghost offsets when `ghost` (mDBC).
    pub fn new(ghost: bool) -> Reorder {
        Reorder {
            ghost,
            ..Reorder::default()
        }
    }
}

static INFO: SystemInfo = SystemInfo {
    name: "reorder",
    category: Category::Nl,
    reads: &[Field::Order, Field::CellKey],
    writes: &[
        Field::Position,
        Field::Velocity,
        Field::VelocityPrev,
        Field::Density,
        Field::DensityPrev,
        Field::Pressure,
        Field::Kind,
        Field::Id,
        Field::CellKey,
    ],
};

/// `INFO` and the ghost offsets, which exist only with mDBC.
static WITH_GHOST: SystemInfo = SystemInfo {
    writes: &[
        Field::Position,
        Field::Velocity,
        Field::VelocityPrev,
        Field::Density,
        Field::DensityPrev,
        Field::Pressure,
        Field::Kind,
        Field::Id,
        Field::CellKey,
        Field::GhostOffset,
    ],
    ..INFO
};

impl System for Reorder {
    fn info(&self) -> &'static SystemInfo {
        if self.ghost { &WITH_GHOST } else { &INFO }
    }

    fn span(&self) -> tracing::Span {
        sluice_engine::system_span!("reorder", INFO.category)
    }

    fn has_gpu(&self) -> bool {
        true
    }

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        let order = v.order.get();
        super::permute(v.pos.get_mut(), order, &mut self.vec3);
        super::permute(v.vel.get_mut(), order, &mut self.vec3);
        super::permute(v.vel_prev.get_mut(), order, &mut self.vec3);
        super::permute(v.rho.get_mut(), order, &mut self.f32);
        super::permute(v.rho_prev.get_mut(), order, &mut self.f32);
        super::permute(v.press.get_mut(), order, &mut self.f32);
        super::permute(v.id.get_mut(), order, &mut self.u32);
        super::permute(v.key.get_mut(), order, &mut self.u32);
        let kinds = bytemuck::cast_slice_mut::<_, u32>(v.kind.get_mut());
        super::permute_slice(kinds, order, &mut self.u32);
        if self.ghost {
            super::permute(v.ghost.get_mut(), order, &mut self.vec3);
        }
        // The excluded particles sort last. The position column's length is the live
        // count: after every stage the executor shortens all the others to it
        // (`Particles::truncate`), the one place that lists the columns.
        let excluded_key = 2 * v.grid.ncells();
        let live = v.key.get().partition_point(|&k| k < excluded_key);
        v.pos.get_mut().truncate(live);
        Ok(())
    }

    /// The excluded particles the sort moved to the end stay in the GPU's columns; the
    /// host learns how many are live from the step's readback (`GpuColumns::finish_step`)
    /// and the GPU systems read the live ranges from `cell_begin`.
    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let writes = self.info().writes;
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::ReorderGpu::new(&g.ctx, writes.len()));
        for (index, &field) in writes.iter().enumerate() {
            kernel.permute(g, index, field, v.len);
        }
        Ok(())
    }
}
