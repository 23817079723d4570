//! gls-gpu: the multi-scale GLS evaluation of `gls_core` on the GPU, through wgpu and the WGSL
//! kernels of `shaders/` (natively on Vulkan, Mesa's lavapipe where there is no GPU; in the
//! browser on WebGPU, through `gls-wasm`).
//!
//! Modules:
//! - [`device`]: obtaining a device ([`Gpu`]); nothing else here does.
//! - [`layout`]: the `#[repr(C)]` Pod buffer structs, byte for byte the WGSL structs.
//! - [`kernels`]: one host struct per kernel (`gls_moments.wgsl`, `gls_fit.wgsl`): shader module,
//!   explicit bind-group layout, pipeline, dispatch.
//! - [`evaluator`]: a pyramid uploaded as flat buffers and the chunked two-kernel evaluation.
//!
//! The GPU computes in f32 in the local frame of each query; its CPU twin is
//! `gls_core::lod::Pyramid::evaluate_points` (f64) with the same plan, and
//! `tests/gpu_vs_cpu.rs` holds the two together with the tolerance table stated there.
pub mod device;
pub mod evaluator;
pub mod kernels;
pub mod layout;

pub use device::{Gpu, GpuError};
pub use evaluator::{Evaluator, GpuCloud};

use gls_core::fit::Descriptor;
use gls_core::lod::Pyramid;
use gls_core::math::Real;
use gls_core::point_set::PointSet;

/// Leaf size of the exact mode's kd-tree (fewer loop iterations per walk than the CPU's 8).
pub const EXACT_LEAF_SIZE: usize = 32;

/// Exact evaluation, or level of detail with the given fraction (cell ≤ fraction · t): the one
/// mode type of gls-core's evaluators.
pub use gls_core::evaluator::Mode;

/// A point set ready on the device for one mode: its pyramid (CPU side, for the plan) and its
/// buffers. Build once, evaluate many scale sets.
pub struct Prepared<const D: usize> {
    pub pyramid: Pyramid<D>,
    pub cloud: GpuCloud,
    pub mode: Mode,
}

impl<const D: usize> Prepared<D> {
    pub fn new(gpu: &Gpu, set: &PointSet<D>, mode: Mode) -> Result<Self, GpuError> {
        let pyramid = Pyramid::for_mode(set, mode, EXACT_LEAF_SIZE);
        let cloud = GpuCloud::upload(gpu, &pyramid)?;
        Ok(Prepared { pyramid, cloud, mode })
    }

    /// The plan of `scales` for this mode (an exact pyramid has level 0 only: its plan is
    /// [`Pyramid::exact_plan`]).
    pub fn plan(&self, scales: &[Real]) -> Vec<gls_core::lod::ScalePlan> {
        self.pyramid.plan(scales)
    }

    /// Descriptors of the cloud points `points` at every scale, point-major.
    pub async fn evaluate(
        &self,
        gpu: &Gpu,
        evaluator: &Evaluator,
        set: &PointSet<D>,
        points: &[usize],
        scales: &[Real],
    ) -> Result<Vec<Descriptor<D>>, GpuError> {
        let plan = self.plan(scales);
        evaluator.evaluate_points(gpu, &self.cloud, &set.positions, points, scales, &plan).await
    }

    /// [`Prepared::evaluate`], blocking (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn evaluate_blocking(
        &self,
        gpu: &Gpu,
        evaluator: &Evaluator,
        set: &PointSet<D>,
        points: &[usize],
        scales: &[Real],
    ) -> Result<Vec<Descriptor<D>>, GpuError> {
        pollster::block_on(self.evaluate(gpu, evaluator, set, points, scales))
    }
}
