//! The WebGPU path of the engine: gls-gpu's WGSL kernels in the browser, behind the same
//! row format as [`crate::Analyzer::evaluate_range`] ([`crate::COMPACT_FIELDS`], f32), so that
//! the engine can use either and show which one ran.
//!
//! `GpuAnalyzer.create(positions, normals, scales, lod)` resolves to an analyzer when the browser
//! (or the worker) has a WebGPU adapter and rejects otherwise: the engine then falls back to the
//! wasm CPU `Analyzer`. `adapter` names the adapter that ran. Every method that touches the GPU
//! returns a Promise (WebGPU maps buffers asynchronously).
use crate::COMPACT_FIELDS;
use gls_core::fit::FitStatus;
use gls_core::math::to_points;
use gls_core::point_set::PointSet;
use gls_core::scales::{default_scales, validate};
use gls_gpu::{Evaluator, Gpu, Mode, Prepared};
use std::rc::Rc;
use wasm_bindgen::prelude::*;

struct State {
    gpu: Gpu,
    evaluator: Evaluator,
    prepared: Prepared<3>,
    set: PointSet<3>,
    scales: Vec<f64>,
}

/// The multi-scale GLS analysis of one 3D point set on the GPU (WebGPU).
#[wasm_bindgen]
pub struct GpuAnalyzer {
    state: Rc<State>,
}

/// Resolves to `true` when a WebGPU adapter can be obtained here.
#[wasm_bindgen(js_name = gpuAvailable)]
pub async fn gpu_available() -> bool {
    Gpu::acquire().await.is_ok()
}

#[wasm_bindgen]
impl GpuAnalyzer {
    /// `positions`, `normals`: flat xyz; `scales`: strictly increasing, or empty for the cloud's
    /// default set; `lod`: level of detail for coarse scales (`gls_core::lod::DEFAULT_FRACTION`), else exact.
    /// Rejects with the reason when there is no WebGPU adapter or the input is invalid.
    pub async fn create(
        positions: Vec<f64>,
        normals: Vec<f64>,
        scales: Vec<f64>,
        lod: bool,
    ) -> Result<GpuAnalyzer, JsError> {
        if !positions.len().is_multiple_of(3) || normals.len() != positions.len() {
            return Err(JsError::new(&format!(
                "positions ({}) and normals ({}) must be the same multiple of 3",
                positions.len(),
                normals.len()
            )));
        }
        let set = PointSet::new(to_points::<3>(&positions), to_points::<3>(&normals))
            .map_err(|e| JsError::new(&e.to_string()))?;
        let scales = if scales.is_empty() {
            default_scales(&set).map_err(|e| JsError::new(&e))?
        } else {
            scales
        };
        validate(&scales).map_err(|e| JsError::new(&e))?;
        let gpu = Gpu::acquire().await.map_err(|e| JsError::new(&e.to_string()))?;
        let evaluator = Evaluator::new(&gpu);
        let mode = if lod { Mode::LOD } else { Mode::Exact };
        let prepared = Prepared::new(&gpu, &set, mode).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(GpuAnalyzer { state: Rc::new(State { gpu, evaluator, prepared, set, scales }) })
    }

    /// The adapter that runs the kernels, e.g. "SwiftShader Device (Subzero) (BrowserWebGpu, Cpu, …)".
    #[wasm_bindgen(getter)]
    pub fn adapter(&self) -> String {
        self.state.gpu.describe()
    }

    #[wasm_bindgen(getter)]
    pub fn scales(&self) -> Vec<f64> {
        self.state.scales.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn len(&self) -> usize {
        self.state.set.len()
    }

    #[wasm_bindgen(getter)]
    pub fn is_empty(&self) -> bool {
        self.state.set.is_empty()
    }

    /// Resolves to points `start..end` (clamped), row-major (point, scale, [`COMPACT_FIELDS`]),
    /// as a Float32Array: the same layout as `Analyzer.evaluate_range` (NaN where undefined).
    #[wasm_bindgen(js_name = evaluateRange)]
    pub fn evaluate_range(&self, start: usize, end: usize) -> js_sys::Promise {
        let state = self.state.clone();
        wasm_bindgen_futures::future_to_promise(async move {
            let end = end.min(state.set.len());
            let points: Vec<usize> = (start.min(end)..end).collect();
            let rows = state
                .prepared
                .evaluate(&state.gpu, &state.evaluator, &state.set, &points, &state.scales)
                .await
                .map_err(|e| JsValue::from(JsError::new(&e.to_string())))?;
            let mut out = Vec::with_capacity(rows.len() * COMPACT_FIELDS.len());
            for d in &rows {
                if d.status == FitStatus::Undefined {
                    out.extend([f32::NAN; 4]);
                } else {
                    out.extend([d.tau as f32, d.kappa as f32, d.phi as f32, d.v as f32]);
                }
            }
            Ok(js_sys::Float32Array::from(out.as_slice()).into())
        })
    }
}
