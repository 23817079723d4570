// The scene model: point clouds with their buffers, kept out of the JSON state.
import type { CloudInfo } from './state';

export interface PointCloud {
  info: CloudInfo;
  /** `dim` values per point, flat. */
  positions: Float32Array;
  /** Unit normals, `dim` values per point, flat. */
  normals: Float32Array;
}

export class Scene {
  private readonly clouds = new Map<string, PointCloud>();

  add(cloud: PointCloud): void {
    this.clouds.set(cloud.info.id, cloud);
  }

  get(id: string): PointCloud | undefined {
    return this.clouds.get(id);
  }

  all(): PointCloud[] {
    return [...this.clouds.values()];
  }
}
