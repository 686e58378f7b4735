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

function solid(part, colour) {
  const geometry = geometryOf(part.shape);
  const material = new THREE.MeshLambertMaterial({ color: colour });
  const mesh = new THREE.Mesh(geometry, material);
  mesh.matrixAutoUpdate = false;
  const edges = new THREE.LineSegments(
    new THREE.EdgesGeometry(geometry, 30),
    new THREE.LineBasicMaterial({ color: 0x202020, transparent: true, opacity: 0.45 }),
  );
  mesh.add(edges);
  mesh.userData = { colour, name: part.name };
  if (part.pose) mesh.matrix.fromArray(part.pose);
  return mesh;
}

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
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: !softwareRendering() });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(0xf4f4f0);
    this.scene = new THREE.Scene();
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x707070, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(1500, -2000, 3000);
    this.scene.add(sun);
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
  }

  /// The parts: the robot's body and the tool (posed by `setPoses`), and the cell's static
  /// parts with their world poses.
  setScene(model) {
    this.moving.clear();
    this.statics.clear();
    this.movingMeshes = model.moving.map((p) => solid(p, ROLE_COLOURS[p.role || 'robot']));
    this.staticMeshes = model.statics.map((p) => solid(p, ROLE_COLOURS[p.role] || ROLE_COLOURS.obstacle));
    this.moving.add(...this.movingMeshes);
    this.statics.add(...this.staticMeshes);
    this.draw();
  }

  /// Frames the views on what is drawn (after the first poses), keeping each view's zoom.
  frame() {
    this.scene.updateMatrixWorld(true);
    const box = new THREE.Box3();
    for (const group of [this.moving, this.statics]) box.expandByObject(group);
    if (box.isEmpty()) return;
    box.expandByPoint(new THREE.Vector3(0, 0, 0));
    box.getCenter(this.centre);
    this.size = Math.max(box.getSize(new THREE.Vector3()).length(), 500);
    this.reset();
  }

  static paint(mesh, colliding) {
    mesh.material.color.setHex(colliding ? COLLIDING : mesh.userData.colour);
    mesh.material.emissive?.setHex(colliding ? 0x400000 : 0x000000);
  }

  /// The moving parts' world poses, the tool centre point's frame, and which parts collide.
  setPoses(poses, collidingMoving = [], collidingStatic = [], tcpPose = null) {
    if (!this.movingMeshes || poses.length !== this.movingMeshes.length) return;
    poses.forEach((m, i) => this.movingMeshes[i].matrix.fromArray(m));
    const hitMoving = new Set(collidingMoving);
    const hitStatic = new Set(collidingStatic);
    this.movingMeshes.forEach((mesh, i) => Viewer.paint(mesh, hitMoving.has(i)));
    this.staticMeshes.forEach((mesh, i) => Viewer.paint(mesh, hitStatic.has(i)));
    if (tcpPose) {
      this.tcp.matrix.fromArray(tcpPose);
      this.tcp.visible = true;
    }
    this.posed = true;
    this.draw();
  }

  /// The end effector's path, red where it collides.
  setPath(points, colliding = []) {
    if (this.path) {
      this.scene.remove(this.path);
      this.path.geometry.dispose();
    }
    this.path = null;
    if (points.length < 2) return this.draw();
    const positions = new Float32Array(points.length * 3);
    const colours = new Float32Array(points.length * 3);
    const normal = new THREE.Color(PATH);
    const red = new THREE.Color(COLLIDING);
    points.forEach((p, i) => {
      positions.set(p, i * 3);
      (colliding[i] ? red : normal).toArray(colours, i * 3);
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

  resize() {
    const { width, height } = this.container.getBoundingClientRect();
    if (width > 0 && height > 0) this.renderer.setSize(width, height, false);
    this.draw();
  }

  /// Asks for a frame.
  draw() {
    if (this.pending) return;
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
    const box = this.canvas.getBoundingClientRect();
    const renderer = this.renderer;
    renderer.setScissorTest(false);
    renderer.clear();
    renderer.setScissorTest(true);
    for (const name of this.visible()) {
      const view = this.views[name];
      const rect = view.element.getBoundingClientRect();
      const [x, y, w, h] = [rect.left - box.left, box.bottom - rect.bottom, rect.width, rect.height];
      if (w <= 0 || h <= 0) continue;
      renderer.setViewport(x, y, w, h);
      renderer.setScissor(x, y, w, h);
      if (name === '3d') {
        view.camera.aspect = w / h;
        view.camera.updateProjectionMatrix();
      } else {
        this.placeOrtho(view, w / h);
      }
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
