// The mavnav viewer: draws the scene that `mavnav view` inlined into this page (world frame,
// metres, z up). Runs as a module inside the generated HTML; three.js is inlined too and loaded
// from blob URLs, so the page works from a file with no network.

// three.js (r171 on) is two modules: three.module.js imports the scene graph from three.core.js by a
// relative path, which a blob URL cannot resolve, so that import is pointed at the core's own blob.
async function loadThree() {
  const core = JSON.parse(document.getElementById('three-core').textContent);
  let source = JSON.parse(document.getElementById('three-module').textContent);
  const blobUrl = (text) => URL.createObjectURL(new Blob([text], { type: 'text/javascript' }));
  if (core) {
    const coreUrl = JSON.stringify(blobUrl(core));
    source = source.split("'./three.core.js'").join(coreUrl).split('"./three.core.js"').join(coreUrl);
  }
  return import(blobUrl(source));
}

const THREE = await loadThree();
const data = JSON.parse(document.getElementById('scene-data').textContent);

function decode(base64, Type) {
  const text = atob(base64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
  return new Type(bytes.buffer);
}

// The "turbo" colour ramp stops, shared by the shaders, the lines and the legend's CSS gradient.
const RAMP = ['#30123b', '#4686fb', '#1be5b5', '#a4fc3c', '#fbb938', '#e4460a', '#7a0403'].map(
  (c) => new THREE.Color(c));
function rampColor(t, target) {
  const x = Math.min(Math.max(t, 0), 1) * (RAMP.length - 1);
  const i = Math.min(Math.floor(x), RAMP.length - 2);
  return target.copy(RAMP[i]).lerp(RAMP[i + 1], x - i);
}
const rampGlsl = `
vec3 ramp(float t) {
  vec3 c[7];
  ${RAMP.map((c, i) => `c[${i}] = vec3(${c.r.toFixed(4)}, ${c.g.toFixed(4)}, ${c.b.toFixed(4)});`).join('\n  ')}
  float x = clamp(t, 0.0, 1.0) * 6.0;
  int i = int(min(floor(x), 5.0));
  vec3 a = c[0]; vec3 b = c[1];
  for (int k = 0; k < 6; ++k) { if (k == i) { a = c[k]; b = c[k + 1]; } }
  return mix(a, b, x - float(i));
}`;

const boundsMin = new THREE.Vector3(...data.bounds_min);
const boundsMax = new THREE.Vector3(...data.bounds_max);
const extent = new THREE.Vector3().subVectors(boundsMax, boundsMin);
const diagonal = extent.length();

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.setClearColor(0x14161a);
document.getElementById('canvas-host').appendChild(renderer.domElement);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(50, window.innerWidth / window.innerHeight,
                                           diagonal / 2000, diagonal * 20);
camera.up.set(0, 0, 1);
scene.add(new THREE.AmbientLight(0xffffff, 1.2));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(0.4, 0.25, 0.85);
scene.add(sun);

const layers = {};  // name → Object3D, for the toggles
const state = { ready: false, errors: window.mavnavErrors };

// Occupied (or unknown) space as instanced cubes; each instance is three uint16 cube indices, so a
// million cubes cost 6 MB, and colour and lighting are computed in the shader.
function voxelLayer(layer, opacity) {
  const cubes = decode(layer.cubes, Uint16Array);
  const box = new THREE.BoxGeometry(1, 1, 1);
  const geometry = new THREE.InstancedBufferGeometry();
  geometry.index = box.index;
  geometry.setAttribute('position', box.getAttribute('position'));
  geometry.setAttribute('normal', box.getAttribute('normal'));
  geometry.setAttribute('cube', new THREE.InstancedBufferAttribute(cubes, 3));
  geometry.instanceCount = layer.count;
  let zLow = Infinity, zHigh = -Infinity;
  for (let i = 2; i < cubes.length; i += 3) { zLow = Math.min(zLow, cubes[i]); zHigh = Math.max(zHigh, cubes[i]); }
  const zMin = data.origin[2] + (Number.isFinite(zLow) ? zLow : 0) * layer.cell;
  const zMax = data.origin[2] + (Number.isFinite(zHigh) ? zHigh + 1 : 1) * layer.cell;
  const material = new THREE.ShaderMaterial({
    uniforms: {
      origin: { value: new THREE.Vector3(...data.origin) }, cell: { value: layer.cell },
      zMin: { value: zMin }, zMax: { value: Math.max(zMax, zMin + 1e-6) }, opacity: { value: opacity },
      tint: { value: opacity < 1 ? 1.0 : 0.0 },
    },
    vertexShader: `
      attribute vec3 cube;
      uniform vec3 origin; uniform float cell; uniform float zMin; uniform float zMax; uniform float tint;
      varying vec3 vColor;
      ${rampGlsl}
      void main() {
        vec3 centre = origin + (cube + 0.5) * cell;
        vec3 base = mix(ramp((centre.z - zMin) / (zMax - zMin)), vec3(0.6), tint);
        float light = 0.55 + 0.45 * max(dot(normal, normalize(vec3(0.4, 0.25, 0.85))), 0.0)
                      - 0.1 * max(-normal.z, 0.0);
        vColor = base * light;
        gl_Position = projectionMatrix * modelViewMatrix * vec4(centre + position * cell, 1.0);
      }`,
    fragmentShader: `
      uniform float opacity; varying vec3 vColor;
      void main() { gl_FragColor = vec4(vColor, opacity); }`,
    transparent: opacity < 1,
    depthWrite: opacity >= 1,
  });
  const mesh = new THREE.Mesh(geometry, material);
  mesh.frustumCulled = false;  // the instances' bounds are not the unit cube's
  return { mesh, zMin, zMax };
}

const occupied = voxelLayer(data.occupied, 1.0);
scene.add(occupied.mesh);
layers['occupied voxels'] = occupied.mesh;
state.voxelInstances = occupied.mesh.geometry.instanceCount;
state.voxelLevel = data.occupied.level;
if (data.unknown) {
  const unknown = voxelLayer(data.unknown, 0.12);
  unknown.mesh.visible = false;
  unknown.mesh.renderOrder = 10;
  scene.add(unknown.mesh);
  layers['unknown space'] = unknown.mesh;
  state.unknownInstances = unknown.mesh.geometry.instanceCount;
}

const markerSize = Math.max(0.08, Math.min(0.6, diagonal / 250));
const toVectors = (flat) => {
  const out = [];
  for (let i = 0; i + 2 < flat.length; i += 3) out.push(new THREE.Vector3(flat[i], flat[i + 1], flat[i + 2]));
  return out;
};

// The planned path: polyline, waypoint markers, start and goal, and the safety tube (the swept
// sphere of the safety radius: a cylinder per segment and a sphere per waypoint).
const pathPoints = data.path.map((p) => new THREE.Vector3(...p));
state.pathPoints = 0;
if (pathPoints.length > 0) {
  const group = new THREE.Group();
  const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pathPoints),
                              new THREE.LineBasicMaterial({ color: 0xffffff }));
  group.add(line);
  state.pathPoints = line.geometry.getAttribute('position').count;
  const markers = new THREE.InstancedMesh(new THREE.SphereGeometry(markerSize, 12, 8),
                                          new THREE.MeshLambertMaterial({ color: 0xffffff }),
                                          pathPoints.length);
  const m = new THREE.Matrix4();
  pathPoints.forEach((p, i) => markers.setMatrixAt(i, m.makeTranslation(p.x, p.y, p.z)));
  group.add(markers);
  state.waypointMarkers = markers.count;
  const endpoint = (p, color) => {
    const s = new THREE.Mesh(new THREE.SphereGeometry(markerSize * 2.2, 20, 14),
                             new THREE.MeshLambertMaterial({ color }));
    s.position.copy(p);
    group.add(s);
  };
  endpoint(pathPoints[0], 0x22dd55);
  endpoint(pathPoints[pathPoints.length - 1], 0xff3344);
  scene.add(group);
  layers['planned path'] = group;
  if (data.radius > 0) {
    const tube = new THREE.Group();
    const material = new THREE.MeshLambertMaterial({ color: 0x66aaff, transparent: true, opacity: 0.18,
                                                     depthWrite: false });
    const sphere = new THREE.SphereGeometry(data.radius, 16, 12);
    for (const p of pathPoints) { const s = new THREE.Mesh(sphere, material); s.position.copy(p); tube.add(s); }
    for (let i = 1; i < pathPoints.length; ++i) {
      const a = pathPoints[i - 1], b = pathPoints[i];
      const length = a.distanceTo(b);
      if (length < 1e-9) continue;
      const c = new THREE.Mesh(new THREE.CylinderGeometry(data.radius, data.radius, length, 16, 1, true), material);
      c.position.addVectors(a, b).multiplyScalar(0.5);
      c.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), new THREE.Vector3().subVectors(b, a).normalize());
      tube.add(c);
    }
    tube.renderOrder = 5;
    scene.add(tube);
    layers['safety tube'] = tube;
  }
}

