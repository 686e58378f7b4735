// The views of Simula and Obstáculo: a 3D perspective view and the thesis's plan, front
// ("face") and left views, laid out as Table VII.1's F1–F7. The page composes nothing: every
// pose arrives from the server as a world 4×4 matrix (column-major) and is drawn as it is.

import * as THREE from 'three';
import { OrbitControls } from '../vendor/three/examples/jsm/controls/OrbitControls.js';

export const ROLE_COLOURS = {
  robot: 0xe0a040,
  tool: 0x30b0c0,
  panel: 0x6080b0,
  module: 0x60a060,
  obstacle: 0x909090,
  mobile_base: 0x906040,
};
const COLLIDING = 0xe02020;
const PATH = 0xd040d0;

// Table VII.1: where each orthographic view sits in the 2×2 grid (row, column); the cell the
// thesis leaves free in all seven (top right) holds the 3D view, and the layouts of two views
// leave the bottom left empty, as the thesis's do.
export const LAYOUTS = {
  1: { plan: [1, 1], front: [2, 1], left: [2, 2] },
  2: { front: [1, 1], plan: [2, 2] },
  3: { front: [1, 1], left: [2, 2] },
  4: { plan: [1, 1], left: [2, 2] },
  5: { plan: [1, 1], front: [2, 2] },
  6: { left: [1, 1], front: [2, 2] },
  7: { left: [1, 1], plan: [2, 2] },
};

// Table VII.6: PageUp goes Face > Planta > Esquerda (then the 3D view), PageDown backwards.
const CYCLE = ['front', 'plan', 'left', '3d'];

// How each orthographic view looks (README's conventions): its direction and screen-up.
const ORTHO = {
  plan: { dir: new THREE.Vector3(0, 0, -1), up: new THREE.Vector3(0, 1, 0) },
  front: { dir: new THREE.Vector3(1, 0, 0), up: new THREE.Vector3(0, 0, 1) },
  left: { dir: new THREE.Vector3(0, -1, 0), up: new THREE.Vector3(0, 0, 1) },
};

function geometryOf(shape) {
  if (shape.sphere) return new THREE.SphereGeometry(shape.sphere.radius_mm, 24, 16);
  if (shape.cylinder) {
    const { radius_mm: r, height_mm: h } = shape.cylinder;
    const height = Math.max(h, 0.5);
    // three's cylinder is centred on its axis along y; ours starts at its base, along +z.
    return new THREE.CylinderGeometry(r, r, height, 32).rotateX(Math.PI / 2).translate(0, 0, height / 2);
  }
  const { x_mm: x, y_mm: y, z_mm: z } = shape.box;
  return new THREE.BoxGeometry(Math.max(x, 0.5), Math.max(y, 0.5), Math.max(z, 0.5)).translate(x / 2, y / 2, z / 2);
}

/// How many parts one draw call carries: their poses and colours are uniform arrays of its
/// shaders (32 mat4 and 32 vec3 fit WebGL 2's least vertex uniform space with three's own).
const BATCH = 32;

// The solids' light, worked out per vertex (a software renderer spends most of a frame
// shading pixels, and per-pixel lighting of flat faces looks the same): a sky light from +Y
// (white above, grey below) and a sun from (1500, −2000, 3000), as three's hemisphere light
// (1.6) and directional light (1.4) over a Lambert surface had it.
const LIGHT = `
  vec3 worldNormal = normalize(mat3(partPoses[int(part)]) * normal);
  vec3 light = 0.509 * mix(vec3(0.162), vec3(1.0), 0.5 * worldNormal.y + 0.5)
    + 0.446 * max(dot(worldNormal, normalize(vec3(1500.0, -2000.0, 3000.0))), 0.0);
  vColor = vec4(partColours[int(part)] * light, 1.0);`;

