use glam::Vec3;
use sluice_engine::gpu::GpuColumns;
use sluice_engine::{
    ColumnMut, Field, PARTICLE_STATE, StepError, System, SystemInfo, View, declare,
};

/// Reorder: applies the sort's permutation to every particle column, then drops the
/// excluded particles the sort moved to the end.
pub struct Reorder {
    info: SystemInfo,
    /// The columns it permutes: the persistent ones, with the keys it sorted by.
    permuted: Vec<Field>,
    order: Vec<u32>,
    vec3: Vec<Vec3>,
    f32: Vec<f32>,
    u32: Vec<u32>,
    gpu: Option<super::ReorderGpu>,
}

impl Reorder {
    /// A reorder that also permutes the ghost offsets when `ghost` (mDBC; without it
    /// the state has none).
    pub fn new(ghost: bool) -> Reorder {
        let permuted: Vec<Field> = PARTICLE_STATE
            .iter()
            .copied()
            .filter(|&f| ghost || f != Field::GhostOffset)
            .chain([Field::CellKey])
            .collect();
        let info =
            declare!("reorder", Nl, reads [Order, CellKey], writes [Live], gpu).writes(&permuted);
        Reorder {
            info,
            permuted,
            order: Vec::new(),
            vec3: Vec::new(),
            f32: Vec::new(),
            u32: Vec::new(),
            gpu: None,
        }
    }
}

impl Default for Reorder {
    fn default() -> Reorder {
        Reorder::new(false)
    }
}

impl System for Reorder {
    sluice_engine::declared!(field info);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        // A copy, since the view lends one column at a time for writing.
        self.order.clone_from(v.order.get());
        let order = &self.order;
        for &f in &self.permuted {
            match v.column_mut(f).expect("reorder permutes particle columns") {
                ColumnMut::Vec3(c) => super::permute(c, order, &mut self.vec3),
                ColumnMut::F32(c) => super::permute(c, order, &mut self.f32),
                ColumnMut::U32(c) => super::permute(c, order, &mut self.u32),
                ColumnMut::Kind(c) => {
                    let kinds = bytemuck::cast_slice_mut::<_, u32>(c);
                    super::permute_slice(kinds, order, &mut self.u32);
                }
            }
        }
        // The excluded particles sort last; the executor drops them from every column.
        let excluded_key = 2 * v.grid.ncells();
        *v.live.get_mut() = v.key.get().partition_point(|&k| k < excluded_key);
        Ok(())
    }

    /// The excluded particles the sort moved to the end stay in the GPU's columns; the
    /// host learns how many are live from the step's readback (`GpuColumns::finish_step`)
    /// and the GPU systems read the live ranges from `cell_begin`.
    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let writes = &self.permuted;
        let kernel = self
            .gpu
            .get_or_insert_with(|| super::ReorderGpu::new(&g.ctx, writes.len()));
        for (index, &field) in writes.iter().enumerate() {
            kernel.permute(g, index, field, v.len);
        }
        Ok(())
    }
}
