//! One host struct per kernel of `shaders/`: its shader module, explicit bind-group layout,
//! pipeline, bind-group construction and dispatch. Nothing here obtains a device or owns data.

use crate::layout::{GpuBin, GpuDescriptor, GpuNode, GpuParams, GpuQuery, GpuSample, GpuSecond};

/// `shaders/gls_common.wgsl`: the declarations both kernels share (WGSL has no include), put
/// before each kernel's own file.
pub const COMMON_WGSL: &str = include_str!("../../../shaders/gls_common.wgsl");
/// The WGSL source of the moments kernel: `gls_common.wgsl` then `shaders/gls_moments.wgsl`.
pub const MOMENTS_WGSL: &str = concat!(
    include_str!("../../../shaders/gls_common.wgsl"),
    include_str!("../../../shaders/gls_moments.wgsl")
);
/// The WGSL source of the fit kernel: `gls_common.wgsl` then `shaders/gls_fit.wgsl`.
pub const FIT_WGSL: &str = concat!(
    include_str!("../../../shaders/gls_common.wgsl"),
    include_str!("../../../shaders/gls_fit.wgsl")
);

/// Every kernel: (its file in shaders/, the whole source given to the device, entry point).
pub const KERNELS: [(&str, &str, &str); 2] =
    [("gls_moments.wgsl", MOMENTS_WGSL, "moments"), ("gls_fit.wgsl", FIT_WGSL, "fit")];

/// Preferred workgroup size (the shaders' default of the `WG` override).
pub const PREFERRED_WORKGROUP: u32 = 64;

/// The workgroup size for these limits: 64, or less where the device allows less.
pub fn workgroup_size(limits: &wgpu::Limits) -> u32 {
    PREFERRED_WORKGROUP
        .min(limits.max_compute_invocations_per_workgroup)
        .min(limits.max_compute_workgroup_size_x)
        .max(1)
}

/// The workgroup grid covering `invocations` at `wg` per group: along x, then y when x would
/// pass the per-dimension limit.
pub fn grid(invocations: u64, wg: u32, max_per_dim: u32) -> (u32, u32) {
    let groups = invocations.div_ceil(wg as u64).max(1);
    if groups <= max_per_dim as u64 {
        (groups as u32, 1)
    } else {
        let y = groups.div_ceil(max_per_dim as u64);
        (groups.div_ceil(y) as u32, y as u32)
    }
}

fn uniform_entry(binding: u32, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size as u64),
        },
        count: None,
    }
}

fn storage_entry(binding: u32, read_only: bool, element: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(element as u64),
        },
        count: None,
    }
}

fn pipeline(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    entry: &str,
    layout: &wgpu::BindGroupLayout,
    wg: u32,
) -> wgpu::ComputePipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    let constants = [("WG", wg as f64)];
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants: &constants,
            zero_initialize_workgroup_memory: false,
        },
        cache: None,
    })
}

fn entire(buffer: &wgpu::Buffer) -> wgpu::BindingResource<'_> {
    buffer.as_entire_binding()
}

fn dispatch(
    pass: &mut wgpu::ComputePass<'_>,
    pipeline: &wgpu::ComputePipeline,
    bind_group: &wgpu::BindGroup,
    invocations: u64,
    wg: u32,
    max_per_dim: u32,
) {
    let (x, y) = grid(invocations, wg, max_per_dim);
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    pass.dispatch_workgroups(x, y, 1);
}

/// `gls_moments.wgsl`: per-(query, scale) bin moments from a kd-tree walk.
/// Bindings: 0 params (uniform), 1 nodes, 2 samples, 3 queries (read-only storage),
/// 4 bins (read-write storage), 5 second (read-only storage).
pub struct MomentsKernel {
    pub layout: wgpu::BindGroupLayout,
    pub pipeline: wgpu::ComputePipeline,
    pub workgroup: u32,
}

impl MomentsKernel {
    pub fn new(device: &wgpu::Device, workgroup: u32) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gls_moments"),
            entries: &[
                uniform_entry(0, std::mem::size_of::<GpuParams>()),
                storage_entry(1, true, std::mem::size_of::<GpuNode>()),
                storage_entry(2, true, std::mem::size_of::<GpuSample>()),
                storage_entry(3, true, std::mem::size_of::<GpuQuery>()),
                storage_entry(4, false, std::mem::size_of::<GpuBin>()),
                storage_entry(5, true, std::mem::size_of::<GpuSecond>()),
            ],
        });
        let pipeline = pipeline(device, "gls_moments", MOMENTS_WGSL, "moments", &layout, workgroup);
        MomentsKernel { layout, pipeline, workgroup }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn bind(
        &self,
        device: &wgpu::Device,
        params: &wgpu::Buffer,
        nodes: &wgpu::Buffer,
        samples: &wgpu::Buffer,
        queries: &wgpu::Buffer,
        bins: &wgpu::Buffer,
        second: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gls_moments"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: entire(params) },
                wgpu::BindGroupEntry { binding: 1, resource: entire(nodes) },
                wgpu::BindGroupEntry { binding: 2, resource: entire(samples) },
                wgpu::BindGroupEntry { binding: 3, resource: entire(queries) },
                wgpu::BindGroupEntry { binding: 4, resource: entire(bins) },
                wgpu::BindGroupEntry { binding: 5, resource: entire(second) },
            ],
        })
    }

    /// Records the dispatch of `n_queries × n_scales` invocations.
    pub fn dispatch(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        bind_group: &wgpu::BindGroup,
        invocations: u64,
        max_per_dim: u32,
    ) {
        dispatch(pass, &self.pipeline, bind_group, invocations, self.workgroup, max_per_dim);
    }
}

/// `gls_fit.wgsl`: the descriptor and its scale derivatives from the bins.
/// Bindings: 0 params (uniform), 1 bins (read-only storage), 2 out (read-write storage).
pub struct FitKernel {
    pub layout: wgpu::BindGroupLayout,
    pub pipeline: wgpu::ComputePipeline,
    pub workgroup: u32,
}

impl FitKernel {
    pub fn new(device: &wgpu::Device, workgroup: u32) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gls_fit"),
            entries: &[
                uniform_entry(0, std::mem::size_of::<GpuParams>()),
                storage_entry(1, true, std::mem::size_of::<GpuBin>()),
                storage_entry(2, false, std::mem::size_of::<GpuDescriptor>()),
            ],
        });
        let pipeline = pipeline(device, "gls_fit", FIT_WGSL, "fit", &layout, workgroup);
        FitKernel { layout, pipeline, workgroup }
    }

    pub fn bind(
        &self,
        device: &wgpu::Device,
        params: &wgpu::Buffer,
        bins: &wgpu::Buffer,
        out: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gls_fit"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: entire(params) },
                wgpu::BindGroupEntry { binding: 1, resource: entire(bins) },
                wgpu::BindGroupEntry { binding: 2, resource: entire(out) },
            ],
        })
    }

    pub fn dispatch(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        bind_group: &wgpu::BindGroup,
        invocations: u64,
        max_per_dim: u32,
    ) {
        dispatch(pass, &self.pipeline, bind_group, invocations, self.workgroup, max_per_dim);
    }
}
