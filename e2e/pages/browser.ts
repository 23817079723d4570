// How the e2e tests launch the Debian Chromium (playwright.config.ts, and the specs that need
// WebGPU). No GPU on the test machine: WebGL runs on SwiftShader through ANGLE; WebGPU, which
// Chromium only hands out on Linux with --enable-unsafe-webgpu, runs on SwiftShader too (its
// compute is a CPU emulation: about 1 ms per point at 20 scales, far slower than the wasm CPU).

export const CHROMIUM = process.env.PHAROS_CHROMIUM ?? '/usr/bin/chromium';

/** The default browser: WebGL on SwiftShader; `navigator.gpu` exists but offers no adapter, so
 * the analysis takes the CPU (the engine's automatic fallback). */
export const BASE_ARGS = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'];

/** A browser with a WebGPU adapter (SwiftShader): the analysis's default pick is then WebGPU. */
export const WEBGPU_ARGS = [...BASE_ARGS, '--enable-unsafe-webgpu', '--use-webgpu-adapter=swiftshader'];
