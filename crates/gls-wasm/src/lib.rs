//! gls-wasm: the wasm-bindgen facade of gls-core, and the only crate of ours that uses
//! wasm-bindgen. Typed arrays in, typed arrays out; errors become JavaScript `Error`s.
//!
//! Built by `npm start` / `npm test` with
//! `cargo build --target wasm32-unknown-unknown --release -p gls-wasm` and
//! `wasm-bindgen --target web --out-dir web/src/engine/pkg`; only `web/src/engine/`
//! imports the result, inside a Web Worker.
//!
//! gls-core is a dependency with `default-features = false` (no rayon: single-threaded).
use wasm_bindgen::prelude::*;

/// The version of this crate (= the workspace version), e.g. "0.1.0".
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

// ---------------------------------------------------------------------------------------
// TODO(lead): `analyze`, wired to `gls_core::multiscale` once that module is settled.
//
// Planned signature (the engine worker in web/src/engine/ calls it with transferred
// Float64Arrays; `dim` is 2 or 3; positions/normals are flat, `dim` values per point):
//
//     #[wasm_bindgen]
//     pub fn analyze(positions: &[f64], normals: &[f64], dim: usize, scales: &[f64])
//         -> Result<js_sys::Float64Array /* or Vec<f64> */, JsError>
//
// `Vec<f64>` as the return type becomes a Float64Array on the JS side without js-sys.
// Check the inputs (lengths multiple of dim, same point count, dim in {2, 3}, scales > 0)
// and return `Err(JsError::new("..."))` rather than panicking.
// ---------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    #[test]
    fn version_is_the_workspace_version() {
        assert_eq!(super::version(), env!("CARGO_PKG_VERSION"));
    }
}