// A polyline coloured by speed on the shared ramp.
let maxSpeed = 0;
for (const series of [data.trajectory, data.flight]) {
  if (series) for (const v of decode(series.speed, Float32Array)) maxSpeed = Math.max(maxSpeed, v);
}
function speedLine(points, speeds) {
  const colors = new Float32Array(points.length * 3);
  const c = new THREE.Color();
  points.forEach((_, i) => rampColor(maxSpeed > 0 ? speeds[i] / maxSpeed : 0, c).toArray(colors, i * 3));
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  return new THREE.Line(geometry, new THREE.LineBasicMaterial({ vertexColors: true }));
}

state.trajectoryPoints = 0;
if (data.trajectory) {
  const line = speedLine(toVectors(decode(data.trajectory.p, Float32Array)),
                         decode(data.trajectory.speed, Float32Array));
  scene.add(line);
  layers['trajectory'] = line;
  state.trajectoryPoints = line.geometry.getAttribute('position').count;
}

// The flown track: the whole track faint, the part flown up to the slider's time bright, and the
// vehicle (a hexacopter sketch oriented by the logged attitude) with its set-point.
state.flightPoints = 0;
let flight = null;
if (data.flight) {
  const t = decode(data.flight.t, Float32Array);
  const points = toVectors(decode(data.flight.p, Float32Array));
  const q = decode(data.flight.q, Float32Array);
  const setpoints = data.flight.sp ? toVectors(decode(data.flight.sp, Float32Array)) : null;
  const group = new THREE.Group();
  const faint = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
                               new THREE.LineBasicMaterial({ color: 0x888888, transparent: true, opacity: 0.35 }));
  const flown = speedLine(points, decode(data.flight.speed, Float32Array));
  group.add(faint, flown);
  const vehicle = new THREE.Group();
  const armMaterial = new THREE.MeshLambertMaterial({ color: 0xeeeeee });
  for (let i = 0; i < 6; ++i) {
    const angle = (30 + 60 * i) * Math.PI / 180;
    const arm = new THREE.Mesh(new THREE.BoxGeometry(0.215, 0.02, 0.02), armMaterial);
    arm.position.set(0.1075 * Math.cos(angle), 0.1075 * Math.sin(angle), 0);
    arm.rotation.z = angle;
    const rotor = new THREE.Mesh(new THREE.CylinderGeometry(0.1, 0.1, 0.01, 16),
                                 new THREE.MeshLambertMaterial({ color: i === 0 || i === 5 ? 0xff5533 : 0x3399ff }));
    rotor.rotation.x = Math.PI / 2;
    rotor.position.set(0.215 * Math.cos(angle), 0.215 * Math.sin(angle), 0.03);
    vehicle.add(arm, rotor);
  }
  vehicle.scale.setScalar(Math.max(1, markerSize * 8));
  group.add(vehicle);
  let setpointMarker = null;
  if (setpoints) {
    setpointMarker = new THREE.Mesh(new THREE.SphereGeometry(markerSize * 0.8, 12, 8),
                                    new THREE.MeshBasicMaterial({ color: 0xffaa00 }));
    group.add(setpointMarker);
  }
  scene.add(group);
  layers['flown track'] = group;
  state.flightPoints = points.length;
  flight = { t, points, q, setpoints, flown, vehicle, setpointMarker, index: points.length - 1 };
}

