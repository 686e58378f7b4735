// Trajeto (§7.2.1, Annex VIII.1): a task program edited as a table of segments and its
// parameters, loaded from and saved to its TOML file, planned by the server with live
// progress; the Annex X report, the plots, and the result opened in Simula. Also the via
// points' interpolation and filters, and joining trajectories.

import { attempt, connect, fmt, get, navigation, param, post, say, tabSession } from './api.js';
import { el } from './dom.js';
import { fillDatalist } from './files.js';
import { t } from './i18n.js';
import { JointPlot, TracePlot } from './plots.js';

const $ = (id) => document.getElementById(id);
const PARAMETERS = [
  ['divisions', 30],
  ['position_tolerance_mm', 0.5],
  ['orientation_tolerance_deg', 0.1],
  ['max_iterations', 100],
  ['max_step_deg', 5],
];
const CHOICES = { orientation: ['slerp', 'nsa-linear'], unreachable: ['stop', 'continue'] };
const KINDS = ['linear', 'semicircle', 'arc', 'circle'];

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
const numberInput = (attributes, value) => el('input', { type: 'number', step: 'any', value, ...attributes });
/// A select of `values` (what the file says), each worded by `word(value)`.
const choice = (attributes, values, current, word = (v) => v) =>
  el('select', attributes, values.map((v) => el('option', { value: v, selected: v === current }, word(v))));

function options(path) {
  const kind = pathKind(path);
  const body = typeof path === 'string' ? {} : path[kind];
  const plane = () => choice({ 'data-opt': 'plane' }, ['xy', 'xz', 'yz'], body.plane);
  const direction = () => choice({ 'data-opt': 'direction' }, ['+', '-'], body.direction);
  const point = (name, p = [0, 0, 0]) => p.map((v, i) => numberInput({ 'data-opt': `${name}${i}` }, v));
  switch (kind) {
    case 'semicircle':
      return [plane(), direction()];
    case 'arc':
      return [`${t('trajeto.via_point')} `, ...point('via', body.via)];
    case 'circle':
      return [`${t('trajeto.centre')} `, ...point('centre', body.centre), plane(), direction()];
    default:
      return [];
  }
}

function segmentRow(s, i) {
  return el(
    'tr',
    { 'data-row': i },
    el('td', {}, i + 1),
    s.to.map((v) => el('td', {}, numberInput({ 'data-to': true }, v))),
    el('td', {}, choice({ 'data-kind': true }, KINDS, pathKind(s.path), (k) => t(`trajeto.kind.${k}`))),
    el('td', { class: 'name' }, options(s.path)),
    el('td', {}, el('input', { 'data-divisions': true, type: 'number', min: 1, value: s.divisions ?? '', placeholder: '—' })),
    el('td', {}, el('button', { 'data-remove': true, title: t('trajeto.remove') }, '×')),
  );
}

function render() {
  $('robot').value = task.robot;
  $('cell').value = task.cell || '';
  $('start').replaceChildren(...task.start_deg.map((v) => numberInput({}, v)));
  const p = task.parameters || {};
  $('parameters').replaceChildren(
    ...PARAMETERS.map(([key, d]) => el('label', {}, `${t(`trajeto.param.${key}`)} `, el('input', { 'data-key': key, value: p[key] ?? d }))),
    ...Object.entries(CHOICES).map(([key, values]) =>
      el('label', {}, `${t(`trajeto.param.${key}`)} `, choice({ 'data-key': key }, values, p[key] || values[0], (v) => t(`trajeto.${key}.${v}`))),
    ),
  );
  $('segments').tBodies[0].replaceChildren(...task.segment.map(segmentRow));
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
  showPlan(taskPath, null);
};

/// `path` (relative to the folder `from`, both in the root) as seen from the folder `to`; null
/// when it is absolute or leaves the root.
function rebase(path, from, to) {
  if (path.startsWith('/')) return null;
  const parts = [];
  for (const part of [...from, ...path.split('/')]) {
    if (part === '..') {
      if (!parts.length) return null;
      parts.pop();
    } else if (part && part !== '.') parts.push(part);
  }
  let common = 0;
  while (common < to.length && common < parts.length - 1 && to[common] === parts[common]) common++;
  return [...to.slice(common).map(() => '..'), ...parts.slice(common)].join('/');
}
const folder = (path) => path.split('/').slice(0, -1).filter(Boolean);

