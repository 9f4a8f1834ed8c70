//! The step's 64-bit pair counter on the GPU: `count_pairs` (`common/counters.wgsl`)
//! carries the low word's wraps into the high one, with the adds racing.

use sluice_engine::gpu::{SHADERS, StepCounters, download, storage};

use crate::common::gpu;

fn shader_text(name: &str) -> &'static str {
    SHADERS.iter().find(|(n, _)| *n == name).unwrap().1
}

/// 256 invocations in 4 workgroups each add `2^24 + id` to a counter that starts at
/// `start`, the way `interact` and `confine` add their workgroups' pairs.
fn count_on_gpu(start: u64) -> Option<StepCounters> {
    let g = gpu("the 64-bit pair counter")?;
    let code = format!(
        "{}\n@group(0) @binding(0) var<storage, read_write> counters: Counters;\n{}\n\
         @compute @workgroup_size(64)\n\
         fn main(@builtin(global_invocation_id) id: vec3<u32>) {{\n\
             count_pairs(0x1000000u + id.x);\n\
         }}\n",
        shader_text("common/params.wgsl"),
        shader_text("common/counters.wgsl"),
    );
    let module = g.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("count_pairs test"),
        source: wgpu::ShaderSource::Wgsl(code.into()),
    });
    let pipeline = g
        .device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("count_pairs test"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
    let initial = StepCounters {
        pairs_lo: start as u32,
        pairs_hi: (start >> 32) as u32,
        ..Default::default()
    };
    let counters = storage(&g, "counters", &[initial]);
    let group = g.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: counters.as_entire_binding(),
        }],
    });
    g.encode(|e| {
        let mut pass = e.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(4, 1, 1);
    });
    g.submit("count_pairs test");
    Some(download::<StepCounters>(&g, &counters, 1)[0])
}

#[test]
fn pair_counts_past_u32_carry_into_the_high_word() {
    let added: u64 = (0..256u64).map(|i| (1 << 24) + i).sum();
    assert!(added > u32::MAX as u64);
    for start in [0, u32::MAX as u64 - 1000, 5 << 32] {
        let Some(c) = count_on_gpu(start) else {
            return;
        };
        assert_eq!(c.pairs(), start + added, "from {start}: {c:?}");
    }
}
