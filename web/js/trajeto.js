// Trajeto (§7.2.1, Annex VIII.1): a task program edited as a table of segments and its
// parameters, loaded from and saved to its TOML file, planned by the server with live
// progress; the Annex X report, the plots, and the result opened in Simula. Also the via
// points' interpolation and filters, and joining trajectories.

import { attempt, connect, fmt, get, navigation, param, post, say, tabSession } from './api.js';
import { JointPlot, TracePlot } from './plots.js';

const $ = (id) => document.getElementById(id);
const AXES = ['x', 'y', 'z', 'ψ', 'θ', 'φ'];
const PARAMETERS = [
  ['divisions', 'divisões m', 30],
  ['position_tolerance_mm', 'erro de posição mm', 0.5],
  ['orientation_tolerance_deg', 'erro de orientação °', 0.1],
  ['max_iterations', 'iterações N', 100],
  ['max_step_deg', 'passo máximo ° (inf: sem limite)', 5],
];
const escape = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

const open = param('open');
const id = await tabSession();
navigation(id);
$('to-simula').href = `simula.html?session=${id}`;
const plots = { joints: new JointPlot($('plot-joints')), xy: new TracePlot($('plot-xy'), 'xy'), xz: new TracePlot($('plot-xz'), 'xz'), yz: new TracePlot($('plot-yz'), 'yz') };

/// A new task: the Manutec from home, two straight segments (Table 5.2's first target, then
/// back towards the start).
function blankTask() {
  return {
    robot: 'manutec-r3',
    start_deg: [0, 0, 0, 0, 0, 0],
    parameters: {},
    segment: [
      { to: [950, -250, 1430, 0, 25, 30], path: 'linear' },
      { to: [700, 0, 1400, 0, 0, 0], path: 'linear' },
    ],
  };
}

let task = blankTask();

function number(value) {
  const v = String(value).trim();
  return ['inf', '-inf', 'nan'].includes(v) ? v : Number(v);
}

const pathKind = (path) => (typeof path === 'string' ? path : Object.keys(path)[0]);

function optionsHtml(path) {
  const kind = pathKind(path);
  const body = typeof path === 'string' ? {} : path[kind];
  const select = (name, values, current) =>
    `<select data-opt="${name}">${values.map((v) => `<option ${v === current ? 'selected' : ''}>${v}</option>`).join('')}</select>`;
  const point = (name, p = [0, 0, 0]) => p.map((v, i) => `<input data-opt="${name}${i}" type="number" step="any" value="${v}">`).join('');
  switch (kind) {
    case 'semicircle':
      return select('plane', ['xy', 'xz', 'yz'], body.plane) + select('direction', ['+', '-'], body.direction);
    case 'arc':
      return `via ${point('via', body.via)}`;
    case 'circle':
      return `centro ${point('centre', body.centre)}${select('plane', ['xy', 'xz', 'yz'], body.plane)}${select('direction', ['+', '-'], body.direction)}`;
    default:
      return '';
  }
}

function render() {
  $('robot').value = task.robot;
  $('cell').value = task.cell || '';
  $('start').innerHTML = task.start_deg.map((v) => `<input type="number" step="any" value="${v}">`).join('');
  const p = task.parameters || {};
  $('parameters').innerHTML =
    PARAMETERS.map(([key, label, d]) => `<label>${label} <input data-key="${key}" value="${p[key] ?? d}"></label>`).join(' ') +
    ` <label>orientação <select data-key="orientation">${['slerp', 'nsa-linear'].map((o) => `<option ${o === (p.orientation || 'slerp') ? 'selected' : ''}>${o}</option>`).join('')}</select></label>` +
    ` <label>inalcançável <select data-key="unreachable">${['stop', 'continue'].map((o) => `<option ${o === (p.unreachable || 'stop') ? 'selected' : ''}>${o}</option>`).join('')}</select></label>`;
  $('segments').tBodies[0].innerHTML = task.segment
    .map((s, i) => {
      const kind = pathKind(s.path);
      return `<tr data-row="${i}"><td>${i + 1}</td>${s.to.map((v) => `<td><input data-to type="number" step="any" value="${v}"></td>`).join('')}
        <td><select data-kind>${['linear', 'semicircle', 'arc', 'circle'].map((k) => `<option ${k === kind ? 'selected' : ''}>${k}</option>`).join('')}</select></td>
        <td class="name">${optionsHtml(s.path)}</td>
        <td><input data-divisions type="number" min="1" value="${s.divisions ?? ''}" placeholder="—"></td>
        <td><button data-remove>×</button></td></tr>`;
    })
    .join('');
}

