// The replay viewer (docs/decisions-replay.md). The scene is the JSON in
// #scene, three.js the module text in #three (imported from a blob: no
// network). STATION is z up, in mm; the page does no kinematics: every
// body's pose per frame comes from the file.
const S = JSON.parse(document.getElementById('scene').textContent);
const status = document.getElementById('status');
let THREE;
try {
  const src = document.getElementById('three').textContent;
  const url = URL.createObjectURL(new Blob([src], { type: 'text/javascript' }));
  THREE = await import(url);
} catch (e) {
  status.textContent = 'cannot load the viewer: ' + e;
  throw e;
}
const view = document.getElementById('view');
let renderer;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
} catch (e) {
  status.textContent = 'this browser has no WebGL: ' + e;
  throw e;
}
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f5f7);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8890a0, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(1, -1.5, 2);
scene.add(sun);

const ROBOT_COLOURS = [0xe0a030, 0x3a7bd5, 0x2aa876, 0x9b59b6];
const HIT = new THREE.Color(0xd0021b);
const bodies = S.bodies.map(function (b) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(b.v, 3));
  g.setIndex(b.i);
  g.computeVertexNormals();
  const base = new THREE.Color(b.robot === null ? 0x9aa3ad : ROBOT_COLOURS[b.robot % ROBOT_COLOURS.length]);
  const m = new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: base, roughness: 0.6, metalness: 0.1, side: THREE.DoubleSide }));
  m.matrixAutoUpdate = false;
  scene.add(m);
  return { mesh: m, base: base, name: b.name };
});

// the TCP paths, drawn whole; a dot where each robot is now
const dots = S.tcp.map(function (path, r) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(path, 3));
  const colour = ROBOT_COLOURS[r % ROBOT_COLOURS.length];
  scene.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour })));
  const dot = new THREE.Mesh(new THREE.SphereGeometry(6, 12, 8), new THREE.MeshBasicMaterial({ color: colour }));
  scene.add(dot);
  return dot;
});

// the bounds of the first frame frame the camera
const box = new THREE.Box3();
const T = S.t, n = T.length, end = n ? T[n - 1] : 0;
const q = new THREE.Quaternion(), axis = new THREE.Vector3(), pos = new THREE.Vector3(), one = new THREE.Vector3(1, 1, 1);
function place(k) {
  const f = S.p[k];
  for (let j = 0; j < bodies.length; j++) {
    const o = 6 * j;
    pos.set(f[o], f[o + 1], f[o + 2]);
    axis.set(f[o + 3], f[o + 4], f[o + 5]);
    const a = axis.length();
    if (a > 0) q.setFromAxisAngle(axis.divideScalar(a), a); else q.identity();
    bodies[j].mesh.matrix.compose(pos, q, one);
    bodies[j].mesh.matrixWorldNeedsUpdate = true;
  }
  S.tcp.forEach(function (path, r) {
    if (path.length >= 3 * (k + 1)) dots[r].position.set(path[3 * k], path[3 * k + 1], path[3 * k + 2]);
  });
}
if (n) place(0);
scene.updateMatrixWorld(true);
bodies.forEach(function (b) { box.expandByObject(b.mesh); });
if (box.isEmpty()) box.set(new THREE.Vector3(-500, -500, 0), new THREE.Vector3(500, 500, 500));
const centre = box.getCenter(new THREE.Vector3());
const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 100);
const grid = new THREE.GridHelper(Math.ceil(radius * 4 / 100) * 100, 20, 0xb0b4ba, 0xd8dade);
grid.rotation.x = Math.PI / 2;
scene.add(grid);
scene.add(new THREE.AxesHelper(radius / 3));

