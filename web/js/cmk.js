// CMK (§3, Annex XII): the supervisor of the hydraulic Kraft arm. The server runs the control
// loop and sends its state; this page shows it and sends what the operator does. It holds
// the control lock while the operator has it, and beats its heartbeat meanwhile. Each load
// registers an operator, names it on the state's WebSocket (the server forgets an operator no
// page names) and leaves as the page goes. The emergency stop needs no operator at all.

import { ApiError, attempt, fmt, get, navigation, post, rewriteUrl, say, stream } from './api.js';

const $ = (id) => document.getElementById(id);
const escape = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

const MODES = [
  ['idle', 'parado'],
  ['master_slave', 'mestre-escravo'],
  ['automatic', 'automático'],
  ['keyboard', 'teclado'],
  ['space_mouse', 'space mouse'],
  ['animation', 'animação'],
  ['self_test', 'auto-teste'],
];
const MODE_NAMES = Object.fromEntries(MODES);
const CARTESIAN = ['x', 'y', 'z', 'ψ', 'θ', 'φ'];
/// The A/D channels (README, "Supervisor (CMK)"): 0–7 the slave's, 8–15 the master's.
const CHANNELS = ['J1', 'J2', 'J3', 'J4', 'J5', 'J6', 'garra', 'rotação', 'J1', 'J2', 'J3', 'J4', 'J5', 'J6', 'garra', 'botão'];
const KEYS = { q: [0, 1], a: [0, -1], w: [1, 1], s: [1, -1], e: [2, 1], d: [2, -1], r: [3, 1], f: [3, -1], t: [4, 1], g: [4, -1], y: [5, 1], h: [5, -1] };
const HEARTBEAT_MS = 500;
const GAMEPAD_MS = 100;

const page = { state: null, operator: null, name: null, lock: null, beating: null, mastered: false, gamepadActive: false, socket: null };
window.trajeto = { page };

rewriteUrl({});
navigation(new URLSearchParams(location.search).get('session'));

// --- The operator and the lock -----------------------------------------------------------

/// Tells the server, on the state's socket, which operator this page is.
function hello() {
  if (page.socket && page.socket.readyState === WebSocket.OPEN && page.operator) {
    page.socket.send(JSON.stringify({ operator: page.operator }));
  }
}

async function identify() {
  const me = await post('/api/cmk/operators', {});
  page.operator = me.operator;
  page.name = me.name;
  $('me').textContent = me.name;
  hello();
}

// The operator goes with the page (a lock it holds is released: the arm the computer drives
// stops at once, not when the heartbeat lapses).
addEventListener('pagehide', () => {
  if (!page.operator) return;
  const body = new Blob([JSON.stringify({ operator: page.operator, op: 'leave' })], { type: 'application/json' });
  navigator.sendBeacon('/api/cmk/command', body);
  page.operator = null;
});
addEventListener('pageshow', (event) => event.persisted && attempt(identify));

/// Sends one command with the operator's credentials; a server that forgot the operator (it
/// restarted) gets this tab registered again.
async function command(op, fields = {}) {
  const body = () => ({ operator: page.operator, lock: page.lock, op, ...fields });
  try {
    return await post('/api/cmk/command', body());
  } catch (e) {
    if (e instanceof ApiError && /no operator has this token/.test(e.message)) {
      dropLock();
      await identify();
      return post('/api/cmk/command', body());
    }
    throw e;
  }
}

const act = (op, fields) =>
  attempt(async () => {
    const answer = await command(op, fields);
    if (answer && answer.message) say(answer.message);
    return answer;
  });

function dropLock() {
  page.lock = null;
  clearInterval(page.beating);
  page.beating = null;
  render();
}

async function takeLock() {
  const answer = await act('take_lock');
  if (!answer || !answer.lock) return;
  page.lock = answer.lock;
  clearInterval(page.beating);
  page.beating = setInterval(async () => {
    try {
      await command('heartbeat');
    } catch (e) {
      dropLock();
      say(`o controle foi perdido: ${e.message}`, true);
    }
  }, HEARTBEAT_MS);
  render();
}

async function releaseLock() {
  await act('release_lock');
  dropLock();
}

// --- What the server sends ---------------------------------------------------------------

const cells = (values, digits = 2) => values.map((v) => `<td>${fmt(v, digits)}</td>`).join('');

