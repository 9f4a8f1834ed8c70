use sluice_engine::gpu::GpuColumns;
use sluice_engine::{Field, StepError, System, View};

/// Sort by cell: the permutation that orders particles by key, and by id within a key.
#[derive(Default)]
pub struct Sort {
    counts: Vec<u32>,
    gpu: Option<super::SortGpu>,
}

impl System for Sort {
    sluice_engine::declared!("sort", Nl, reads[CellKey, Id], writes[Order], gpu);

    fn run_cpu(&mut self, v: &mut View) -> Result<(), StepError> {
        super::sort(
            v.key.get(),
            v.id.get(),
            v.grid.nkeys(),
            &mut self.counts,
            v.order.get_mut(),
        );
        Ok(())
    }

    fn run_gpu(&mut self, v: &mut View, g: &mut GpuColumns) -> Result<(), StepError> {
        let n = v.len;
        let order = v.order.get_mut();
        // The executor sized the GPU's order from the host's column, which is empty
        // before the first sort and too long after exclusions; a download copies back as
        // many entries as the host column holds, so it must hold n. Its contents are
        // stale either way once the GPU writes the order.
        if order.len() != n {
            order.resize(n, 0);
            if g.buffer(Field::Order).size() < 4 * n as u64 {
                // One upload of the resized column allocates a buffer of its new size
                // (on the first step only).
                g.upload(Field::Order, bytemuck::cast_slice(order));
            }
        }
        let kernel = self.gpu.get_or_insert_with(|| super::SortGpu::new(&g.ctx));
        kernel.dispatch(
            &g.ctx,
            n,
            v.grid.nkeys(),
            g.buffer(Field::CellKey),
            g.buffer(Field::Id),
            g.buffer(Field::Order),
        );
        Ok(())
    }
}
