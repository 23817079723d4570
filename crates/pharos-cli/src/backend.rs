//! `--backend cpu|gpu --mode exact|lod [--lod-fraction F]`: which engine evaluates the GLS
//! descriptor. Every combination writes the same rows (same CSV/PLY): the CPU runs gls-core's
//! evaluator of the mode (`gls_core::evaluator`: exact multiscale or LOD pyramid, f64), the GPU
//! gls-gpu (f32 WGSL kernels through wgpu: Vulkan, Mesa's lavapipe without a GPU). The
//! engine that ran is named on stderr.

use crate::error::CliError;
use gls_core::evaluator::evaluator;
use gls_core::fit::Descriptor;
use gls_core::lod::DEFAULT_FRACTION;
use gls_core::point_set::PointSet;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// f64 on the CPU (multi-threaded).
    #[default]
    Cpu,
    /// f32 WGSL kernels through wgpu (fails with exit 1 if no adapter is found).
    Gpu,
}

/// The `--mode` value (clap's spelling of [`gls_core::evaluator::Mode`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Every neighbour of every scale.
    #[default]
    Exact,
    /// Level of detail: scale t fitted on the pyramid level whose cell is at most fraction · t.
    Lod,
}

/// The engine options of `pharos analyze`.
#[derive(clap::Args, Clone, Debug)]
pub struct EngineArgs {
    /// cpu (f64) or gpu (f32, WGSL through wgpu).
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
    /// exact, or lod (level of detail for coarse scales; error measured in gls-core's tests/lod.rs).
    #[arg(long, value_enum, default_value_t = Mode::Exact)]
    pub mode: Mode,
    /// With --mode lod: the largest cell size of a level as a fraction of the scale.
    #[arg(long, default_value_t = DEFAULT_FRACTION)]
    pub lod_fraction: f64,
}

impl Default for EngineArgs {
    fn default() -> Self {
        EngineArgs { backend: Backend::Cpu, mode: Mode::Exact, lod_fraction: DEFAULT_FRACTION }
    }
}

/// The descriptors of `points` at every scale, point-major, with the chosen engine.
pub fn evaluate<const D: usize>(
    set: &PointSet<D>,
    points: &[usize],
    scales: &[f64],
    engine: &EngineArgs,
) -> Result<Vec<Descriptor<D>>, CliError> {
    if !(engine.lod_fraction > 0.0 && engine.lod_fraction.is_finite()) {
        return Err(CliError::input(format!(
            "--lod-fraction must be positive (got {})",
            engine.lod_fraction
        )));
    }
    let mode = match engine.mode {
        Mode::Exact => gls_core::evaluator::Mode::Exact,
        Mode::Lod => gls_core::evaluator::Mode::Lod { fraction: engine.lod_fraction },
    };
    match engine.backend {
        Backend::Cpu => Ok(evaluator(set, mode).evaluate_points(points, scales)),
        Backend::Gpu => {
            let gpu = gls_gpu::Gpu::acquire_blocking()
                .map_err(|e| CliError::internal(format!("--backend gpu: {e}")))?;
            eprintln!("pharos: GPU backend on {}", gpu.describe());
            let evaluator = gls_gpu::Evaluator::new(&gpu);
            let prepared = gls_gpu::Prepared::new(&gpu, set, mode)
                .map_err(|e| CliError::internal(format!("--backend gpu: {e}")))?;
            prepared
                .evaluate_blocking(&gpu, &evaluator, set, points, scales)
                .map_err(|e| CliError::internal(format!("--backend gpu: {e}")))
        }
    }
}