function setRow(row, values, digits) {
  const name = row.cells[0].outerHTML;
  row.innerHTML = name + cells(values, digits);
}

function buildBars(range) {
  const bar = (name, i) =>
    `<div class="bar"><span class="label">${i} ${name}</span><span class="track"><span class="zero"></span><span class="fill" id="bar-${i}"></span></span><span class="volts" id="volts-${i}"></span></div>`;
  $('bars').innerHTML =
    '<div class="muted">escravo</div><div class="muted">mestre</div>' +
    [0, 1, 2, 3, 4, 5, 6, 7].map((i) => bar(CHANNELS[i], i) + bar(CHANNELS[i + 8], i + 8)).join('');
  const [lo, hi] = range;
  for (const zero of document.querySelectorAll('.bar .zero')) zero.style.left = `${(100 * -lo) / (hi - lo)}%`;
}

function showBars(volts, [lo, hi]) {
  volts.forEach((v, i) => {
    const bar = $(`bar-${i}`);
    const from = Math.min(0, v) - lo;
    bar.style.left = `${(100 * from) / (hi - lo)}%`;
    bar.style.width = `${(100 * Math.abs(v)) / (hi - lo)}%`;
    $(`volts-${i}`).textContent = fmt(v, 3);
  });
}

function buildMaster(limits) {
  $('master-sliders').innerHTML =
    limits
      .map(
        ([lo, hi], i) =>
          `<label>J${i + 1} <input type="range" id="master-${i}" min="${lo}" max="${hi}" step="0.5"><input type="number" id="master-value-${i}" step="any"> °</label>`,
      )
      .join('') +
    `<label>garra <input type="range" id="master-6" min="0" max="100" step="1"><input type="number" id="master-value-6" step="any"> %</label>`;
  for (let i = 0; i <= 6; i++) {
    const [slider, value] = [$(`master-${i}`), $(`master-value-${i}`)];
    slider.oninput = () => (value.value = slider.value);
    value.onchange = () => (slider.value = value.value);
  }
}

function setMaster(joints, gripper) {
  [...joints, gripper].forEach((v, i) => {
    $(`master-${i}`).value = v;
    $(`master-value-${i}`).value = fmt(v, 1);
  });
}

function onState(state) {
  const first = !page.state;
  page.state = state;
  if (first) {
    buildBars(state.ad_range_v);
    buildMaster(state.limits_deg);
  }
  render();
}

