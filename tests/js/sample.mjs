// Sample camlie's camera animation the way a real glTF client plays it: three.js's GLTFLoader and
// AnimationMixer, under Node.js (no browser: the file's bytes go straight to GLTFLoader.parse).
//
//   node tests/js/sample.mjs < requests.json
//
// requests.json: [{"file": "path.glb", "times": [0, 0.1, ...], "animation": "camera path"}, ...].
// For each request, loads the file, finds the animation of that name and the node its channels
// move, and for every time t sets mixer.setTime(t) (the clip played once and held at its end) and
// reads the node's world position and world quaternion (x, y, z, w). Prints one JSON array:
// [{"file", "node", "duration", "tracks", "fov", "positions": [[x, y, z]...],
//   "quaternions": [[x, y, z, w]...]}, ...]; "fov" is the camera's PerspectiveCamera.fov (vertical
// degrees) as loaded. Exits 2 when a file cannot be loaded.
//
// three.js's GLTFLoader has no KHR_animation_pointer support of its own (it ignores channels
// without a node), so an animated field of view is not sampled here.
// Install first: npm ci --prefix tests/js

import { readFileSync } from "node:fs";
import { dirname, resolve } from "node:path";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

// The one browser global that three's FileLoader needs (for its download progress) and Node lacks.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, { lengthComputable: false, loaded: 0, total: 0 }, init);
  }
};

function load(file) {
  const bytes = readFileSync(file);
  const manager = new THREE.LoadingManager();
  // Node's fetch reads no local files: hand external buffers to the loader as data: URIs.
  manager.setURLModifier((url) => {
    if (url.startsWith("data:")) return url;
    const local = resolve(dirname(file), decodeURIComponent(url));
    return "data:application/octet-stream;base64," + readFileSync(local).toString("base64");
  });
  const loader = new GLTFLoader(manager);
  const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((done, fail) => loader.parse(data, "", done, fail));
}

async function sample({ file, times, animation = "camera path" }) {
  const gltf = await load(file);
  const index = gltf.parser.json.animations.findIndex((a) => a.name === animation);
  if (index < 0) throw new Error(`${file}: no animation named '${animation}'`);
  const nodes = new Set(gltf.parser.json.animations[index].channels
    .map((c) => c.target.node).filter((n) => n !== undefined));
  if (nodes.size !== 1) throw new Error(`${file}: animation '${animation}' moves ${nodes.size} nodes, not 1`);
  const [nodeIndex] = nodes;
  const node = await gltf.parser.getDependency("node", nodeIndex);
  let found = false;
  gltf.scene.traverse((object) => { found ||= object === node; });
  if (!found) throw new Error(`${file}: node ${nodeIndex} is not in the loaded scene`);
  const camera = node.isCamera ? node : node.children.find((c) => c.isCamera);

  const clip = gltf.animations.find((c) => c.name === animation);
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  const position = new THREE.Vector3();
  const quaternion = new THREE.Quaternion();
  const positions = [];
  const quaternions = [];
  for (const t of times) {
    action.reset().play(); // a finished (paused) action would not move again
    mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    node.getWorldPosition(position);
    node.getWorldQuaternion(quaternion);
    positions.push(position.toArray());
    quaternions.push(quaternion.toArray());
  }
  return {
    file,
    node: nodeIndex,
    name: node.name,
    duration: clip.duration,
    tracks: clip.tracks.map((track) => track.name),
    fov: camera ? camera.fov : null,
    positions,
    quaternions,
  };
}

const chunks = [];
for await (const chunk of process.stdin) chunks.push(chunk);
const requests = JSON.parse(Buffer.concat(chunks).toString("utf8"));
const results = [];
try {
  for (const request of requests) results.push(await sample(request));
} catch (error) {
  console.error(String(error && error.stack ? error.stack : error));
  process.exit(2);
}
process.stdout.write(JSON.stringify(results) + "\n");