/// The task as the form shows it.
function read() {
  const out = { ...task, robot: $('robot').value.trim(), start_deg: [...$('start').querySelectorAll('input')].map((i) => Number(i.value)) };
  const cell = $('cell').value.trim();
  if (cell) out.cell = cell;
  else delete out.cell;
  const parameters = {};
  for (const input of $('parameters').querySelectorAll('[data-key]')) {
    parameters[input.dataset.key] = input.tagName === 'SELECT' ? input.value : number(input.value);
  }
  for (const key of ['divisions', 'max_iterations']) parameters[key] = Math.round(parameters[key]);
  out.parameters = parameters;
  out.segment = [...$('segments').tBodies[0].rows].map((row) => {
    const previous = task.segment[Number(row.dataset.row)] || {};
    const segment = { ...previous, to: [...row.querySelectorAll('[data-to]')].map((i) => Number(i.value)) };
    const kind = row.querySelector('[data-kind]').value;
    const opt = (name) => row.querySelector(`[data-opt="${name}"]`)?.value;
    const point = (name) => [0, 1, 2].map((i) => Number(opt(`${name}${i}`) ?? 0));
    segment.path =
      kind === 'linear'
        ? 'linear'
        : kind === 'semicircle'
          ? { semicircle: { plane: opt('plane') || 'xy', direction: opt('direction') || '+' } }
          : kind === 'arc'
            ? { arc: { via: point('via') } }
            : { circle: { centre: point('centre'), plane: opt('plane') || 'xy', direction: opt('direction') || '+' } };
    const divisions = row.querySelector('[data-divisions]').value;
    if (divisions) segment.divisions = Math.round(Number(divisions));
    else delete segment.divisions;
    return segment;
  });
  return out;
}

$('segments').addEventListener('change', (e) => {
  if (e.target.dataset.kind !== undefined) {
    task = read();
    const row = Number(e.target.closest('tr').dataset.row);
    const kind = e.target.value;
    const defaults = { linear: 'linear', semicircle: { semicircle: { plane: 'xy', direction: '+' } }, arc: { arc: { via: [0, 0, 0] } }, circle: { circle: { centre: [0, 0, 0], plane: 'xy', direction: '+' } } };
    task.segment[row].path = defaults[kind];
    render();
  }
});
$('segments').addEventListener('click', (e) => {
  if (e.target.dataset.remove === undefined) return;
  task = read();
  task.segment.splice(Number(e.target.closest('tr').dataset.row), 1);
  render();
});
$('add').onclick = () => {
  task = read();
  const last = task.segment[task.segment.length - 1];
  task.segment.push({ to: last ? [...last.to] : [500, 0, 1495, 0, 0, 0], path: 'linear' });
  render();
};
$('new').onclick = () => {
  task = blankTask();
  render();
};

async function load(path) {
  await attempt(async () => {
    const loaded = await post('/api/task/load', { path });
    task = loaded.task;
    $('task-path').value = loaded.path;
    render();
    say(`${loaded.path}: ${task.segment.length} segmentos`);
  });
}
$('load').onclick = () => load($('task-path').value.trim());
$('save').onclick = () =>
  attempt(async () => {
    const saved = await post('/api/task/save', { path: $('task-path').value.trim(), task: read() });
    say(`tarefa salva em ${saved.path}`);
  });

