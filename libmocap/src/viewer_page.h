// The viewer's page (mocap/viewer.h), with three markers that ViewerPage fills: @TITLE@ (HTML
// text), @IMPORTMAP@ (three.js's modules as data: URLs) and @CLIPS@ (a JSON list of
// {label, data: base64 glTF}).
//
// What the page offers a test, on window.mocapView: `ready` (a promise of the figures' sizes;
// rejected, with a console error, when a clip does not load), `time`, `duration`, `playing`,
// `screenBoxes()` (each figure's joints' bounding box on screen, CSS pixels), `worldBoxes()`,
// and `pixels()` (a digest of the drawn frame). Everything a user does goes through the page's
// own controls.
#pragma once

namespace mocap {

inline constexpr const char* kViewerPage = R"PAGE(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="mocap view">
<title>@TITLE@</title>
<style>
html, body { margin: 0; height: 100%; overflow: hidden; background: #f3f3f0;
             font: 13px system-ui, -apple-system, "Segoe UI", sans-serif; }
#view { position: absolute; left: 0; right: 0; top: 0; bottom: 52px; }
#view canvas { display: block; }
#title { position: absolute; left: 12px; right: 12px; top: 8px; font-weight: 600; color: #222; pointer-events: none;
         overflow: hidden; text-overflow: ellipsis; white-space: nowrap; }
#help { position: absolute; left: 12px; bottom: 60px; color: #777; pointer-events: none; }
#status { position: absolute; left: 50%; top: 40%; transform: translate(-50%, -50%); max-width: 70%;
          padding: 12px 16px; background: #fff; border: 1px solid #c33; color: #a11; }
#bar { position: absolute; left: 0; right: 0; bottom: 0; height: 52px; box-sizing: border-box;
       display: flex; align-items: center; gap: 12px; padding: 0 12px; background: #262626; color: #eee; }
#bar button, #bar select { font: inherit; }
#play { width: 5.5em; }
#scrub { flex: 1; min-width: 120px; }
#time { font-variant-numeric: tabular-nums; min-width: 9.5em; text-align: right; }
.label { position: absolute; transform: translate(-50%, -100%); padding: 2px 7px; border-radius: 3px;
         background: rgba(255, 255, 255, 0.9); color: #111; border-left: 4px solid; white-space: nowrap;
         pointer-events: none; }
</style>
<script type="importmap">@IMPORTMAP@</script>
</head>
<body>
<div id="view"></div>
<div id="title">@TITLE@</div>
<div id="help">drag: orbit &middot; right-drag: pan &middot; wheel: zoom &middot; space: play/pause &middot; &larr; &rarr;: a frame</div>
<div id="status" hidden></div>
<div id="bar">
  <button id="play" type="button" title="play or pause (space)">Pause</button>
  <input id="scrub" type="range" min="0" max="1" step="any" value="0" aria-label="time">
  <span id="time">0.00 / 0.00 s</span>
  <label>speed <select id="speed" aria-label="speed">
    <option value="0.25">0.25x</option><option value="0.5">0.5x</option>
    <option value="1" selected>1x</option><option value="2">2x</option></select></label>
  <label><input id="show-mesh" type="checkbox" checked> mesh</label>
  <label><input id="show-bones" type="checkbox" checked> bones</label>
  <label><input id="show-joints" type="checkbox"> joints</label>
  <label title="the camera travels with the figures"><input id="follow" type="checkbox" checked> follow</label>
  <button id="reset" type="button" title="frame every figure again">reset view</button>
</div>
<script type="application/json" id="mocap-clips">@CLIPS@</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const view = $('view');
let resolveReady, rejectReady;
const api = { ready: new Promise((res, rej) => { resolveReady = res; rejectReady = rej; }) };
window.mocapView = api;
api.ready.catch(() => {});

function fail(message) {
  $('status').textContent = message;
  $('status').hidden = false;
  console.error('mocap view: ' + message);
  rejectReady(new Error(message));
}

const PALETTE = [0x1f5fbf, 0xc0392b, 0x2e8b3d, 0x8e44ad, 0xd68910, 0x17858a];
const FRAME = 1 / 30;

function bytesOf(b64) {
  const s = atob(b64);
  const a = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) a[i] = s.charCodeAt(i);
  return a.buffer;
}

