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

/// Every primitive of the cell, depth first in file order (the order of the server's parts),
/// with the array that holds it; and every group, for adding to.
function walk(cell) {
  const primitives = [];
  const groups = [];
  const visit = (object, holder, index, path) => {
    const name = path ? `${path}/${object.name}` : object.name;
    if (object.kind.primitive) primitives.push({ object, holder, index, name });
    else {
      groups.push({ object, name });
      object.kind.group.forEach((child, i) => visit(child, object.kind.group, i, name));
    }
  };
  cell.objects.forEach((o, i) => visit(o.object, null, i, ''));
  return { primitives, groups };
}

function show(view) {
  page.view = view;
  const { primitives, groups } = walk(view.cell);
  page.primitives = primitives;
  $('path').value = view.path;
  $('summary').textContent = `${view.path}: ${primitives.length} primitivas${view.cell.robot ? `, robô ${view.cell.robot}` : ''}`;
  viewer.setScene(view.scene);
  viewer.setPoses(view.scene.moving_poses);
  if (!page.framed) {
    page.framed = true;
    viewer.frame();
  }
  $('parts').tBodies[0].innerHTML = view.environment.parts
    .map((part, k) => {
      const prim = primitives[k];
      const shape = prim?.object.kind.primitive;
      const kind = shape ? Object.keys(shape)[0] : part.kind;
      const local = [...prim.object.placement.xyz_mm, ...prim.object.placement.rpy_deg];
      const dims = DIMS[kind].map((d) => `<input data-k="${k}" data-dim="${d}" type="number" step="any" value="${shape[kind][d]}" title="${d}">`).join('');
      const world = [...part.world.xyz_mm, ...part.world.rpy_deg].map((v) => fmt(Number(v), 2));
      return `<tr><td class="name" colspan="2"><b>${escape(part.path)}</b> <span class="kind">${kind} · ${escape(part.file)}</span></td>
          <td colspan="6" class="name">${dims}</td><td><button data-remove="${k}" title="remover">×</button></td></tr>
        <tr><td class="name">arquivo</td><td></td>${local.map((v, i) => `<td><input data-k="${k}" data-local="${i}" type="number" step="any" value="${v}"></td>`).join('')}<td></td></tr>
        <tr><td class="name">mundo</td><td></td>${world.map((v, i) => `<td data-testid="world-${k}-${i}">${v}</td>`).join('')}<td></td></tr>`;
    })
    .join('');
  $('add-parent').innerHTML = ['(nova no topo)', ...groups.map((g) => g.name)].map((n, i) => `<option value="${i - 1}">${escape(n)}</option>`).join('');
  page.groups = groups;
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
  const k = e.target.dataset.k;
  if (k === undefined || e.target.value === '' || !Number.isFinite(Number(e.target.value))) return;
  const prim = page.primitives[Number(k)];
  const value = Number(e.target.value);
  if (e.target.dataset.local !== undefined) {
    const i = Number(e.target.dataset.local);
    if (i < 3) prim.object.placement.xyz_mm[i] = value;
    else prim.object.placement.rpy_deg[i - 3] = value;
  } else {
    const shape = prim.object.kind.primitive;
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