const camera = new THREE.PerspectiveCamera(40, 1, radius / 100, radius * 100);
camera.up.set(0, 0, 1);
// a small orbit control: drag turns about the centre, the wheel zooms
const orbit = { az: -Math.PI / 3, el: Math.PI / 6, dist: radius * 3 };
function aim() {
  const c = Math.cos(orbit.el);
  camera.position.set(centre.x + orbit.dist * c * Math.cos(orbit.az), centre.y + orbit.dist * c * Math.sin(orbit.az), centre.z + orbit.dist * Math.sin(orbit.el));
  camera.lookAt(centre);
}
let drag = null;
renderer.domElement.addEventListener('pointerdown', function (e) { drag = [e.clientX, e.clientY]; renderer.domElement.setPointerCapture(e.pointerId); });
renderer.domElement.addEventListener('pointerup', function () { drag = null; });
renderer.domElement.addEventListener('pointermove', function (e) {
  if (!drag) return;
  orbit.az -= (e.clientX - drag[0]) * 0.01;
  orbit.el = Math.max(-1.5, Math.min(1.5, orbit.el + (e.clientY - drag[1]) * 0.01));
  drag = [e.clientX, e.clientY];
  aim(); draw();
});
renderer.domElement.addEventListener('wheel', function (e) {
  e.preventDefault();
  orbit.dist = Math.max(radius / 20, orbit.dist * Math.exp(e.deltaY * 0.001));
  aim(); draw();
}, { passive: false });

const slider = document.getElementById('time');
const shown = document.getElementById('shown');
const speed = document.getElementById('speed');
const play = document.getElementById('play');
slider.max = String(end);
slider.step = String(end > 0 ? end / 2000 : 0.001);
// collisions: a mark on the time line and in the list; the two bodies
// turn red from the contact on
const marks = document.getElementById('marks');
const hits = S.collisions.map(function (c) {
  const m = document.createElement('span');
  m.className = 'mark';
  m.style.left = (end > 0 ? 100 * c.t / end : 0) + '%';
  m.title = 'collision of ' + c.a + ' with ' + c.b + ' at t = ' + c.t + ' s (line ' + c.line + ')';
  marks.appendChild(m);
  const li = document.createElement('li');
  li.textContent = m.title;
  document.getElementById('collisions').appendChild(li);
  return { t: c.t, bodies: bodies.filter(function (b) { return b.name === c.a || b.name === c.b; }) };
});

let now = 0, playing = false, last = null;
function frameAt(t) {
  // the last frame not after t
  let lo = 0, hi = n - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (T[mid] <= t) lo = mid; else hi = mid - 1; }
  return lo;
}
function draw() {
  renderer.render(scene, camera);
}
function show(t) {
  now = Math.max(0, Math.min(end, t));
  if (n) place(frameAt(now));
  bodies.forEach(function (b) { b.mesh.material.color.copy(b.base); });
  hits.forEach(function (h) { if (h.t <= now) h.bodies.forEach(function (b) { b.mesh.material.color.copy(HIT); }); });
  slider.value = String(now);
  shown.textContent = now.toFixed(3) + ' s / ' + end.toFixed(3) + ' s';
  draw();
}
function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  draw();
}
function tick(ms) {
  if (!playing) return;
  if (last !== null) show(now + (ms - last) / 1000 * Number(speed.value));
  last = ms;
  if (now >= end) { playing = false; play.textContent = 'play'; return; }
  requestAnimationFrame(tick);
}
play.addEventListener('click', function () {
  playing = !playing;
  play.textContent = playing ? 'pause' : 'play';
  if (playing) { if (now >= end) show(0); last = null; requestAnimationFrame(tick); }
});
slider.addEventListener('input', function () { show(Number(slider.value)); });
speed.addEventListener('change', function () { document.getElementById('speedv').textContent = speed.value + '×'; });
window.addEventListener('resize', resize);
// #t=1.5 opens the replay paused at that time (and lets a test set it)
function fromHash() {
  const m = /(?:^#|&)t=([0-9.eE+-]+)/.exec(location.hash);
  if (m) { playing = false; play.textContent = 'play'; show(Number(m[1])); }
}
window.addEventListener('hashchange', fromHash);
aim();
resize();
show(0);
fromHash();
status.textContent = '';
document.body.dataset.ready = '1';