// The joints of a figure: its bones, or (no skin) the nodes its animation moves.
function jointsOf(root, animation) {
  const bones = [];
  root.traverse((o) => { if (o.isBone) bones.push(o); });
  if (bones.length) return bones;
  const moved = new Set();
  if (animation)
    for (const track of animation.tracks) moved.add(THREE.PropertyBinding.parseTrackName(track.name).nodeName);
  const nodes = [];
  root.traverse((o) => { if (o !== root && (moved.has(o.name) || moved.has(o.uuid))) nodes.push(o); });
  return nodes;
}

class Figure {
  constructor(gltf, label, index, scene) {
    this.label = label;
    this.holder = new THREE.Group();
    this.holder.add(gltf.scene);
    scene.add(this.holder);
    this.animation = gltf.animations[0] || null;
    this.animations = gltf.animations.length;
    this.mixer = new THREE.AnimationMixer(gltf.scene);
    if (this.animation) this.mixer.clipAction(this.animation).play();
    this.duration = this.animation ? this.animation.duration : 0;
    this.meshes = [];
    gltf.scene.traverse((o) => { if (o.isMesh) { o.frustumCulled = false; this.meshes.push(o); } });
    // A joint whose position is animated carries the root motion: its link to a parent (a
    // reference node on the ground, as Bandai's joint_Root) is no bone, and such ancestors are
    // not part of the figure.
    const translated = new Set();
    if (this.animation)
      for (const track of this.animation.tracks) {
        const p = THREE.PropertyBinding.parseTrackName(track.name);
        if (p.propertyName !== 'position') continue;
        const v = track.values;
        let moves = 0;
        for (let k = 3; k < v.length; ++k) moves = Math.max(moves, Math.abs(v[k] - v[k % 3]));
        if (moves > 1e-4) translated.add(p.nodeName);
      }
    const reference = new Set();
    gltf.scene.traverse((o) => {
      if (!translated.has(o.name)) return;
      for (let a = o.parent; a; a = a.parent) reference.add(a);
    });
    this.joints = jointsOf(gltf.scene, this.animation).filter((j) => !reference.has(j));
    const at = new Map(this.joints.map((j, i) => [j, i]));
    this.pairs = [];
    this.joints.forEach((j, i) => {
      const p = at.get(j.parent);
      if (p !== undefined && !translated.has(j.name)) this.pairs.push(p, i);
    });
    this.world = this.joints.map(() => new THREE.Vector3());
    const colour = PALETTE[index % PALETTE.length];
    this.colour = '#' + colour.toString(16).padStart(6, '0');
    this.linePositions = new Float32Array(Math.max(1, this.pairs.length) * 3);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(this.linePositions, 3));
    geometry.setDrawRange(0, this.pairs.length);
    this.lines = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: colour, depthTest: false }));
    this.lines.renderOrder = 2;
    this.lines.frustumCulled = false;
    scene.add(this.lines);
    this.dots = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 12, 8),
                                        new THREE.MeshStandardMaterial({ color: colour, depthTest: false }),
                                        Math.max(1, this.joints.length));
    this.dots.count = this.joints.length;
    this.dots.renderOrder = 3;
    this.dots.frustumCulled = false;
    this.dots.visible = false;
    scene.add(this.dots);
    this.tag = document.createElement('div');
    this.tag.className = 'label';
    this.tag.textContent = label;
    this.tag.style.borderLeftColor = this.colour;
    view.appendChild(this.tag);
  }
  pose(t) {
    if (this.animation) this.mixer.setTime(Math.max(0, Math.min(t, this.duration - 1e-4)));
    this.holder.updateMatrixWorld(true);
    this.joints.forEach((j, i) => j.getWorldPosition(this.world[i]));
  }
  box() {
    if (this.world.length === 0) return new THREE.Box3().setFromObject(this.holder);
    return new THREE.Box3().setFromPoints(this.world);
  }
  refresh(radius) {
    for (let k = 0; k < this.pairs.length; ++k) this.world[this.pairs[k]].toArray(this.linePositions, 3 * k);
    this.lines.geometry.attributes.position.needsUpdate = true;
    const m = new THREE.Matrix4();
    this.world.forEach((p, i) => { m.makeScale(radius, radius, radius).setPosition(p); this.dots.setMatrixAt(i, m); });
    this.dots.instanceMatrix.needsUpdate = true;
  }
}