/// Everything shown comes from the last state; the page adds only its own lock's buttons.
function render() {
  const state = page.state;
  if (!state) return;
  const s = state.snapshot;
  const holder = state.holder;
  const mine = page.lock !== null && holder && holder.alive && holder.name === page.name;
  // The stop bar.
  const stop = state.stop;
  const bar = $('stopbar');
  bar.classList.toggle('emergency', !!(stop && stop.emergency));
  bar.classList.toggle('protective', !!(stop && !stop.emergency));
  $('stop-state').textContent = stop
    ? `${stop.emergency ? 'EMERGÊNCIA TRAVADA' : 'PARADA DE PROTEÇÃO'}: ${stop.text}`
    : 'em operação: nenhuma parada';
  $('estop-reset').hidden = !(stop && stop.emergency);
  $('acknowledge').hidden = !(stop && !stop.emergency);
  $('estop-reset').disabled = !mine;
  $('acknowledge').disabled = !mine;
  const lines = state.lines;
  $('pressure').textContent = lines ? `pressão ${lines.pressure_ok ? 'ligada' : 'desligada'}` : 'pressão —';
  $('pressure').className = lines && lines.pressure_ok ? 'on' : 'off';
  $('kmc').textContent = lines ? `KMC: ${lines.kmc_computer ? 'computador' : 'mestre'}${lines.master_cut ? ' · corte do mestre pressionado' : ''}` : 'KMC —';
  $('mode').textContent = `modo ${MODE_NAMES[state.mode] || '—'}`;
  $('holder').textContent = holder
    ? `controle: ${holder.name}${holder.alive ? '' : ' (sem batimento)'}${mine ? ' (você)' : ''}`
    : 'controle livre';
  $('io').textContent = state.io;
  $('cell').textContent = `célula ${state.cell}`;
  // Modes and the lock.
  for (const button of document.querySelectorAll('#modes button')) {
    button.classList.toggle('on', button.dataset.mode === state.mode);
    button.disabled = !mine;
  }
  $('take-lock').disabled = mine;
  $('release-lock').disabled = !mine;
  for (const b of document.querySelectorAll('.needs-lock')) b.disabled = !mine;
  if (!s) return;
  // Joints, pose, bars.
  const rows = $('joints-table').tBodies[0].rows;
  setRow(rows[0], s.slave_deg);
  setRow(rows[1], s.master_deg);
  setRow(rows[2], s.reference_deg);
  setRow(rows[3], s.tracking_error_deg);
  $('animation-row').hidden = !state.animation;
  if (state.animation) setRow(rows[4], state.animation.joints_deg);
  setRow($('tcp-row'), s.tcp);
  $('gripper-state').textContent = `garra ${fmt(s.gripper_percent, 1)} % · rotação ${fmt(s.rotation_deg, 1)}° · ciclo ${s.cycle} · período ${fmt(s.period_s * 1000, 1)} ms · leitura ${fmt(s.io_read_us / 1000, 2)} ms · atrasos ${s.overruns}`;
  showBars(s.analog_in_v, state.ad_range_v);
  // Automatic.
  const status = s.status;
  if (status.mode === 'automatic') {
    $('progress').value = status.progress;
    $('progress-text').textContent = `trajetória ${status.item}/${status.items} · ${status.phase === 'gripper' ? 'garra' : 'movendo'} · ${fmt(100 * status.progress, 0)} %`;
    $('run-error').textContent = `erro máx. ° ${status.max_tracking_error_deg.map((e) => fmt(e, 2)).join(' ')}`;
  } else {
    $('progress').value = 0;
    $('run-error').textContent = '';
    $('progress-text').textContent = idleProgress(status);
  }
  const run = state.run;
  $('run-summary').textContent = run
    ? `última execução: ${run.end.end === 'completed' ? 'concluída' : run.end.end}, ${run.points} pontos, ${run.items} trajetórias, ${fmt(run.duration_s, 1)} s · erro máx. ° ${run.max_tracking_error_deg.map((e) => fmt(e, 2)).join(' ')}`
    : '';
  // Recording.
  $('recording').textContent = state.recording ? `gravando ${state.recording}` : 'sem gravação';
  $('recording').classList.toggle('live', !!state.recording);
  $('trajectory-recording').textContent = state.trajectory_recording ? `gravando a trajetória em ${state.trajectory_recording}` : '';
  // Self-test.
  const report = state.self_test;
  if (report && report !== page.shownReport) showReport(report, state.self_test_tolerance_lsb);
  // Calibration.
  const calibration = state.calibration;
  $('calibration-file').textContent = `em vigor: ${calibration.file || 'calibração nominal'}`;
  const wizard = calibration.wizard;
  $('calibration-step').textContent = wizard ? `passo ${Math.min(wizard.done + 1, wizard.steps)}/${wizard.steps}: ${wizard.instruction}` : 'assistente parado';
  // The master panel.
  const panel = state.master_panel;
  $('master-note').textContent =
    panel === false
      ? 'o dispositivo não é o rig virtual: mova o mestre real com a mão.'
      : 'move o mestre do rig virtual (registros 100–107); em mestre-escravo o escravo o segue.';
  $('master-send').disabled = !(panel && mine);
  $('master-cut').disabled = !panel;
  $('master-cut').checked = !!(lines && lines.master_cut);
  if (panel && !page.mastered) {
    page.mastered = true;
    setMaster(s.master_deg, s.gripper_percent);
  }
  // Events.
  $('events').innerHTML = state.events
    .slice()
    .reverse()
    .map((e) => `<li class="${e.alarm ? 'alarm' : ''}"><span class="t">${fmt(e.time_s, 1)} s</span> ${escape(e.text)}</li>`)
    .join('');
}

