//! Issue 16's question, measured: does the exact multi-scale GLS of the 200k analysis demo run
//! faster in the browser with wasm threads (rayon on a shared memory, wasm-bindgen-rayon) than
//! with the app's pool of evaluation workers? A benchmark program, not part of the app: it
//! needs nightly Rust (`-Z build-std` with `+atomics`), which the app's build does not. `run.sh`
//! builds it and times it in headless Chromium with 1 and 2 threads (BENCHMARKS.md "wasm threads").
use wasm_bindgen::prelude::*;
pub use wasm_bindgen_rayon::init_thread_pool;

/// The analysis demo's point set and the app's default scales for it.
#[wasm_bindgen]
pub struct Job {
    set: gls_core::point_set::PointSet<3>,
    scales: Vec<f64>,
}

#[wasm_bindgen]
impl Job {
    /// `n` points of the analysis demo, scales as the app picks them (a neighbour budget of 1,500).
    #[wasm_bindgen(constructor)]
    pub fn new(n: usize) -> Job {
        let set = pharos_demo::analysis_object::analysis_object(n);
        let scales = gls_core::scales::budget_scales(&set, 1500.0).expect("scales");
        Job { set, scales }
    }

    pub fn scales(&self) -> usize {
        self.scales.len()
    }

    pub fn threads(&self) -> usize {
        rayon::current_num_threads()
    }

    /// The exact evaluation of every point at every scale (evaluator built here, as each of the
    /// app's workers builds its own), on rayon's threads, in chunks of 16,384 points so that the
    /// rows fit the memory; returns the sum of the defined t·κ (the same for any thread count).
    pub fn evaluate(&self) -> f64 {
        let ms = gls_core::multiscale::MultiScale::new(&self.set);
        let all: Vec<usize> = (0..self.set.len()).collect();
        let mut sum = 0.0;
        for chunk in all.chunks(16384) {
            let rows = ms.evaluate_points(chunk, &self.scales);
            sum += rows.iter().filter(|d| d.kappa.is_finite()).map(|d| d.t * d.kappa).sum::<f64>();
        }
        sum
    }
}