async function main() {
  const clips = JSON.parse($('mocap-clips').textContent);
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    fail('this browser cannot draw WebGL: ' + e.message);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf3f3f0);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a80, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, 10, 6);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
  const controls = new OrbitControls(camera, renderer.domElement);

  const loader = new GLTFLoader();
  const figures = [];
  for (const [i, c] of clips.entries()) {
    let gltf;
    try {
      gltf = await new Promise((res, rej) => loader.parse(bytesOf(c.data), '', res, rej));
    } catch (e) {
      fail(`${c.label}: the glTF does not load (${e && e.message ? e.message : e})`);
      return;
    }
    figures.push(new Figure(gltf, c.label, i, scene));
  }

  // Side by side: each figure's extent over its whole clip, left to right with a gap of half a
  // figure's height, its lowest point on the ground, its start centred in depth.
  const SAMPLES = 24;
  for (const f of figures) {
    f.span = new THREE.Box3();
    for (let k = 0; k <= SAMPLES; ++k) { f.pose(f.duration * k / SAMPLES); f.span.union(f.box()); }
    f.pose(0);
    f.start = f.box();
  }
  const height = Math.max(1e-3, ...figures.map((f) => f.start.max.y - f.start.min.y));
  const gap = 0.5 * height;
  let cursor = 0;
  for (const f of figures) {
    const cz = 0.5 * (f.start.min.z + f.start.max.z);
    f.holder.position.set(cursor - f.span.min.x, -f.span.min.y, -cz);
    cursor += f.span.max.x - f.span.min.x + gap;
  }
  const shift = -0.5 * (cursor - gap);
  for (const f of figures) f.holder.position.x += shift;
  const all = new THREE.Box3();
  for (const f of figures) {
    f.span.translate(f.holder.position);
    all.union(f.span);
  }
  const radius = 0.012 * height;
  const centre = all.getCenter(new THREE.Vector3());
  const extent = all.getSize(new THREE.Vector3());
  const cell = Math.pow(10, Math.round(Math.log10(height / 4)));
  const cells = Math.max(10, 2 * Math.ceil(1.5 * Math.max(extent.x, extent.z, 4 * height) / cell / 2));
  const grid = new THREE.GridHelper(cells * cell, cells, 0x9a9a94, 0xcfcfca);
  grid.position.set(centre.x, 0, centre.z);
  scene.add(grid);

  // The figures as they stand now: their joints' box, all together.
  const now = () => {
    const b = new THREE.Box3();
    for (const f of figures) b.union(f.box());
    return b;
  };
  // The distance at which the camera sees all the figures as they stand now.
  function fitDistance(b) {
    const size = b.getSize(new THREE.Vector3());
    const r = 0.5 * Math.max(size.length(), 2.5 * height);
    const half = Math.atan(Math.tan(THREE.MathUtils.degToRad(camera.fov / 2)) * Math.min(1, camera.aspect));
    return r / Math.sin(half);
  }
  // With "follow" (the default) the camera looks at the figures' centre as they travel, from
  // the direction the user orbited to, at the distance that fits them all times the user's zoom.
  let zoom = 1;
  const follow = $('follow');
  function place(direction) {
    const b = now(), c = b.getCenter(new THREE.Vector3());
    const dist = zoom * fitDistance(b);
    camera.near = dist / 200;
    camera.far = dist * 50;
    camera.updateProjectionMatrix();
    camera.position.copy(c).add(direction.clone().normalize().multiplyScalar(dist));
    controls.target.copy(c);
  }
  function frameAll() {
    for (const f of figures) f.pose(t);
    zoom = 1;
    place(new THREE.Vector3(0.25, 0.3, 1));
    controls.update();
  }
  controls.addEventListener('end', () => {
    zoom = camera.position.distanceTo(controls.target) / fitDistance(now());
  });
  function keepFollowing() {
    if (follow.checked) place(camera.position.clone().sub(controls.target));
  }
  function resize() {
    const w = Math.max(1, view.clientWidth), h = Math.max(1, view.clientHeight);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
  let t = 0;
  resize();
  frameAll();
  window.addEventListener('resize', resize);

  const duration = Math.max(0, ...figures.map((f) => f.duration));
  const scrub = $('scrub'), play = $('play'), timeText = $('time');
  scrub.max = String(duration || 1);
  let playing = duration > 0, speed = 1, last = performance.now();
  const setPlaying = (on) => { playing = on && duration > 0; play.textContent = playing ? 'Pause' : 'Play'; };
  const setTime = (v) => { t = Math.max(0, Math.min(duration, v)); scrub.value = String(t); };
  setPlaying(playing);
  play.addEventListener('click', () => setPlaying(!playing));
  scrub.addEventListener('input', () => { setPlaying(false); setTime(Number(scrub.value)); });
  $('speed').addEventListener('change', (e) => { speed = Number(e.target.value); });
  $('show-mesh').addEventListener('change', (e) => figures.forEach((f) => f.meshes.forEach((m) => { m.visible = e.target.checked; })));
  $('show-bones').addEventListener('change', (e) => figures.forEach((f) => { f.lines.visible = e.target.checked; }));
  $('show-joints').addEventListener('change', (e) => figures.forEach((f) => { f.dots.visible = e.target.checked; }));
  $('reset').addEventListener('click', frameAll);
  window.addEventListener('keydown', (e) => {
    if (e.target && e.target.tagName === 'SELECT') return;
    if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); }
    else if (e.code === 'ArrowRight') { setPlaying(false); setTime(t + FRAME); }
    else if (e.code === 'ArrowLeft') { setPlaying(false); setTime(t - FRAME); }
  });

  const projected = new THREE.Vector3();
  function screenBox(f) {
    const w = view.clientWidth, h = view.clientHeight;
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const p of f.world) {
      projected.copy(p).project(camera);
      const x = (projected.x + 1) / 2 * w, y = (1 - projected.y) / 2 * h;
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
    return [x0, y0, x1, y1];
  }
  function draw() {
    for (const f of figures) { f.pose(t); f.refresh(radius); }
    keepFollowing();
    controls.update();
    renderer.render(scene, camera);
    // Each label over its figure's head; one that would overlap a label placed before it
    // moves up above that one.
    const placed = [];
    for (const f of figures) {
      const b = f.box();
      projected.set(0.5 * (b.min.x + b.max.x), b.max.y + 0.08 * height, 0.5 * (b.min.z + b.max.z)).project(camera);
      const hidden = projected.z > 1;
      f.tag.style.display = hidden ? 'none' : '';
      if (hidden) continue;
      const x = (projected.x + 1) / 2 * view.clientWidth, w = f.tag.offsetWidth, h = f.tag.offsetHeight;
      let y = (1 - projected.y) / 2 * view.clientHeight;
      for (let moved = true; moved;) {
        moved = false;
        for (const p of placed)
          if (Math.abs(p.x - x) < 0.5 * (p.w + w) && y > p.y - h && y - h < p.y) { y = p.y - h - 2; moved = true; }
      }
      placed.push({ x, y, w, h });
      f.tag.style.left = `${x}px`;
      f.tag.style.top = `${y}px`;
    }
    timeText.textContent = `${t.toFixed(2)} / ${duration.toFixed(2)} s`;
  }
  function tick(now) {
    const dt = Math.min(0.1, (now - last) / 1000);
    last = now;
    if (playing) setTime(duration > 0 ? (t + dt * speed) % duration : 0);
    draw();
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);

  Object.defineProperty(api, 'time', { get: () => t });
  Object.defineProperty(api, 'playing', { get: () => playing });
  api.duration = duration;
  api.draw = draw;
  api.screenBoxes = () => figures.map(screenBox);
  api.worldBoxes = () => figures.map((f) => { const b = f.box(); return [...b.min.toArray(), ...b.max.toArray()]; });
  api.pixels = () => {
    draw();
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let sum = 0;
    for (let i = 0; i < px.length; i += 4) sum = (sum * 31 + px[i] + 7 * px[i + 1] + 13 * px[i + 2]) >>> 0;
    return { width: w, height: h, digest: sum };
  };
  resolveReady({
    duration, height,
    figures: figures.map((f) => ({ label: f.label, joints: f.joints.length, meshes: f.meshes.length,
                                   animations: f.animations, duration: f.duration })),
  });
}

main().catch((e) => fail(e && e.message ? e.message : String(e)));
</script>
</body>
</html>
)PAGE";

}  // namespace mocap