// Axes at the world origin and a scale bar of a round length along x at the map's lower corner.
const niceLength = (() => {
  const raw = Math.max(extent.x, extent.y) / 5;
  const power = Math.pow(10, Math.floor(Math.log10(raw)));
  return [1, 2, 5, 10].map((k) => k * power).filter((v) => v <= raw).pop() || power;
})();
const axes = new THREE.AxesHelper(niceLength);
scene.add(axes);
layers['axes and scale'] = axes;
const scaleStart = new THREE.Vector3(boundsMin.x, boundsMin.y - extent.y * 0.03, boundsMin.z);
const scaleBar = new THREE.Line(
  new THREE.BufferGeometry().setFromPoints([scaleStart, scaleStart.clone().add(new THREE.Vector3(niceLength, 0, 0))]),
  new THREE.LineBasicMaterial({ color: 0xffffff }));
axes.add(scaleBar);
axes.matrixAutoUpdate = false;  // the helper sits at the origin; the bar's points are in world
const scaleLabel = document.getElementById('scale-label');
scaleLabel.textContent = `${niceLength} m`;

// Orbit / pan / zoom about a target point, z up.
const view = { target: new THREE.Vector3(), radius: 1, azimuth: -Math.PI / 3, elevation: Math.PI / 5 };
function resetView() {
  view.target.addVectors(boundsMin, boundsMax).multiplyScalar(0.5);
  view.target.z = boundsMin.z + Math.min(extent.z, Math.max(extent.x, extent.y)) * 0.25;
  view.radius = Math.max(extent.x, extent.y, extent.z) * 1.3;
  view.azimuth = -Math.PI / 3;
  view.elevation = Math.PI / 5;
}
resetView();
function placeCamera() {
  const c = Math.cos(view.elevation);
  camera.position.set(view.target.x + view.radius * c * Math.cos(view.azimuth),
                      view.target.y + view.radius * c * Math.sin(view.azimuth),
                      view.target.z + view.radius * Math.sin(view.elevation));
  camera.lookAt(view.target);
}
let dragging = null;
const canvas = renderer.domElement;
canvas.addEventListener('contextmenu', (e) => e.preventDefault());
canvas.addEventListener('pointerdown', (e) => {
  dragging = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
  canvas.setPointerCapture(e.pointerId);
});
canvas.addEventListener('pointerup', () => { dragging = null; });
canvas.addEventListener('pointermove', (e) => {
  if (!dragging) return;
  const dx = e.clientX - dragging.x, dy = e.clientY - dragging.y;
  dragging.x = e.clientX;
  dragging.y = e.clientY;
  if (dragging.pan) {
    const perPixel = 2 * view.radius * Math.tan(camera.fov * Math.PI / 360) / window.innerHeight;
    const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
    const up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
    view.target.addScaledVector(right, -dx * perPixel).addScaledVector(up, dy * perPixel);
  } else {
    view.azimuth -= dx * 0.008;
    view.elevation = Math.min(Math.max(view.elevation + dy * 0.008, -1.5), 1.5);
  }
  requestRender();
});
canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  view.radius = Math.min(Math.max(view.radius * Math.exp(e.deltaY * 0.001), diagonal / 500), diagonal * 5);
  requestRender();
}, { passive: false });
canvas.addEventListener('dblclick', () => { resetView(); requestRender(); });
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  requestRender();
});

