// The result pane's own scenery: A fixed and B at the computed pose are drawn by the pane like
// the others; here are the contact surface (highlighted points of both sides near the other),
// the ground plane under the placed fragments and the points' drop shadows on it (the depth cue).
import * as THREE from 'three';
import type { Matrix } from '../../app/reassembly/math';
import { TINT } from './colors';
import type { FragmentData } from './fragments';
import { type Pane, setMatrix } from './pane';
import { shadowMaterial } from './points-material';

const SHADOW_POINTS = 4000;

export interface ResultScenery {
  /** The contact surface of the result for input `input`: flat xyz in A's frame. */
  setContact(input: number, contactA: Float32Array, contactB: Float32Array): void;
  /** Shows the contact surface at A's pose (null: hidden), after the pane placed the fragments. */
  syncContact(shown: boolean, poseA: Matrix | null): void;
  /** The ground under the pane's placed fragments, and their shadows on it. */
  syncGround(view: Pane): void;
}

export function createResultScenery(view: Pane, fragments: Map<string, FragmentData>, pixelRatio: number): ResultScenery {
  const ground = new THREE.Mesh(new THREE.CircleGeometry(1, 96), new THREE.MeshBasicMaterial({ color: TINT.ground }));
  ground.renderOrder = -2;
  view.scene.add(ground);
  const contactGeometry = new THREE.BufferGeometry();
  contactGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(0), 3));
  const contactMaterial = new THREE.PointsMaterial({ color: TINT.contact, size: 4, sizeAttenuation: false, depthTest: false, transparent: true, opacity: 0.9 });
  const contact = new THREE.Points(contactGeometry, contactMaterial);
  contact.renderOrder = 5;
  contact.frustumCulled = false;
  view.scene.add(contact);
  let contactInput = -1;

  function shadowFor(fragment: string): THREE.Points | null {
    const data = fragments.get(fragment);
    if (!data) return null;
    let o = view.shadows.get(fragment);
    if (!o) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', data.geometry.getAttribute('position'));
      if (data.index) {
        // a mesh's points are in file order: a stride over them, not a prefix, is spread evenly
        const step = Math.max(1, Math.ceil(data.drawnCount / SHADOW_POINTS));
        const every = new Uint32Array(Math.ceil(data.drawnCount / step));
        for (let k = 0; k < every.length; k++) every[k] = k * step;
        g.setIndex(new THREE.BufferAttribute(every, 1));
      } else g.setDrawRange(0, SHADOW_POINTS);
      o = new THREE.Points(g, shadowMaterial());
      o.frustumCulled = false;
      o.renderOrder = -1;
      view.shadows.set(fragment, o);
      view.scene.add(o);
    }
    return o;
  }

  const corner = new THREE.Vector3();
  return {
    setContact(input, a, b) {
      const all = new Float32Array(a.length + b.length);
      all.set(a, 0);
      all.set(b, a.length);
      contactGeometry.setAttribute('position', new THREE.BufferAttribute(all, 3));
      contactGeometry.computeBoundingSphere();
      contactInput = input;
    },
    syncContact(shown, poseA) {
      contact.visible = shown && contactInput >= 0 && poseA !== null;
      if (contact.visible && poseA !== null) setMatrix(contact, poseA);
    },
    syncGround(v) {
      const boxes: THREE.Box3[] = [];
      for (const [fragment, pose] of v.placed) {
        const g = fragments.get(fragment)?.geometry;
        if (!g) continue;
        if (!g.boundingBox) g.computeBoundingBox();
        const m = new THREE.Matrix4().set(pose[0], pose[1], pose[2], pose[3], pose[4], pose[5], pose[6], pose[7], pose[8], pose[9], pose[10], pose[11], 0, 0, 0, 1);
        boxes.push((g.boundingBox as THREE.Box3).clone().applyMatrix4(m));
      }
      if (boxes.length === 0) {
        ground.visible = false;
        return;
      }
      const all = boxes.reduce((a, b) => a.union(b), boxes[0].clone());
      const low = all.min.z;
      all.getCenter(corner);
      const r = Math.hypot(all.max.x - all.min.x, all.max.y - all.min.y);
      const gap = 0.02 * r;
      ground.visible = true;
      ground.position.set(corner.x, corner.y, low - gap);
      ground.scale.setScalar(Math.max(r, 1e-3) * 1.6);
      ground.updateMatrix();
      for (const [fragment, pose] of v.placed) {
        const sh = shadowFor(fragment);
        if (!sh) continue;
        sh.visible = true;
        setMatrix(sh, pose);
        const m = sh.material as THREE.ShaderMaterial;
        m.uniforms.ground.value = low - gap * 0.5;
        m.uniforms.size.value = 4 * pixelRatio;
      }
    },
  };
}