/// The self-test's table: each A/D channel's largest error against the tolerance (in two
/// halves, to fit), then the digital lines.
function showReport(report, tolerance) {
  const half = (channels) => `
    <table class="report"><thead><tr><th class="name">A/D</th>${channels.map((a) => `<th>${a.channel}</th>`).join('')}</tr></thead>
    <tbody><tr><td class="name">erro máx.</td>${channels.map((a) => `<td class="${a.ok ? 'ok' : 'fail'}">${fmt(a.max_error_lsb, 1)}</td>`).join('')}</tr>
    <tr><td class="name">tolerância</td>${channels.map(() => `<td>${fmt(tolerance, 1)}</td>`).join('')}</tr></tbody></table>`;
  const digital = report.digital.map((d) => `<td class="${d.ok ? 'ok' : 'fail'}">${d.line}</td>`).join('');
  $('self-test-result').textContent = report.ok ? 'aprovado' : 'REPROVADO';
  $('self-test-result').className = report.ok ? 'ok' : 'fail';
  $('self-test-table').innerHTML = `${half(report.analog.slice(0, 8))}${half(report.analog.slice(8))}
    <table class="report"><tbody><tr><td class="name">linhas digitais</td>${digital}</tr></tbody></table>`;
  page.shownReport = report;
}

// --- What the operator does --------------------------------------------------------------

$('modes').innerHTML = MODES.map(([mode, name]) => `<button data-mode="${mode}" data-testid="mode-${mode}">${name}</button>`).join('');
$('modes').onclick = (event) => {
  const mode = event.target.dataset && event.target.dataset.mode;
  if (!mode) return;
  if (mode === 'automatic') return say('o modo automático começa com ▶ Executar, na lista de tarefas');
  if (mode === 'self_test') return selfTest();
  act('set_mode', { mode });
};
$('take-lock').onclick = takeLock;
$('release-lock').onclick = releaseLock;
$('estop').onclick = () => act('emergency_stop');
$('estop-reset').onclick = () => act('reset_emergency');
$('acknowledge').onclick = () => act('acknowledge');

const space = () => document.querySelector('input[name=space]:checked').value;
function jog(axis, direction) {
  if (space() === 'joint') {
    return act('jog', { jog: { space: 'joint', joint: axis, step_deg: direction * Number($('step-joint').value) } });
  }
  const step = Number($(axis < 3 ? 'step-linear' : 'step-angular').value);
  return act('jog', { jog: { space: 'cartesian', axis, step: direction * step, frame: $('frame').value } });
}

function buildJog() {
  const names = space() === 'joint' ? ['J1', 'J2', 'J3', 'J4', 'J5', 'J6'] : CARTESIAN;
  $('jog-buttons').innerHTML = names
    .map((n, i) => `<span class="axis"><button class="needs-lock" data-axis="${i}" data-dir="-1" data-testid="jog-${i}-minus">${n} −</button><button class="needs-lock" data-axis="${i}" data-dir="1" data-testid="jog-${i}-plus">${n} +</button></span>`)
    .join('');
  render();
}
$('jog-buttons').onclick = (event) => {
  const { axis, dir } = event.target.dataset || {};
  if (axis !== undefined) jog(Number(axis), Number(dir));
};
for (const radio of document.querySelectorAll('input[name=space]')) radio.onchange = buildJog;
for (const button of document.querySelectorAll('[data-gripper]')) {
  button.classList.add('needs-lock');
  button.onclick = () => act('gripper', { action: button.dataset.gripper });
}
document.addEventListener('keydown', (event) => {
  if (event.target.closest('input, select, textarea') || event.ctrlKey || event.altKey || event.metaKey) return;
  const key = KEYS[event.key.toLowerCase()];
  if (!key) return;
  event.preventDefault();
  jog(key[0], key[1]);
});

// What the progress line says outside automatic runs: the self-test's step, or whether the
// slave follows the master (it holds until the master is brought to it, §6's bumpless switch).
function idleProgress(status) {
  if (status.mode === 'self_test') return `auto-teste passo ${status.step}/${status.steps}`;
  if (status.mode === 'master_slave') {
    return status.aligned ? 'mestre-escravo: o escravo segue o mestre' : 'mestre-escravo: alinhe o mestre ao escravo (o escravo espera)';
  }
  return '—';
}