// Time slider and play button for the flown track.
const slider = document.getElementById('time');
const timeLabel = document.getElementById('time-label');
const playButton = document.getElementById('play');
let playing = false, playClock = 0;
function showFlightAt(index) {
  if (!flight) return;
  flight.index = Math.min(Math.max(index, 0), flight.points.length - 1);
  flight.flown.geometry.setDrawRange(0, flight.index + 1);
  flight.vehicle.position.copy(flight.points[flight.index]);
  const i = flight.index * 4;
  flight.vehicle.quaternion.set(flight.q[i], flight.q[i + 1], flight.q[i + 2], flight.q[i + 3]);
  if (flight.setpointMarker) flight.setpointMarker.position.copy(flight.setpoints[flight.index]);
  slider.value = String(flight.index);
  timeLabel.textContent = `t = ${flight.t[flight.index].toFixed(2)} s`;
}
if (flight) {
  document.getElementById('timebar').style.display = 'flex';
  slider.max = String(flight.points.length - 1);
  slider.addEventListener('input', () => { playing = false; playButton.textContent = 'play'; showFlightAt(Number(slider.value)); requestRender(); });
  playButton.addEventListener('click', () => {
    playing = !playing;
    playButton.textContent = playing ? 'pause' : 'play';
    if (playing && flight.index >= flight.points.length - 1) showFlightAt(0);
    playClock = performance.now();
    requestRender();
  });
  showFlightAt(flight.points.length - 1);
}
function advancePlayback(now) {
  if (!playing || !flight) return;
  const target = flight.t[flight.index] + (now - playClock) / 1000;
  playClock = now;
  let i = flight.index;
  while (i + 1 < flight.points.length && flight.t[i + 1] <= target) ++i;
  showFlightAt(i);
  if (i >= flight.points.length - 1) { playing = false; playButton.textContent = 'play'; }
}

