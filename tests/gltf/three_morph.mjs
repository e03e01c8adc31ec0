// Play the morph-target animations of a .glb with three.js (GLTFLoader and
// AnimationMixer) and print the morphed vertices as JSON.
//
//   node tests/gltf/three_morph.mjs FILE.glb TIME ...
//
// For every clip, at every TIME (seconds from the clip's start, clamped at
// its end), each mesh with morph targets is morphed as three.js's shader
// does with morphTargetsRelative: base + Σ influence_i · morphAttribute_i,
// for positions and normals, then put in world space (matrixWorld, and the
// normal matrix for normals, renormalised). Prints
//   { clips: [{ name, duration, tracks, samples: [{ time, meshes: [
//       { name, influences, targetNames, positions: [x, y, z, ...], normals } ] }] }] }
// Exits 2 on bad usage or a file three.js cannot load.
// Install with: npm ci --prefix tests/gltf
import { readFile } from "node:fs/promises";
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const [file, ...timeArgs] = process.argv.slice(2);
if (!file || timeArgs.length === 0) {
  console.error("usage: node tests/gltf/three_morph.mjs FILE.glb TIME ...");
  process.exit(2);
}
const times = timeArgs.map(Number);

const bytes = await readFile(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
let gltf;
try {
  gltf = await new Promise((resolve, reject) =>
    new GLTFLoader().parse(buffer, "", resolve, reject),
  );
} catch (e) {
  console.error(`${file}: three.js cannot load it: ${e?.message ?? e}`);
  process.exit(2);
}

const root = gltf.scene;
const meshes = [];
root.traverse((o) => {
  if (o.isMesh && o.geometry.morphAttributes.position?.length) meshes.push(o);
});

function morphed(mesh) {
  const g = mesh.geometry;
  const pos = g.attributes.position;
  const nor = g.attributes.normal;
  const mp = g.morphAttributes.position ?? [];
  const mn = g.morphAttributes.normal ?? [];
  const w = mesh.morphTargetInfluences;
  const relative = g.morphTargetsRelative;
  const p = new THREE.Vector3();
  const n = new THREE.Vector3();
  const d = new THREE.Vector3();
  const normalMatrix = new THREE.Matrix3().getNormalMatrix(mesh.matrixWorld);
  const positions = [];
  const normals = [];
  for (let i = 0; i < pos.count; i++) {
    p.fromBufferAttribute(pos, i);
    const base = p.clone();
    for (let k = 0; k < mp.length; k++) {
      if (w[k] === 0) continue;
      d.fromBufferAttribute(mp[k], i);
      if (!relative) d.sub(base);
      p.addScaledVector(d, w[k]);
    }
    p.applyMatrix4(mesh.matrixWorld);
    positions.push(p.x, p.y, p.z);
    if (nor) {
      n.fromBufferAttribute(nor, i);
      const baseN = n.clone();
      for (let k = 0; k < mn.length; k++) {
        if (w[k] === 0) continue;
        d.fromBufferAttribute(mn[k], i);
        if (!relative) d.sub(baseN);
        n.addScaledVector(d, w[k]);
      }
      n.applyMatrix3(normalMatrix).normalize();
      normals.push(n.x, n.y, n.z);
    }
  }
  return { positions, normals };
}

const clips = [];
for (const clip of gltf.animations) {
  const mixer = new THREE.AnimationMixer(root);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  const samples = [];
  for (const time of times) {
    // A LoopOnce action pauses at its end: start it afresh for every time.
    action.reset().play();
    mixer.setTime(Math.max(0, Math.min(time, clip.duration)));
    root.updateMatrixWorld(true);
    samples.push({
      time,
      meshes: meshes.map((m) => ({
        name: m.name,
        influences: Array.from(m.morphTargetInfluences),
        targetNames: Object.keys(m.morphTargetDictionary ?? {}),
        ...morphed(m),
      })),
    });
  }
  mixer.stopAllAction();
  mixer.uncacheRoot(root);
  // Back to the rest pose (all influences zero) before the next clip.
  for (const m of meshes) m.morphTargetInfluences.fill(0);
  clips.push({
    name: clip.name,
    duration: clip.duration,
    tracks: clip.tracks.map((t) => t.name),
    samples,
  });
}
process.stdout.write(JSON.stringify({ clips }));
