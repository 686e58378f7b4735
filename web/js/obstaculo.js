// Obstáculo (§7.2.2, Annex VIII.3): a definition file or a cell, its parts with their poses in
// their file and in the world (the thesis's "Dados do meio ambiente"), drawn in the views.
// A primitive's numbers are edited here; the server checks them and sends back the world poses
// and what to draw, so the change shows at once. Saving writes the .def files back.

import { attempt, fmt, get, navigation, param, post, rewriteUrl, say } from './api.js';
import { Viewer, viewKeys } from './viewer.js';

const $ = (id) => document.getElementById(id);
const DIMS = { box: ['x_mm', 'y_mm', 'z_mm'], cylinder: ['radius_mm', 'height_mm'], sphere: ['radius_mm'] };
const DEFAULTS = { box: { x_mm: 100, y_mm: 100, z_mm: 100 }, cylinder: { radius_mm: 50, height_mm: 200 }, sphere: { radius_mm: 50 } };
const escape = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

const opened = param('open');
rewriteUrl({ open: null });
navigation(param('session'));
const viewer = new Viewer($('views'));
const page = { view: null, primitives: [], arrows: 'pan' };
window.trajeto = { viewer, page };

/// The cell's tree, depth first in file order (the order of the server's parts): each node
/// with its depth, and for a primitive its index among the primitives.
function walk(cell) {
  const nodes = [];
  const primitives = [];
  const groups = [];
  const visit = (object, holder, index, path, depth) => {
    const name = path ? `${path}/${object.name}` : object.name;
    const node = { object, holder, index, name, depth };
    nodes.push(node);
    if (object.kind.primitive) {
      node.k = primitives.length;
      primitives.push(node);
    } else {
      groups.push(node);
      object.kind.group.forEach((child, i) => visit(child, object.kind.group, i, name, depth + 1));
    }
  };
  cell.objects.forEach((o, i) => visit(o.object, null, i, '', 0));
  return { nodes, primitives, groups };
}

const localInputs = (object, attribute) =>
  [...object.placement.xyz_mm, ...object.placement.rpy_deg]
    .map((v, i) => `<td><input ${attribute} data-local="${i}" type="number" step="any" value="${v}"></td>`)
    .join('');

function show(view) {
  page.view = view;
  const { nodes, primitives, groups } = walk(view.cell);
  page.primitives = primitives;
  page.groups = groups;
  $('path').value = view.path;
  $('summary').textContent = `${view.path}: ${primitives.length} primitivas em ${groups.length} grupos${view.cell.robot ? `, robô ${view.cell.robot}` : ''}`;
  viewer.setScene(view.scene);
  viewer.setPoses(view.scene.moving_poses);
  if (!page.framed) {
    page.framed = true;
    viewer.frame();
  }
  // The same tree again (an edited number): only the world poses change, and the field being
  // typed in keeps its focus.
  const key = nodes.map((node) => `${node.depth}:${node.name}`).join('|');
  page.nodes = nodes;
  if (key === page.key) {
    view.environment.parts.forEach((part, k) => {
      [...part.world.xyz_mm, ...part.world.rpy_deg].forEach((v, i) => {
        const cell = document.querySelector(`[data-testid="world-${k}-${i}"]`);
        if (cell) cell.textContent = fmt(Number(v), 2);
      });
    });
    return;
  }
  page.key = key;
  const indent = (depth) => `padding-left: ${4 + depth * 12}px`;
  $('parts').tBodies[0].innerHTML = nodes
    .map((node, n) => {
      const object = node.object;
      if (!object.kind.primitive) {
        return `<tr><td class="name" colspan="2" style="${indent(node.depth)}">▾ <b>${escape(object.name)}</b> <span class="kind">grupo</span></td><td colspan="7"></td></tr>
          <tr><td class="name" style="${indent(node.depth)}">arquivo</td><td></td>${localInputs(object, `data-n="${n}"`)}<td></td></tr>`;
      }
      const part = view.environment.parts[node.k];
      const shape = object.kind.primitive;
      const kind = Object.keys(shape)[0];
      const dims = DIMS[kind].map((d) => `<input data-k="${node.k}" data-dim="${d}" type="number" step="any" value="${shape[kind][d]}" title="${d}">`).join('');
      const world = [...part.world.xyz_mm, ...part.world.rpy_deg].map((v) => fmt(Number(v), 2));
      return `<tr><td class="name" colspan="2" style="${indent(node.depth)}"><b>${escape(object.name)}</b> <span class="kind">${kind} · ${escape(part.file)}</span></td>
          <td colspan="6" class="name">${dims}</td><td><button data-remove="${node.k}" title="remover">×</button></td></tr>
        <tr><td class="name" style="${indent(node.depth)}">arquivo</td><td></td>${localInputs(object, `data-k="${node.k}"`)}<td></td></tr>
        <tr><td class="name" style="${indent(node.depth)}">mundo</td><td></td>${world.map((v, i) => `<td data-testid="world-${node.k}-${i}">${v}</td>`).join('')}<td></td></tr>`;
    })
    .join('');
  $('add-parent').innerHTML = ['(nova no topo)', ...groups.map((g) => g.name)].map((n, i) => `<option value="${i - 1}">${escape(n)}</option>`).join('');
  $('status').textContent = `${view.path} · ${primitives.length} primitivas`;
}

