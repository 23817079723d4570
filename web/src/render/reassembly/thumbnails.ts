// Thumbnails of the selection strip: each fragment drawn once, in its own frame from a fixed
// three-quarter view, by one small offscreen WebGL renderer, then copied into the thumbnail's
// 2D canvas (so the strip holds no WebGL context of its own).
import * as THREE from 'three';
import { splatMaterial } from './points-material';
import { REASSEMBLY_BACKGROUND, TINT } from './colors';

export interface Thumbnailer {
  draw(target: HTMLCanvasElement, positions: Float32Array, normals: Float32Array): void;
  dispose(): void;
}

export function createThumbnailer(width = 144, height = 96): Thumbnailer {
  let renderer: THREE.WebGLRenderer | null = null;
  const canvas = document.createElement('canvas');
  const camera = new THREE.PerspectiveCamera(35, width / height, 0.01, 1000);
  camera.up.set(0, 0, 1);
  return {
    draw(target, positions, normals) {
      renderer ??= new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
      renderer.setPixelRatio(1);
      renderer.setSize(width, height, false);
      renderer.setClearColor(REASSEMBLY_BACKGROUND, 1);
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
      geometry.setAttribute('normal', new THREE.BufferAttribute(normals, 3));
      geometry.computeBoundingSphere();
      const sphere = geometry.boundingSphere as THREE.Sphere;
      const material = splatMaterial({ tint: TINT.a, spacing: 0, minSize: 1.5 });
      const points = new THREE.Points(geometry, material);
      const scene = new THREE.Scene();
      scene.add(points);
      const d = (sphere.radius / Math.sin((35 * Math.PI) / 360)) * 1.05;
      const c = sphere.center;
      camera.position.set(c.x + d * 0.55, c.y - d * 0.7, c.z + d * 0.45);
      camera.near = d / 50;
      camera.far = d * 3;
      camera.lookAt(c);
      camera.updateProjectionMatrix();
      renderer.render(scene, camera);
      const ctx = target.getContext('2d');
      ctx?.drawImage(canvas, 0, 0, target.width, target.height);
      geometry.dispose();
      material.dispose();
    },
    dispose() {
      renderer?.dispose();
      renderer?.forceContextLoss();
      renderer = null;
    },
  };
}