/// The task's file: its relative cell path is read from there, so a task saved or planned
/// under another name (a built-in task saved into the root, say) keeps its cell.
let taskPath = $('task-path').value.trim();
$('task-path').addEventListener('change', () => {
  const next = $('task-path').value.trim();
  const cell = $('cell').value.trim();
  const moved = cell && rebase(cell, folder(taskPath), folder(next));
  if (moved) $('cell').value = moved;
  taskPath = next;
});

async function load(path) {
  await attempt(async () => {
    const loaded = await post('/api/task/load', { path });
    task = loaded.task;
    $('task-path').value = loaded.path;
    taskPath = loaded.path;
    render();
    showPlan(loaded.path, null);
    say(t('trajeto.loaded', { path: loaded.path, count: task.segment.length }));
  });
}
$('load').onclick = () => load($('task-path').value.trim());
$('save').onclick = () =>
  attempt(async () => {
    const saved = await post('/api/task/save', { path: $('task-path').value.trim(), task: read() });
    say(t('trajeto.saved', { path: saved.path }));
  });

// --- Planning ----------------------------------------------------------------------------

/// What the page last planned (`{ path, points, failure }`), or null: the report, the status
/// and the plots all say the same thing.
let planned = null;
/// The tab's trajectory as the WebSocket last sent it.
let latest = null;

/// A plan failure as a sentence, worded from its cause's kind and fields.
function failureText(failure, points) {
  const cause = failure.cause || {};
  const causeParams = {
    beyond_reach: { distance_mm: Math.round(cause.distance_mm) },
    joint_limits: { joints: (cause.joints || []).map((j) => `J${j}`).join(', ') },
  }[cause.kind] || {};
  const known = ['beyond_reach', 'joint_limits', 'narrow_miss', 'singularity', 'not_converged'].includes(cause.kind);
  const because = known ? t(`trajeto.cause.${cause.kind}`, causeParams) : t('trajeto.cause.other', { kind: String(cause.kind) });
  return t('trajeto.failure', { segment: failure.segment, cause: because, remaining_mm: Number(fmt(failure.remaining_mm, 1)), points });
}

const poseCells = (p) => [...p.xyz_mm, ...p.rpy_deg].map((v) => el('td', {}, fmt(Number(v), 2)));

function reportTable(report) {
  const head = (key, attributes = {}) => el('th', attributes, t(`trajeto.report.${key}`));
  const rows = report.segments.map((s) =>
    el(
      'tr',
      {},
      el('td', {}, s.index),
      el('td', {}, s.points),
      el('td', {}, s.iterations),
      el('td', {}, fmt(s.max_path_deviation_mm, 3)),
      el('td', {}, t(s.converged ? 'trajeto.yes' : 'trajeto.no')),
      el('td', {}, s.limited_joints.join(' ') || '–'),
      poseCells(s.target),
      poseCells(s.reached),
      el('td', { class: 'name' }, s.collisions.map((c) => `${c.test} ${c.first}–${c.last}`).join(', ')),
    ),
  );
  return el(
    'table',
    {},
    el(
      'thead',
      {},
      el(
        'tr',
        {},
        ['segment', 'points', 'iterations', 'deviation', 'converged', 'limited'].map((k) => head(k)),
        head('target', { colspan: 6 }),
        head('reached', { colspan: 6 }),
        head('collisions', { class: 'name' }),
      ),
    ),
    el('tbody', {}, rows),
  );
}

/// The plots show the tab's trajectory only once the page planned it, and say which it is.
function drawPlots() {
  const box = $('plots');
  if (!planned || !latest) {
    box.hidden = true;
    $('plots-caption').textContent = t('trajeto.plots.none');
    return;
  }
  box.hidden = false;
  const points = latest.points_deg.length;
  const { path, failure } = planned;
  $('plots-caption').textContent =
    points !== planned.points
      ? t('trajeto.plots.changed', { path, points })
      : failure
        ? t('trajeto.plots.partial', { path, points, segment: failure.segment })
        : t('trajeto.plots.plan', { path, points });
  plots.joints.set(latest.points_deg, latest.colliding);
  for (const p of ['xy', 'xz', 'yz']) plots[p].set(latest.trace_mm, latest.colliding);
  for (const plot of Object.values(plots)) plot.cursor(null);
}