const openScene = (path) => attempt(async () => show(await post('/api/scene/open', { path })));

/// Sends the edited scene; the server answers with the world poses and the drawing.
let pending = null;
function update() {
  clearTimeout(pending);
  pending = setTimeout(() => attempt(async () => {
    show(await post('/api/scene/view', { path: page.view.path, cell: page.view.cell }));
    say('');
  }), 120);
}

$('parts').addEventListener('input', (e) => {
  const { k, n } = e.target.dataset;
  if ((k === undefined && n === undefined) || e.target.value === '' || !Number.isFinite(Number(e.target.value))) return;
  const object = n !== undefined ? page.nodes[Number(n)].object : page.primitives[Number(k)].object;
  const value = Number(e.target.value);
  if (e.target.dataset.local !== undefined) {
    const i = Number(e.target.dataset.local);
    if (i < 3) object.placement.xyz_mm[i] = value;
    else object.placement.rpy_deg[i - 3] = value;
  } else {
    const shape = object.kind.primitive;
    shape[Object.keys(shape)[0]][e.target.dataset.dim] = value;
  }
  update();
});
$('parts').addEventListener('click', (e) => {
  const k = e.target.dataset.remove;
  if (k === undefined) return;
  const prim = page.primitives[Number(k)];
  if (prim.holder) prim.holder.splice(prim.index, 1);
  else page.view.cell.objects.splice(prim.index, 1);
  update();
});
$('add').onclick = () => {
  if (!page.view) return say('abra um arquivo primeiro', true);
  const kind = $('add-kind').value;
  const object = {
    name: $('add-name').value || 'Nova',
    placement: { xyz_mm: [0, 0, 0], rpy_deg: [0, 0, 0] },
    kind: { primitive: { [kind]: { ...DEFAULTS[kind] } } },
    provenance: { file: '', line: 0, def_name: null },
  };
  const parent = Number($('add-parent').value);
  if (parent >= 0) page.groups[parent].object.kind.group.push(object);
  else page.view.cell.objects.push({ role: 'obstacle', object, mount: [0, 0, 0, 0, 0, 0] });
  update();
};
$('open').onclick = () => openScene($('path').value.trim());
$('save').onclick = () =>
  attempt(async () => {
    const saved = await post('/api/scene/save', { path: page.view.path, cell: page.view.cell });
    say(`salvo: ${saved.files.join(', ')}`);
  });

document.addEventListener('keydown', (e) => {
  const typing = ['INPUT', 'SELECT', 'TEXTAREA'].includes(document.activeElement?.tagName);
  if ((typing && !/^F[1-7]$/.test(e.key)) || e.ctrlKey || e.altKey || e.metaKey) return;
  if (viewKeys(viewer, e, page)) e.preventDefault();
});

get('/api/files').then((files) => {
  $('scene-files').innerHTML = files.filter((f) => f.kind === 'cell' || f.kind === 'definition').map((f) => `<option value="${f.path}">`).join('');
});
openScene(opened || 'examples/cells/simulation3.toml');