/// A material whose vertices are placed by their part's pose (attribute `part` indexes the
/// uniform arrays): the solids', lit and coloured by part, or the edges'.
function perPart(uniforms) {
  const solid = 'partColours' in uniforms;
  const material = solid
    ? new THREE.MeshBasicMaterial({ vertexColors: true })
    : new THREE.LineBasicMaterial({ color: 0x202020, transparent: true, opacity: 0.45 });
  material.onBeforeCompile = (shader) => {
    Object.assign(shader.uniforms, uniforms);
    const declarations = `attribute float part;\nuniform mat4 partPoses[${BATCH}];\n${solid ? `uniform vec3 partColours[${BATCH}];\n` : ''}`;
    let text = shader.vertexShader
      .replace('#include <common>', `#include <common>\n${declarations}`)
      .replace('#include <begin_vertex>', '#include <begin_vertex>\ntransformed = (partPoses[int(part)] * vec4(transformed, 1.0)).xyz;');
    if (solid) text = text.replace('#include <color_vertex>', LIGHT);
    shader.vertexShader = text;
  };
  material.customProgramCacheKey = () => (solid ? 'parts-solid' : 'parts-edges');
  return material;
}

/// `geometries` as one, each vertex tagged with the index of the geometry it came from.
function merged(geometries, indexed) {
  const out = new THREE.BufferGeometry();
  const vertices = geometries.reduce((n, g) => n + g.attributes.position.count, 0);
  const position = new Float32Array(vertices * 3);
  const normal = indexed ? new Float32Array(vertices * 3) : null;
  const part = new Float32Array(vertices);
  const index = [];
  let at = 0;
  geometries.forEach((g, k) => {
    const count = g.attributes.position.count;
    position.set(g.attributes.position.array, at * 3);
    if (normal) normal.set(g.attributes.normal.array, at * 3);
    part.fill(k, at, at + count);
    if (indexed) for (const i of g.index.array) index.push(i + at);
    at += count;
  });
  out.setAttribute('position', new THREE.BufferAttribute(position, 3));
  if (normal) out.setAttribute('normal', new THREE.BufferAttribute(normal, 3));
  out.setAttribute('part', new THREE.BufferAttribute(part, 1));
  if (indexed) out.setIndex(index);
  return out;
}

/// Up to BATCH parts drawn in two draw calls (the solids, their edges) whatever their number:
/// each part keeps its own pose and colour, set without touching the geometry.
class PartBatch {
  constructor(parts, colours) {
    this.poses = { value: new Float32Array(BATCH * 16) };
    this.colours = { value: new Float32Array(BATCH * 3) };
    this.base = colours;
    this.hit = colours.map(() => false);
    const geometries = parts.map((p) => geometryOf(p.shape));
    this.boxes = geometries.map((g) => (g.computeBoundingBox(), g.boundingBox));
    const solids = new THREE.Mesh(
      merged(geometries, true),
      perPart({ partPoses: this.poses, partColours: this.colours }),
    );
    const edges = new THREE.LineSegments(
      merged(geometries.map((g) => new THREE.EdgesGeometry(g, 30)), false),
      perPart({ partPoses: this.poses }),
    );
    // The shaders move the vertices: three's bounds of the geometry say nothing of where they are.
    solids.frustumCulled = edges.frustumCulled = false;
    this.objects = [solids, edges];
    this.edges = edges;
    parts.forEach((p, i) => this.pose(i, p.pose || new THREE.Matrix4().elements));
    colours.forEach((_, i) => this.paint(i, false));
    for (const g of geometries) g.dispose();
  }

  pose(i, matrix) {
    this.poses.value.set(matrix, i * 16);
  }

  paint(i, colliding) {
    this.hit[i] = colliding;
    new THREE.Color(colliding ? COLLIDING : this.base[i]).toArray(this.colours.value, i * 3);
  }

  /// Part `i`'s world bounds, as it is posed.
  box(i) {
    return this.boxes[i].clone().applyMatrix4(new THREE.Matrix4().fromArray(this.poses.value, i * 16));
  }

  dispose() {
    for (const o of this.objects) {
      o.geometry.dispose();
      o.material.dispose();
    }
  }
}

/// Parts in batches of BATCH, addressed by their index among `parts`.
class Parts {
  constructor(parts, colourOf) {
    this.count = parts.length;
    this.batches = [];
    for (let start = 0; start < parts.length; start += BATCH) {
      const slice = parts.slice(start, start + BATCH);
      this.batches.push(new PartBatch(slice, slice.map(colourOf)));
    }
    this.group = new THREE.Group();
    for (const b of this.batches) this.group.add(...b.objects);
  }

  at(i) {
    return [this.batches[Math.floor(i / BATCH)], i % BATCH];
  }

  pose(i, matrix) {
    const [batch, k] = this.at(i);
    batch.pose(k, matrix);
  }