// Panel: title, metrics, layer toggles; legend: colour ramps and symbols.
document.getElementById('title').textContent = data.title;
const metricsTable = document.getElementById('metrics');
const addMetric = (label, value) => {
  const row = metricsTable.insertRow();
  row.insertCell().textContent = label;
  row.insertCell().textContent = value;
};
addMetric('map', `${extent.x.toFixed(1)} × ${extent.y.toFixed(1)} × ${extent.z.toFixed(1)} m @ ${data.resolution} m`);
addMetric('cubes drawn', `${state.voxelInstances.toLocaleString('en')} (edge ${data.occupied.cell} m)`);
for (const [label, value] of data.metrics) addMetric(label, value);
const toggles = document.getElementById('toggles');
for (const [name, object] of Object.entries(layers)) {
  const label = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = object.visible;
  box.addEventListener('change', () => { object.visible = box.checked; scaleLabel.hidden = !axes.visible; requestRender(); });
  label.append(box, ' ' + name);
  toggles.append(label);
}
const legend = document.getElementById('legend');
const rampBlock = (title, low, high) => {
  legend.insertAdjacentHTML('beforeend',
    `<div>${title}</div><div class="ramp"></div><div class="ramp-labels"><span>${low}</span><span>${high}</span></div>`);
};
rampBlock('voxel height (z, m)', occupied.zMin.toFixed(1), occupied.zMax.toFixed(1));
if (maxSpeed > 0) rampBlock('speed (m/s)', '0', maxSpeed.toFixed(2));
const symbol = (color, text) => legend.insertAdjacentHTML('beforeend',
  `<div><span class="swatch" style="background:${color}"></span>${text}</div>`);
if (pathPoints.length) {
  symbol('#22dd55', 'start');
  symbol('#ff3344', 'goal');
  symbol('#ffffff', 'planned path and waypoints');
  if (data.radius > 0) symbol('#66aaff', `safety tube (r = ${data.radius} m)`);
}
if (data.trajectory) symbol(RAMP[3].getStyle(), 'trajectory (colour = speed)');
if (flight) {
  symbol('#888888', 'flown track (bright up to the slider time)');
  if (flight.setpointMarker) symbol('#ffaa00', 'controller set-point');
}
symbol('#ff0000', `axes at the origin: x red, y green, z blue (${niceLength} m)`);
symbol('#ffffff', `scale bar: ${niceLength} m`);
if (data.unknown) symbol('#999999', 'unknown space (translucent, off by default)');

// Render on demand: nothing is drawn while nothing changes, so a large map costs no idle GPU.
let frameRequested = false;
function requestRender() {
  if (frameRequested) return;
  frameRequested = true;
  requestAnimationFrame(frame);
}
const projected = new THREE.Vector3();
function frame(now) {
  frameRequested = false;
  advancePlayback(now);
  placeCamera();
  renderer.render(scene, camera);
  projected.copy(scaleStart).add(new THREE.Vector3(niceLength / 2, 0, 0)).project(camera);
  scaleLabel.style.left = `${(projected.x + 1) / 2 * window.innerWidth}px`;
  scaleLabel.style.top = `${(1 - projected.y) / 2 * window.innerHeight}px`;
  if (playing) requestRender();
  if (!state.ready) {
    state.ready = true;
    state.renderedFrames = renderer.info.render.frame;
    state.readyMs = Math.round(performance.now());  // since navigation start
    document.getElementById('mavnav-state').textContent = JSON.stringify(state);
    document.body.dataset.ready = '1';
  }
}
window.mavnavView = state;
placeCamera();
// The first frame is drawn synchronously so that the state is published as soon as the page is.
frame(performance.now());
