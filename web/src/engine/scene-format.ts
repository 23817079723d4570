// The scene document format (crate pharos-scene through gls-wasm) on the main thread: the
// share layer normalises every document it stores or sends with it, so that the app and the
// server accept and reject the same documents. A second instance of the wasm module, apart
// from the worker's: documents are small and this keeps the worker protocol unchanged.
import init, { scene_format_version, scene_normalize } from './pkg/gls_wasm.js';
import wasmUrl from './pkg/gls_wasm_bg.wasm?url';

export interface SceneFormatModule {
  version: number;
  normalize(json: string): string;
}

let loading: Promise<SceneFormatModule> | null = null;

export function loadSceneFormat(): Promise<SceneFormatModule> {
  loading ??= init({ module_or_path: wasmUrl }).then(() => ({ version: scene_format_version(), normalize: (json: string) => scene_normalize(json) }));
  return loading;
}