  /// Paints the parts in `hit` (a Set of indices) red and the others in their colour.
  paint(hit) {
    for (let i = 0; i < this.count; i++) {
      const [batch, k] = this.at(i);
      if (batch.hit[k] !== hit.has(i)) batch.paint(k, hit.has(i));
    }
  }

  showEdges(on) {
    for (const b of this.batches) b.edges.visible = on;
  }

  /// Part `i`'s pose as the shaders have it (a column-major 4×4).
  poseOf(i) {
    const [batch, k] = this.at(i);
    return [...batch.poses.value.subarray(k * 16, k * 16 + 16)];
  }

  expand(box) {
    for (let i = 0; i < this.count; i++) {
      const [batch, k] = this.at(i);
      box.union(batch.box(k));
    }
  }

  dispose() {
    for (const b of this.batches) b.dispose();
  }
}

/// How far, mm, the drawn path may stray from the trace: far below a pixel at the zooms the
/// views are used at. A long trajectory's path falls from thousands of segments to hundreds,
/// and each segment costs a software renderer about what a triangle of a solid does.
const PATH_TOLERANCE_MM = 0.2;

/// Distance, mm, from point `p` to the segment `a`–`b` (each `[x, y, z]`).
function distanceToSegment(p, a, b) {
  const ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
  const length2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
  const t = length2 > 0 ? Math.min(1, Math.max(0, (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / length2)) : 0;
  return Math.hypot(ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]);
}

/// The indices of the trace's points the path is drawn through: Douglas–Peucker within
/// `tolerance` on each run of points that collide alike, whose ends are always kept.
function pathPoints(points, colliding, tolerance) {
  const keep = new Uint8Array(points.length);
  const stack = [];
  let start = 0;
  for (let i = 1; i <= points.length; i++) {
    if (i < points.length && Boolean(colliding[i]) === Boolean(colliding[start])) continue;
    stack.push([start, i - 1]);
    start = i;
  }
  while (stack.length) {
    const [a, b] = stack.pop();
    keep[a] = keep[b] = 1;
    let far = -1;
    let worst = tolerance;
    for (let i = a + 1; i < b; i++) {
      const d = distanceToSegment(points[i], points[a], points[b]);
      if (d > worst) [far, worst] = [i, d];
    }
    if (far >= 0) stack.push([a, far], [far, b]);
  }
  return [...keep.keys()].filter((i) => keep[i]);
}

/// The share of the resolution a software renderer draws at while the trajectory plays: 3/4
/// of the side, 56 % of the pixels: 26 → 44 frames/s of playback here (BENCHMARKS.md).
const SOFTWARE_PLAYING_RATIO = 0.75;

/// True when WebGL runs on the CPU (SwiftShader, llvmpipe): multisampling there costs more
/// than it is worth.
function softwareRendering() {
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
  const renderer = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  gl?.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(renderer);
}

