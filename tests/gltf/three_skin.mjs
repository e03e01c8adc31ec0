// Play the skeletal clips of a .glb with three.js (GLTFLoader and
// AnimationMixer) and print each joint's world matrix and the skinned
// vertices as JSON.
//
//   node tests/gltf/three_skin.mjs FILE.glb TIME ...
//
// For every clip, at every TIME (seconds from the clip's start, clamped at
// its end), after scene.updateMatrixWorld(true): the world matrix
// (bone.matrixWorld, column-major) of every bone of every skinned mesh's
// skeleton, in the skin's joint order, and every vertex skinned on the CPU
// by SkinnedMesh.applyBoneTransform (boneTransform in older three.js), put
// in world space. Each clip starts from the rest pose. Prints
//   { three, clips: [{ name, duration, tracks, samples: [{ time, meshes: [
//       { name, bones: [{ name, matrixWorld: [16 numbers] }], positions: [x, y, z, ...] } ] }] }] }
// Exits 2 on bad usage or a file three.js cannot load.
// Install with: npm ci --prefix tests/gltf
import { readFile } from "node:fs/promises";
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const [file, ...timeArgs] = process.argv.slice(2);
if (!file || timeArgs.length === 0) {
  console.error("usage: node tests/gltf/three_skin.mjs FILE.glb TIME ...");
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
  if (o.isSkinnedMesh) meshes.push(o);
});
if (meshes.length === 0) {
  console.error(`${file}: no skinned mesh`);
  process.exit(2);
}

// The rest pose of every object, restored before each clip.
const rest = [];
root.traverse((o) =>
  rest.push([o, o.position.clone(), o.quaternion.clone(), o.scale.clone()]),
);
function toRest() {
  for (const [o, p, q, s] of rest) {
    o.position.copy(p);
    o.quaternion.copy(q);
    o.scale.copy(s);
  }
}

function skinned(mesh) {
  const pos = mesh.geometry.attributes.position;
  const v = new THREE.Vector3();
  const positions = [];
  for (let i = 0; i < pos.count; i++) {
    v.fromBufferAttribute(pos, i);
    if (mesh.applyBoneTransform) mesh.applyBoneTransform(i, v);
    else mesh.boneTransform(i, v);
    v.applyMatrix4(mesh.matrixWorld);
    positions.push(v.x, v.y, v.z);
  }
  return positions;
}

const clips = [];
for (const clip of gltf.animations) {
  toRest();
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
        bones: m.skeleton.bones.map((b) => ({
          name: b.name,
          matrixWorld: Array.from(b.matrixWorld.elements),
        })),
        positions: skinned(m),
      })),
    });
  }
  mixer.stopAllAction();
  mixer.uncacheRoot(root);
  clips.push({
    name: clip.name,
    duration: clip.duration,
    tracks: clip.tracks.map((t) => `${t.name} ${t.getInterpolation()}`),
    samples,
  });
}
process.stdout.write(JSON.stringify({ three: THREE.REVISION, clips }));
