use glam::Vec3;
use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Category, Field, SimState, StepError, System, SystemInfo, system_span};

/// Reorder: applies the sort's permutation to every particle column, then drops the
/// excluded particles the sort moved to the end.
#[derive(Default)]
pub struct Reorder {
    vec3: Vec<Vec3>,
    f32: Vec<f32>,
    u32: Vec<u32>,
    gpu: Option<super::ReorderGpu>,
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

impl System for Reorder {
    fn info(&self) -> &'static SystemInfo {
        &INFO
    }

    fn span(&self) -> tracing::Span {
        system_span!("reorder", INFO.category)
    }

    fn run_cpu(&mut self, s: &mut SimState) -> Result<(), StepError> {
        let p = &mut s.particles;
        let order = &s.order;
        super::permute(&mut p.pos, order, &mut self.vec3);
        super::permute(&mut p.vel, order, &mut self.vec3);
        super::permute(&mut p.vel_prev, order, &mut self.vec3);
        super::permute(&mut p.rho, order, &mut self.f32);
        super::permute(&mut p.rho_prev, order, &mut self.f32);
        super::permute(&mut p.press, order, &mut self.f32);
        super::permute(&mut p.id, order, &mut self.u32);
        super::permute(&mut p.key, order, &mut self.u32);
        let kinds = bytemuck::cast_slice_mut::<_, u32>(&mut p.kind);
        super::permute_slice(kinds, order, &mut self.u32);
        let excluded_key = 2 * s.grid.ncells();
        let live = p.key.partition_point(|&k| k < excluded_key);
        p.truncate(live);
        Ok(())
    }

    fn has_gpu(&self) -> bool {
        true
    }

    /// The excluded particles the sort moved to the end stay in the GPU's columns; the
    /// host learns how many are live from the step's readback (`GpuColumns::finish_step`)
    /// and the GPU systems read the live ranges from `cell_begin`.
    fn run_gpu(&mut self, s: &mut SimState, g: &mut GpuColumns) -> Result<(), StepError> {
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::ReorderGpu::new(&g.ctx, INFO.writes.len()));
        let n = s.particles.len();
        for (index, &field) in INFO.writes.iter().enumerate() {
            kernel.permute(
                &g.ctx,
                index,
                g.buffer(Field::Order),
                g.buffer(field),
                n,
                field.words(),
            );
        }
        Ok(())
    }
}