export class Viewer {
  constructor(container) {
    this.container = container;
    this.canvas = container.querySelector('canvas');
    this.software = softwareRendering();
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: !this.software });
    this.pixelRatio = Math.min(window.devicePixelRatio, 2);
    this.renderer.setPixelRatio(this.pixelRatio);
    this.renderer.setClearColor(0xf4f4f0);
    this.scene = new THREE.Scene();
    const grid = new THREE.GridHelper(4000, 20, 0xb0b0a8, 0xd8d8d0);
    grid.rotateX(Math.PI / 2);
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(300));
    this.moving = new THREE.Group();
    this.statics = new THREE.Group();
    this.scene.add(this.moving, this.statics);
    this.tcp = new THREE.AxesHelper(160);
    this.tcp.matrixAutoUpdate = false;
    this.tcp.visible = false;
    this.scene.add(this.tcp);
    this.path = null;
    this.centre = new THREE.Vector3(400, 0, 700);
    this.size = 2200;
    this.views = {};
    for (const element of container.querySelectorAll('.view')) {
      const name = element.dataset.view;
      this.views[name] = { name, element, zoom: 1, pan: [0, 0], turn: new THREE.Quaternion() };
      element.addEventListener('pointerdown', () => this.activate(name));
    }
    const perspective = new THREE.PerspectiveCamera(40, 1, 10, 50000);
    perspective.up.set(0, 0, 1);
    this.views['3d'].camera = perspective;
    this.controls = new OrbitControls(perspective, this.views['3d'].element);
    this.controls.addEventListener('change', () => this.draw());
    for (const name of Object.keys(ORTHO)) {
      this.views[name].camera = new THREE.OrthographicCamera(-1, 1, 1, -1, -50000, 50000);
    }
    this.layout = 1;
    this.active = 'front';
    this.frames = [];
    new ResizeObserver(() => this.resize()).observe(container);
    this.setLayout(1);
    this.reset();
    this.warmUp();
  }

  /// Has the shaders of what the views draw compiled while the page waits for its scene (a
  /// software renderer takes a good part of the first frame to compile them otherwise). The
  /// stand-ins are kept: the compiled programs live as long as a material uses them.
  warmUp() {
    const line = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3(1, 0, 0)]);
    line.setAttribute('color', new THREE.Float32BufferAttribute([0, 0, 0, 1, 1, 1], 3));
    this.standIns = new THREE.Group();
    this.standIns.add(new Parts([{ shape: { box: { x_mm: 1, y_mm: 1, z_mm: 1 } } }], () => 0).group);
    this.standIns.add(new THREE.Line(line, new THREE.LineBasicMaterial({ vertexColors: true })));
    this.renderer.compileAsync(this.standIns, this.views['3d'].camera, this.scene);
  }

  /// The parts: the robot's body and the tool (posed by `setPoses`), and the cell's static
  /// parts with their world poses.
  setScene(model) {
    for (const parts of [this.movingParts, this.staticParts]) parts?.dispose();
    this.moving.clear();
    this.statics.clear();
    this.movingParts = new Parts(model.moving, (p) => ROLE_COLOURS[p.role || 'robot']);
    this.staticParts = new Parts(model.statics, (p) => ROLE_COLOURS[p.role] || ROLE_COLOURS.obstacle);
    this.moving.add(this.movingParts.group);
    this.statics.add(this.staticParts.group);
    // No frame until the parts have their poses: one drawn before would show the robot's
    // parts heaped at the origin, and hold up the state that poses them by its own frame.
    this.posed = this.movingParts.count === 0;
    this.draw();
  }

  /// Frames the views on what is drawn (after the first poses), keeping each view's zoom.
  frame() {
    const box = new THREE.Box3();
    this.movingParts?.expand(box);
    this.staticParts?.expand(box);
    if (box.isEmpty()) return;
    box.expandByPoint(new THREE.Vector3(0, 0, 0));
    box.getCenter(this.centre);
    this.size = Math.max(box.getSize(new THREE.Vector3()).length(), 500);
    this.reset();
  }

  /// The moving parts' world poses, the tool centre point's frame, and which parts collide.
  setPoses(poses, collidingMoving = [], collidingStatic = [], tcpPose = null) {
    if (!this.movingParts || poses.length !== this.movingParts.count) return;
    poses.forEach((m, i) => this.movingParts.pose(i, m));
    this.movingParts.paint(new Set(collidingMoving));
    this.staticParts.paint(new Set(collidingStatic));
    if (tcpPose) {
      this.tcp.matrix.fromArray(tcpPose);
      this.tcp.visible = true;
    }
    this.posed = true;
    this.draw();
  }

  /// While the trajectory plays, the orthographic views leave the parts' edges out (a software
  /// renderer draws a frame in two thirds of the time without them); the 3D view keeps them.
  /// A software renderer also draws at SOFTWARE_PLAYING_RATIO of the resolution while playing
  /// (its cost is mostly per pixel): the views are sharp again as soon as the playback stops.
  setPlaying(playing) {
    if (this.playing === playing) return;
    this.playing = playing;
    if (this.software) {
      this.renderer.setPixelRatio(this.pixelRatio * (playing ? SOFTWARE_PLAYING_RATIO : 1));
      this.resize();
    }
    this.draw();
  }

  /// Moving part `i`'s pose as it is drawn (column-major 4×4), for the tests.
  drawnPose(i) {
    return this.movingParts.poseOf(i);
  }

  /// The end effector's path, red where it collides.
  setPath(points, colliding = []) {
    if (this.path) {
      this.scene.remove(this.path);
      this.path.geometry.dispose();
    }
    this.path = null;
    if (points.length < 2) return this.draw();
    const kept = pathPoints(points, colliding, PATH_TOLERANCE_MM);
    const positions = new Float32Array(kept.length * 3);
    const colours = new Float32Array(kept.length * 3);
    const normal = new THREE.Color(PATH);
    const red = new THREE.Color(COLLIDING);
    kept.forEach((k, i) => {
      positions.set(points[k], i * 3);
      (colliding[k] ? red : normal).toArray(colours, i * 3);
    });
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    this.path = new THREE.Line(geometry, new THREE.LineBasicMaterial({ vertexColors: true }));
    this.scene.add(this.path);
    this.draw();
  }

  /// Layout F1…F7.
  setLayout(n) {
    this.layout = n;
    const places = { ...LAYOUTS[n], '3d': [1, 2] };
    for (const [name, view] of Object.entries(this.views)) {
      const place = places[name];
      view.element.hidden = !place;
      if (place) view.element.style.gridArea = `${place[0]} / ${place[1]}`;
    }
    if (!places[this.active]) this.activate(Object.keys(LAYOUTS[n])[0]);
    this.resize();
  }

  visible() {
    return CYCLE.filter((v) => !this.views[v].element.hidden);
  }

  activate(name) {
    this.active = name;
    for (const view of Object.values(this.views)) view.element.classList.toggle('active', view.name === name);
  }

  /// PageUp (+1) / PageDown (−1).
  cycle(step) {
    const shown = this.visible();
    const at = shown.indexOf(this.active);
    this.activate(shown[(at + step + shown.length) % shown.length]);
  }

  /// Zooms the active view by `factor`.
  zoom(factor) {
    const view = this.views[this.active];
    if (view.name === '3d') {
      const camera = view.camera;
      const offset = camera.position.clone().sub(this.controls.target).multiplyScalar(1 / factor);
      camera.position.copy(this.controls.target).add(offset);
      this.controls.update();
    } else {
      view.zoom *= factor;
      this.draw();
    }
  }

  /// Pans the active view by a fraction of its height, in screen directions.
  pan(dx, dy) {
    const view = this.views[this.active];
    if (view.name === '3d') {
      const camera = view.camera;
      const distance = camera.position.distanceTo(this.controls.target);
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
      const shift = right.multiplyScalar(-dx * distance * 0.5).add(up.multiplyScalar(-dy * distance * 0.5));
      camera.position.add(shift);
      this.controls.target.add(shift);
      this.controls.update();
    } else {
      const height = this.size / view.zoom;
      view.pan[0] -= dx * height * 0.5;
      view.pan[1] -= dy * height * 0.5;
      this.draw();
    }
  }

  /// The active view's screen-right direction in the world.
  right() {
    const view = this.views[this.active];
    if (view.name === '3d') return new THREE.Vector3().setFromMatrixColumn(view.camera.matrix, 0);
    const { dir, up } = ORTHO[view.name];
    return dir.clone().cross(up).applyQuaternion(view.turn).normalize();
  }

  /// Turns the active view's scene by `deg` about `axis` (a world direction).
  rotate(axis, deg) {
    const view = this.views[this.active];
    const turn = new THREE.Quaternion().setFromAxisAngle(axis.clone().normalize(), THREE.MathUtils.degToRad(deg));
    if (view.name === '3d') {
      const camera = view.camera;
      const offset = camera.position.clone().sub(this.controls.target).applyQuaternion(turn);
      camera.position.copy(this.controls.target).add(offset);
      this.controls.update();
    } else {
      view.turn.premultiply(turn);
      this.draw();
    }
  }

  /// The active view back to its start (orientation 0 0 0), or every view.
  reset(all = true) {
    const names = all ? Object.keys(this.views) : [this.active];
    for (const name of names) {
      const view = this.views[name];
      Object.assign(view, { zoom: 1, pan: [0, 0], turn: new THREE.Quaternion() });
      if (name === '3d') {
        const d = this.size * 1.1;
        view.camera.position.copy(this.centre).add(new THREE.Vector3(d * 0.9, -d * 1.2, d * 0.6));
        this.controls.target.copy(this.centre);
        this.controls.update();
      }
    }
    this.draw();
  }

  /// Takes the canvas and the views' sizes from the page (once per change of size or layout:
  /// reading them in every frame would make the browser lay the page out in every frame).
  resize() {
    const box = this.container.getBoundingClientRect();
    if (box.width > 0 && box.height > 0) this.renderer.setSize(box.width, box.height, false);
    for (const view of Object.values(this.views)) {
      const rect = view.element.getBoundingClientRect();
      view.rect = [rect.left - box.left, box.bottom - rect.bottom, rect.width, rect.height];
    }
    this.draw();
  }

  /// Asks for a frame.
  draw() {
    if (this.pending || this.posed === false) return;
    this.pending = true;
    requestAnimationFrame((t) => {
      this.pending = false;
      this.render();
      this.frames.push(t);
      if (this.frames.length > 2000) this.frames.splice(0, 1000);
    });
  }

  placeOrtho(view, aspect) {
    const { dir, up } = ORTHO[view.name];
    const direction = dir.clone().applyQuaternion(view.turn);
    const screenUp = up.clone().applyQuaternion(view.turn);
    const right = direction.clone().cross(screenUp).normalize();
    const target = this.centre.clone().addScaledVector(right, view.pan[0]).addScaledVector(screenUp, view.pan[1]);
    const camera = view.camera;
    camera.position.copy(target).addScaledVector(direction, -this.size * 2);
    camera.up.copy(screenUp);
    camera.lookAt(target);
    const half = (this.size * 0.5) / view.zoom;
    Object.assign(camera, { left: -half * aspect, right: half * aspect, top: half, bottom: -half });
    camera.updateProjectionMatrix();
  }

  render() {
    const renderer = this.renderer;
    renderer.setScissorTest(false);
    renderer.clear();
    renderer.setScissorTest(true);
    for (const name of this.visible()) {
      const view = this.views[name];
      const [x, y, w, h] = view.rect;
      if (w <= 0 || h <= 0) continue;
      renderer.setViewport(x, y, w, h);
      renderer.setScissor(x, y, w, h);
      if (name === '3d') {
        view.camera.aspect = w / h;
        view.camera.updateProjectionMatrix();
      } else {
        this.placeOrtho(view, w / h);
      }
      const edges = name === '3d' || !this.playing;
      for (const parts of [this.movingParts, this.staticParts]) parts?.showEdges(edges);
      renderer.render(this.scene, view.camera);
    }
    // When the robot was first drawn, ms from the page's start (the load benchmark reads it).
    if (this.posed && this.drawnAt === undefined) this.drawnAt = performance.now();
  }
}