// The gamepad, polled while the space-mouse mode is on: its sticks go to the server as they
// are, and the server applies the deadband and the scale.
function pollGamepad() {
  const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
  const pad = pads[0];
  $('gamepad').textContent = pad ? pad.id.slice(0, 40) : 'nenhum';
  const driving = pad && page.lock && page.state && page.state.mode === 'space_mouse';
  if (!driving) return;
  const axes = pad.axes.slice(0, 8);
  const moving = axes.some((a) => Math.abs(a) > Number($('deadband').value));
  // A centred stick is sent once, so the tool stops at once rather than at the dead man's timeout.
  if (!moving && !page.gamepadActive) return;
  page.gamepadActive = moving;
  const settings = {
    deadband: Number($('deadband').value),
    linear_mm_s: Number($('scale-linear').value),
    angular_deg_s: Number($('scale-angular').value),
    frame: $('frame').value,
  };
  command('gamepad', { axes, settings }).catch((e) => say(e.message, true));
}
setInterval(pollGamepad, GAMEPAD_MS);

// Automatic: the task list.
function addTask(path = '', gripper = '') {
  const row = $('tasks').tBodies[0].insertRow();
  row.innerHTML = `<td class="name"><input class="path task-path" list="ref-files" placeholder="arquivo.ref" value="${escape(path)}"></td>
    <td class="name"><select class="task-gripper"><option value="">nada</option><option value="open">abrir</option><option value="close">fechar</option><option value="rotate">girar</option></select></td>
    <td><button class="remove" title="tirar da lista">✕</button></td>`;
  row.querySelector('.task-gripper').value = gripper;
  row.querySelector('.remove').onclick = () => row.remove();
}
$('add-task').onclick = () => addTask();
$('run').classList.add('needs-lock');
$('run').onclick = () => {
  const tasks = [...$('tasks').tBodies[0].rows]
    .map((row) => ({ path: row.querySelector('.task-path').value.trim(), gripper: row.querySelector('.task-gripper').value || null }))
    .filter((t) => t.path);
  act('run', { tasks, speed_percent: Number($('speed').value) });
};

// Recording.
for (const id of ['record-start', 'record-stop', 'record-position', 'record-point', 'trajectory-start', 'trajectory-stop']) {
  $(id).classList.add('needs-lock');
}
$('record-start').onclick = () => act('start_recording', { path: $('mcap-path').value });
$('record-stop').onclick = () => act('stop_recording');
$('record-position').onclick = () => act('record_position', { path: $('ref-path').value });
$('record-point').onclick = () => act('record_point', { path: $('ref-path').value });
$('trajectory-start').onclick = () => act('record_trajectory', { path: $('ref-path').value, min_change_deg: Number($('min-change').value) });
$('trajectory-stop').onclick = () => act('stop_trajectory');

// Self-test.
function selfTest() {
  return act('self_test', { tolerance_lsb: Number($('tolerance').value) });
}
$('self-test').classList.add('needs-lock');
$('self-test').onclick = selfTest;

// Calibration.
for (const id of ['calibration-start', 'calibration-record', 'calibration-back', 'calibration-cancel', 'calibration-finish', 'calibration-load']) {
  $(id).classList.add('needs-lock');
}
$('calibration-start').onclick = () => act('calibration_start');
$('calibration-record').onclick = () => act('calibration_record');
$('calibration-back').onclick = () => act('calibration_back');
$('calibration-cancel').onclick = () => act('calibration_cancel');
$('calibration-finish').onclick = () => act('calibration_finish', { path: $('calibration-path').value });
$('calibration-load').onclick = () => act('calibration_load', { path: $('calibration-path').value });

// The master arm.
$('master-send').onclick = () => {
  const value = (i) => Number($(`master-value-${i}`).value);
  act('master', { target: { joints_deg: [0, 1, 2, 3, 4, 5].map(value), gripper_percent: value(6) } });
};
$('master-from-slave').onclick = () => page.state && page.state.snapshot && setMaster(page.state.snapshot.slave_deg, page.state.snapshot.gripper_percent);
$('master-cut').onchange = () => act('master_cut', { pressed: $('master-cut').checked });

// --- Start -----------------------------------------------------------------------------------

buildJog();
addTask();
await attempt(identify);
stream('/api/cmk/ws', { cmk: onState }, (up, socket) => {
  if (!up) return say('sem ligação ao servidor: tentando de novo…', true);
  page.socket = socket;
  hello();
});
attempt(async () => {
  const files = await get('/api/files');
  $('ref-files').innerHTML = files.filter((f) => f.kind === 'trajectory').map((f) => `<option value="${escape(f.path)}">`).join('');
});
