// Simula (§7.2.3, Annexes VII, VIII.2): the trajectory in its cell, stepped, played, edited
// and jogged. Every action goes to the server as a command; the page draws the state the
// server answers and pushes.

import { ApiError, attempt, connect, fmt, get, navigation, post, say, tabSession } from './api.js';
import { Viewer, viewKeys } from './viewer.js';
import { JointPlot, Timeline, TracePlot } from './plots.js';

const TESTS = [
  'limits', 'robot/robot', 'robot/tool', 'robot/panel', 'robot/module', 'robot/environment',
  'tool/panel', 'tool/module', 'tool/environment', 'all',
];
const CARTESIAN = ['x', 'y', 'z', 'ψ', 'θ', 'φ'];
const $ = (id) => document.getElementById(id);

const id = await tabSession(true);
navigation(id);
const viewer = new Viewer($('views'));
const plots = {
  joints: new JointPlot($('plot-joints')),
  xy: new TracePlot($('plot-xy'), 'xy'),
  xz: new TracePlot($('plot-xz'), 'xz'),
  yz: new TracePlot($('plot-yz'), 'yz'),
  timeline: new Timeline($('timeline')),
};
const page = { scene: null, snapshot: null, seq: 0, trajectory: null, framed: false, mode: 'inc', arrows: 'pan' };
window.trajeto = { viewer, page };

function send(op, fields = {}) {
  return post(`/api/s/${id}/command`, { op, ...fields }).then((answer) => {
    applyState(answer.state);
    return answer;
  });
}
const act = (op, fields) => attempt(() => send(op, fields).then(() => say('')));

// --- What the server sends -------------------------------------------------------------

function onScene({ scene }) {
  page.scene = scene;
  page.framed = false;
  viewer.setScene(scene);
  $('tests').innerHTML = TESTS.map(
    (t) => `<label><input type="checkbox" value="${t}" ${scene.check.tests.includes(t) ? 'checked' : ''}>${t}</label>`,
  ).join(' ');
  $('safety').value = scene.check.safety_mm;
  $('tool-offset').querySelectorAll('input').forEach((input, i) => (input.value = scene.flange_to_tcp[i]));
  $('engine').value = scene.check.engine;
  $('joint-table').tBodies[0].innerHTML = scene.joint_names
    .map((n, i) => `<tr><td class="name">${n}</td><td id="q${i}"></td><td>${fmt(scene.limits_deg[i][0], 1)}</td><td>${fmt(scene.limits_deg[i][1], 1)}</td></tr>`)
    .join('');
  if (page.snapshot) applyState({ seq: page.seq + 1, snapshot: page.snapshot, playback: page.playback });
}

function onTrajectory(message) {
  page.trajectory = message;
  viewer.setPath(message.trace_mm, message.colliding);
  plots.joints.set(message.points_deg, message.colliding);
  for (const p of ['xy', 'xz', 'yz']) plots[p].set(message.trace_mm, message.colliding);
  const intervals = message.check ? message.check.intervals : [];
  plots.timeline.set(message.points_deg.length, intervals);
  $('intervals').innerHTML = message.check
    ? intervals.length
      ? intervals.map((i) => `<a href="#" data-point="${i.first}">${i.test} ${i.first}–${i.last}: ${i.parts.join(' × ')}</a>`).join('<br>')
      : 'trajetória inteira livre'
    : '';
  cursor();
}

function cursor() {
  const index = page.snapshot?.point_index;
  for (const plot of Object.values(plots)) plot.cursor(index);
}

function applyState(message) {
  if (message.seq <= page.seq && page.snapshot) return;
  page.seq = message.seq;
  const s = message.snapshot;
  page.snapshot = s;
  page.playback = message.playback;
  viewer.setPoses(s.moving_poses, s.colliding_moving, s.colliding_static, s.tcp_pose);
  if (!page.framed && page.scene && s.moving_poses.length === page.scene.moving.length) {
    page.framed = true;
    viewer.frame();
  }
  // The text and the plots' cursors follow once a frame, however many states came in it.
  if (!page.showing) {
    page.showing = true;
    requestAnimationFrame(showState);
  }
}