/// The F1–F7, PageUp/PageDown, +/−, arrows, B/N/H/J and P keys of Tables VII.1, VII.3, VII.5
/// and VII.6 on `viewer`; returns true when the key was one of them. The arrows pan (B), turn
/// the point of view (N), or turn the scene about Z (H) or Y (J) with ←→ and about X with ↑↓.
export function viewKeys(viewer, event, state) {
  const fn = /^F([1-7])$/.exec(event.key);
  if (fn) {
    viewer.setLayout(Number(fn[1]));
    return true;
  }
  const modes = { b: 'pan', n: 'rotate', h: 'z', j: 'y' };
  const mode = modes[event.key.toLowerCase()];
  if (mode) {
    state.arrows = mode;
    return true;
  }
  switch (event.key) {
    case 'PageUp':
      viewer.cycle(1);
      return true;
    case 'PageDown':
      viewer.cycle(-1);
      return true;
    case '+':
    case '=':
      viewer.zoom(1.25);
      return true;
    case '-':
      viewer.zoom(0.8);
      return true;
    case 'p':
    case 'P':
      viewer.reset(false);
      return true;
  }
  const arrows = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
  const move = arrows[event.key];
  if (!move) return false;
  const axes = { x: new THREE.Vector3(1, 0, 0), y: new THREE.Vector3(0, 1, 0), z: new THREE.Vector3(0, 0, 1) };
  const [h, v] = move;
  switch (state.arrows) {
    case 'rotate':
      if (h) viewer.rotate(axes.z, h * 10);
      else viewer.rotate(viewer.right(), v * 10);
      break;
    case 'z':
    case 'y':
      if (h) viewer.rotate(axes[state.arrows], h * 10);
      else viewer.rotate(axes.x, v * 10);
      break;
    default:
      viewer.pan(h * 0.1, v * 0.1);
  }
  return true;
}