/// The page's plan: the report, the outcome sentence, the status line and the plots. No
/// `result`: none (`refused`: the console refused the plan, and the message line says why).
function showPlan(path, result, refused = false) {
  const report = result?.report;
  planned = report ? { path, points: result.points, failure: report.failure || null } : null;
  // With `unreachable = "continue"` a plan runs to its end through poses it could not reach.
  const missed = (report?.segments || []).filter((s) => s.unreached_targets > 0);
  const status = $('status');
  status.classList.toggle('fail', Boolean(refused || report?.failure || missed.length));
  $('outcome').hidden = !(report?.failure || missed.length);
  $('report').replaceChildren(...(report ? [reportTable(report)] : []));
  if (!report) {
    $('plan-summary').textContent = '';
    delete $('plan-summary').dataset.points;
    status.textContent = t(refused ? 'trajeto.status.failed' : 'trajeto.status.none');
  } else {
    const { points } = result;
    $('plan-summary').textContent = t(report.complete ? 'trajeto.summary.complete' : 'trajeto.summary.incomplete', { points });
    $('plan-summary').dataset.points = points;
    if (report.failure) {
      const sentence = failureText(report.failure, points);
      $('outcome').textContent = sentence;
      status.textContent = t('trajeto.status.incomplete', { path, points, segment: report.failure.segment });
      say(sentence, true);
    } else if (missed.length) {
      const poses = missed.reduce((sum, s) => sum + s.unreached_targets, 0);
      const list = missed.map((s) => s.index).join(', ');
      const where = t(missed.length > 1 ? 'trajeto.in_segments' : 'trajeto.in_segment', { list });
      const sentence = t('trajeto.passed_unreached', { poses, where });
      $('outcome').textContent = sentence;
      status.textContent = t('trajeto.status.unreached', { path, points, poses });
      say(sentence, true);
    } else {
      status.textContent = t('trajeto.status.complete', { path, points });
      say(t('trajeto.planned', { path, points }));
    }
  }
  drawPlots();
}

$('plan').onclick = async () => {
  $('plan').disabled = true;
  say(t('trajeto.planning'));
  $('plan-summary').textContent = t('trajeto.planning');
  delete $('plan-summary').dataset.points;
  const path = $('task-path').value.trim();
  try {
    const result = await attempt(() => post(`/api/s/${id}/plan`, { path, task: read() }));
    showPlan(path, result, !result);
    // What the plan made, in view: the outcome, the report and the plots below the Plan button.
    document.querySelector('.plan-bar').scrollIntoView({ block: 'start' });
  } finally {
    $('plan').disabled = false;
    $('progress').hidden = true;
  }
};
$('cancel').onclick = () => attempt(() => post(`/api/s/${id}/command`, { op: 'cancel' }));

connect(id, {
  progress: ({ done, total }) => {
    $('progress').hidden = done >= total;
    $('progress').max = total;
    $('progress').value = done;
  },
  trajectory: (message) => {
    latest = message;
    drawPlots();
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
    say(t('trajeto.made', { path: made.path, points: made.points }));
  });
$('join').onclick = () =>
  attempt(async () => {
    const parts = $('parts').value.split('\n').map((s) => s.trim()).filter(Boolean);
    const made = await post('/api/join', { parts, output: $('join-out').value.trim() });
    say(t('trajeto.made', { path: made.path, points: made.points }));
  });

attempt(async () => {
  const files = await get('/api/files');
  fillDatalist($('task-files'), files, ['task']);
  fillDatalist($('ref-files'), files, ['trajectory']);
});

// The plots are drawn at their size: again when it changes (the window resized).
let redraw = 0;
new ResizeObserver(() => {
  cancelAnimationFrame(redraw);
  redraw = requestAnimationFrame(() => planned && latest && drawPlots());
}).observe($('plots'));

render();
drawPlots();
if (open) load(open);