function showState() {
  page.showing = false;
  const s = page.snapshot;
  $('point-index').textContent = s.point_index ?? '–';
  $('point-count').textContent = s.point_count;
  $('joints').textContent = s.joints_deg.map((v) => fmt(v, 2)).join(' ');
  $('tcp').textContent = s.tcp.map((v) => fmt(v, 1)).join(' ');
  const collision = $('collision');
  const names = s.contacts.map((c) => `${c.test}: ${c.parts.join(' × ')}`);
  collision.textContent = s.collision ? `collision — ${names.join('; ')}` : 'free';
  collision.className = s.collision ? 'collision' : 'free';
  $('contacts').textContent = s.collision ? names.join(' · ') : 'sem contato';
  $('file-name').textContent = s.path || `${s.name || 'sem nome'} (sem arquivo)`;
  $('file-dirty').textContent = s.dirty ? '● alterada' : '';
  $('undo').disabled = !s.can_undo;
  $('redo').disabled = !s.can_redo;
  $('play').classList.toggle('on', page.playback.playing);
  s.joints_deg.forEach((v, i) => {
    const cell = $(`q${i}`);
    if (!cell) return;
    cell.textContent = fmt(v, 2);
    cell.parentElement.classList.toggle('limit', s.at_limit[i]);
  });
  if (document.activeElement !== $('goto')) $('goto').value = s.point_index ?? '';
  syncJog(s.jog);
  cursor();
}

function onProgress({ done, total }) {
  const bar = $('check-progress');
  bar.hidden = done >= total;
  bar.max = total;
  bar.value = done;
}

connect(id, { scene: onScene, trajectory: onTrajectory, state: applyState, progress: onProgress }, (up) => {
  if (!up) say('conexão perdida; reconectando…', true);
  else if ($('message').textContent.startsWith('conexão')) say('');
});

// --- Jog (Tables VII.2, VII.4) ------------------------------------------------------------

function syncJog(jog) {
  for (const b of document.querySelectorAll('#jog-modes button')) b.classList.toggle('on', b.dataset.mode === page.mode);
  const cartesian = page.mode.startsWith('cart') || (page.mode === 'set' && $('set-space').value === 'cartesian');
  document.querySelectorAll('#jog-axes button').forEach((b, i) => {
    b.textContent = `${i + 1}: ${cartesian ? CARTESIAN[i] : page.scene?.joint_names[i] || `q${i + 1}`}`;
    b.classList.toggle('on', i === jog.axis && (jog.space === 'cartesian') === cartesian);
  });
}

$('jog-axes').innerHTML = [1, 2, 3, 4, 5, 6].map((n) => `<button data-axis="${n - 1}">${n}</button>`).join('');

function wantedJog(axis, space) {
  const frame = document.querySelector('input[name=frame]:checked').value;
  return {
    space,
    axis,
    frame,
    joint_step_deg: Number($('step-joint').value),
    linear_step_mm: Number($('step-linear').value),
    angular_step_deg: Number($('step-angular').value),
  };
}

/// Key n (1–6) in the current mode: set, increment or decrement joint n, or move along
/// Cartesian coordinate n through the inverse kinematics.
async function jogAxis(axis) {
  const mode = page.mode;
  const space = mode === 'set' ? $('set-space').value : mode.startsWith('cart') ? 'cartesian' : 'joint';
  const jog = wantedJog(axis, space);
  const now = page.snapshot?.jog;
  await attempt(async () => {
    if (!now || JSON.stringify(now) !== JSON.stringify(jog)) await send('set_jog', { jog });
    if (mode === 'set') await send('set_value', { value: Number($('jog-value').value) });
    else await send('jog', { direction: mode === 'inc' || mode === 'cart+' ? 1 : -1 });
    say('');
  });
}

$('jog-axes').addEventListener('click', (e) => {
  const axis = e.target.dataset?.axis;
  if (axis !== undefined) jogAxis(Number(axis));
});
$('jog-modes').addEventListener('click', (e) => {
  if (!e.target.dataset?.mode) return;
  page.mode = e.target.dataset.mode;
  if (page.snapshot) syncJog(page.snapshot.jog);
});
$('set-space').addEventListener('change', () => page.snapshot && syncJog(page.snapshot.jog));
$('zero').onclick = () => act('zero');

// --- Trajectory, playback, edits ------------------------------------------------------------