// --- Planning ----------------------------------------------------------------------------

function poseCells(p) {
  return [...p.xyz_mm, ...p.rpy_deg].map((v) => `<td>${fmt(Number(v), 2)}</td>`).join('');
}

function showReport(report, points) {
  const rows = report.segments
    .map((s) => {
      const collisions = s.collisions.map((c) => `${c.test} ${c.first}–${c.last}`).join(', ');
      return `<tr><td>${s.index}</td><td>${s.points}</td><td>${s.iterations}</td><td>${fmt(s.max_path_deviation_mm, 3)}</td>
        <td>${s.converged ? 'sim' : 'não'}</td><td>${s.limited_joints.join(' ') || '–'}</td>${poseCells(s.target)}${poseCells(s.reached)}
        <td class="name">${escape(collisions)}</td></tr>`;
    })
    .join('');
  const failure = report.failure
    ? `<div class="error">parou no segmento ${report.failure.segment}: ${fmt(report.failure.remaining_mm, 1)} mm do alvo (${escape(JSON.stringify(report.failure.cause))})</div>`
    : '';
  $('report').innerHTML = `${failure}<table><thead><tr><th>seg</th><th>pontos</th><th>iter.</th><th>desvio mm</th><th>alcançado</th><th>limitadas</th>
    <th colspan="6">desejada x y z ψ θ φ</th><th colspan="6">alcançada x y z ψ θ φ</th><th class="name">colisões</th></tr></thead><tbody>${rows}</tbody></table>`;
  $('plan-summary').textContent = `${points} pontos, ${report.complete ? 'completa' : 'incompleta'}`;
  $('plan-summary').dataset.points = points;
  $('status').textContent = `planejada: ${points} pontos`;
}

$('plan').onclick = () =>
  attempt(async () => {
    $('plan').disabled = true;
    say('planejando…');
    try {
      const planned = await post(`/api/s/${id}/plan`, { path: $('task-path').value.trim(), task: read() });
      showReport(planned.report, planned.points);
      say(`planejada: ${planned.points} pontos`);
    } finally {
      $('plan').disabled = false;
      $('progress').hidden = true;
    }
  });
$('cancel').onclick = () => attempt(() => post(`/api/s/${id}/command`, { op: 'cancel' }));

connect(id, {
  progress: ({ done, total }) => {
    $('progress').hidden = done >= total;
    $('progress').max = total;
    $('progress').value = done;
  },
  trajectory: (t) => {
    plots.joints.set(t.points_deg, t.colliding);
    for (const p of ['xy', 'xz', 'yz']) plots[p].set(t.trace_mm, t.colliding);
    for (const plot of Object.values(plots)) plot.cursor(null);
  },
});

// --- Interpolation and joining -------------------------------------------------------------

$('interp').onclick = () =>
  attempt(async () => {
    const step = $('step').value.trim();
    const made = await post('/api/interp', {
      via: $('via').value.trim(),
      output: $('interp-out').value.trim(),
      speed: Number($('speed').value),
      step_deg: step ? Number(step) : null,
      filter: $('filter').value,
      window: Number($('window').value),
    });
    say(`${made.path}: ${made.points} pontos`);
  });
$('join').onclick = () =>
  attempt(async () => {
    const parts = $('parts').value.split('\n').map((s) => s.trim()).filter(Boolean);
    const made = await post('/api/join', { parts, output: $('join-out').value.trim() });
    say(`${made.path}: ${made.points} pontos`);
  });

get('/api/files').then((files) => {
  const options = (kind) => files.filter((f) => f.kind === kind).map((f) => `<option value="${f.path}">`).join('');
  $('task-files').innerHTML = options('task');
  $('ref-files').innerHTML = options('trajectory');
});

render();
if (open) load(open);