$('goto').addEventListener('keydown', (e) => {
  if (e.key === 'Enter') {
    e.preventDefault();
    act('goto', { number: Number($('goto').value) });
  }
});
$('next').onclick = () => act('next');
$('previous').onclick = () => act('previous');
$('play').onclick = () => act('play', { speed_pps: Number($('speed').value) });
$('stop').onclick = () => act('stop');
for (const op of ['insert', 'delete', 'store', 'undo', 'redo', 'clear']) $(op).onclick = () => act(op);
$('open').onclick = () => act('open', { path: $('open-path').value, cell: $('open-cell').value || null });
$('speed').addEventListener('change', () => page.playback?.playing && act('play', { speed_pps: Number($('speed').value) }));

async function save(path) {
  try {
    const answer = await send('save', { path: path || null, overwrite: false });
    say(`salvo em ${answer.saved}`);
  } catch (e) {
    if (e instanceof ApiError && e.status === 409) {
      if (confirm(`${e.message}\n\nSobrescrever o arquivo mesmo assim?`)) {
        await attempt(async () => say(`salvo em ${(await send('save', { path: path || null, overwrite: true })).saved}`));
      }
    } else say(e.message, true);
  }
}
$('save').onclick = () => save($('save-path').value.trim());
$('download').addEventListener('click', () => {
  const name = ($('save-path').value.trim().split('/').pop() || '') || `${page.snapshot?.name || 'trajeto'}.ref`;
  $('download').href = `/api/s/${id}/download?name=${encodeURIComponent(name)}`;
});

get('/api/files').then((files) => {
  const options = (kind) => files.filter((f) => f.kind === kind).map((f) => `<option value="${f.path}">`).join('');
  $('ref-files').innerHTML = options('trajectory');
  $('cell-files').innerHTML = options('cell');
});

// --- Tool model and collisions ----------------------------------------------------------

$('tool-offset').innerHTML = CARTESIAN.map((c) => `<label>${c} <input type="number" step="any" value="0"></label>`).join('');
$('tool-apply').onclick = () => {
  const values = [...$('tool-offset').querySelectorAll('input')].map((i) => Number(i.value));
  act('set_tool', { flange_to_tcp: values });
};
$('checks-apply').onclick = () => {
  const tests = [...$('tests').querySelectorAll('input:checked')].map((i) => i.value);
  act('set_checks', { check: { tests, safety_mm: Number($('safety').value), engine: $('engine').value } });
};
$('check-all').onclick = () => act('check_all');
$('cancel').onclick = () => act('cancel');
$('timeline').addEventListener('click', (e) => {
  const box = e.target.getBoundingClientRect();
  act('goto', { number: plots.timeline.pointAt(e.clientX - box.left) });
});
$('intervals').addEventListener('click', (e) => {
  if (!e.target.dataset.point) return;
  e.preventDefault();
  act('goto', { number: Number(e.target.dataset.point) });
});

// --- Keys (Annex VII) -------------------------------------------------------------------------

document.addEventListener('keydown', (e) => {
  const typing = ['INPUT', 'SELECT', 'TEXTAREA'].includes(document.activeElement?.tagName);
  if (e.key === 'Escape') return act('stop');
  if (typing && !/^F[1-7]$/.test(e.key)) return;
  if (e.ctrlKey && (e.key === 'z' || e.key === 'Z')) return e.preventDefault(), act('undo');
  if (e.ctrlKey && (e.key === 'y' || e.key === 'Y')) return e.preventDefault(), act('redo');
  if (e.ctrlKey || e.altKey || e.metaKey) return;
  if (viewKeys(viewer, e, page)) {
    e.preventDefault();
    $('layout').textContent = `F${viewer.layout} · vista ${viewer.active}`;
    return;
  }
  const modes = { u: 'set', i: 'inc', o: 'dec', k: 'cart-', l: 'cart+' };
  const key = e.key.toLowerCase();
  if (modes[key]) {
    page.mode = modes[key];
    if (page.snapshot) syncJog(page.snapshot.jog);
  } else if (/^[1-6]$/.test(e.key)) jogAxis(Number(e.key) - 1);
  else if (e.key === '0') act('zero');
  else if (key === 'x') act('next');
  else if (key === 'z') act('previous');
  else if (e.key === ' ') {
    e.preventDefault();
    if (document.querySelector('input[name=mode]:checked').value === 'manual') act('next');
    else act(page.playback?.playing ? 'stop' : 'play', { speed_pps: Number($('speed').value) });
  }
});
