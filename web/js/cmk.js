// CMK (§3, Annex XII): the supervisor of the hydraulic Kraft arm. The server runs the control
// loop and sends its state; this page shows it and sends what the operator does. It holds
// the control lock while the operator has it, and beats its heartbeat meanwhile. Each load
// registers an operator, names it on the state's WebSocket (the server forgets an operator no
// page names) and leaves as the page goes. The emergency stop needs no operator at all.
//
// Every command's answer is said next to the control that sent it (and in the header): the
// server's refusals by their `kind`, worded from the catalogue, success worded from the command
// sent. The event log keeps the server's last 1000 events, worded from their kind.

import { ApiError, fmt, get, navigation, post, rewriteUrl, say, stream } from './api.js';
import { columns } from './columns.js';
import { el, paced, set } from './dom.js';
import { errorText, has, language, t } from './i18n.js';

const $ = (id) => document.getElementById(id);

const MODES = ['idle', 'master_slave', 'automatic', 'keyboard', 'space_mouse', 'animation', 'self_test'];
const CARTESIAN = ['x', 'y', 'z', 'ψ', 'θ', 'φ'];
const JOINTS = ['J1', 'J2', 'J3', 'J4', 'J5', 'J6'];
const KEYS = { q: [0, 1], a: [0, -1], w: [1, 1], s: [1, -1], e: [2, 1], d: [2, -1], r: [3, 1], f: [3, -1], t: [4, 1], g: [4, -1], y: [5, 1], h: [5, -1] };
/// The event kinds the log can be filtered by (README, "Supervisor (CMK)").
const EVENT_KINDS = ['mode_changed', 'lifecycle', 'link', 'stopped', 'stop_cleared', 'refused', 'run_finished', 'self_test_finished', 'unreachable', 'channel_fault'];
/// As many as the server keeps.
const EVENTS_KEPT = 1000;
const HEARTBEAT_MS = 500;
const GAMEPAD_MS = 100;

const page = { state: null, operator: null, id: null, name: null, lock: null, beating: null, mastered: false, gamepadActive: false, gamepadSending: false, socket: null, report: null };
/// The event log: `items` oldest first, each `{ event, item }` (its list element); `lastSeq` the
/// newest seq held (the server numbers its events from 1); `fetching` while the backlog is asked
/// for.
const log = { items: [], lastSeq: 0, fetching: false };
window.trajeto = { page, log };

rewriteUrl({});
navigation(new URLSearchParams(location.search).get('session'));

// --- Words -----------------------------------------------------------------------------------

/// `v` to `digits` decimals as the page's language writes it in a sentence.
const decimal = (v, digits = 1) => (language === 'pt' ? fmt(v, digits).replace('.', ',') : fmt(v, digits));
/// The catalogue's `prefix.name`, or `fallback` when it has none.
const word = (prefix, name, fallback = name) => (has(`${prefix}.${name}`) ? t(`${prefix}.${name}`) : fallback);
const modeName = (mode) => (mode ? word('cmk.mode', mode) : '—');
const commandName = (command) => word('cmk.command', command, String(command).replaceAll('_', ' '));

/// The A/D channels that are not a joint's (README, "Supervisor (CMK)"): 0–7 the slave's, 8–15
/// the master's.
const SIGNALS = { 6: 'cmk.signal.gripper', 7: 'cmk.signal.rotation', 14: 'cmk.signal.master_gripper', 15: 'cmk.signal.knob' };
const SHORT_NAMES = { 6: 'cmk.channel.gripper', 7: 'cmk.channel.rotation', 14: 'cmk.channel.gripper', 15: 'cmk.channel.knob' };

/// What an A/D channel reads.
function signal(channel) {
  if (channel < 6) return t('cmk.signal.joint', { joint: channel + 1 });
  if (channel >= 8 && channel < 14) return t('cmk.signal.master_joint', { joint: channel - 7 });
  return SIGNALS[channel] ? t(SIGNALS[channel]) : String(channel);
}
const channelName = (channel) => t('cmk.channel', { channel, signal: signal(channel) });
/// A value in its channel's unit.
const inUnit = (channel, value) => `${decimal(value, 1)}${channel === 6 || channel === 14 ? ' %' : channel === 15 ? '°/s' : '°'}`;

/// Why the arm stopped: the snapshot's `stop.reason` (`{ reason: KIND, …params }`) in full; an
/// event's (its KIND alone) as the kind's name, or in English as the server's `text` says it
/// with its details.
function stopText(reason, text = '') {
  if (!reason || typeof reason !== 'object') return language === 'en' && text ? text : word('cmk.stop_kind', reason, text);
  const fallback = text;
  const r = reason;
  switch (r.reason) {
    case 'emergency_stop':
      return word('cmk.reason.emergency_stop', r.from, fallback);
    case 'link_lost':
      return t('cmk.reason.link_lost', { fault: word('cmk.link', r.fault && r.fault.kind, fallback) });
    case 'stale_sample':
    case 'heartbeat_lost':
      return t(`cmk.reason.${r.reason}`, { age_ms: decimal(r.age_ms, r.reason === 'stale_sample' ? 1 : 0) });
    case 'pot_out_of_range':
      return t('cmk.reason.pot_out_of_range', { channel: channelName(r.channel), volts: decimal(r.volts, 2) });
    case 'pot_jump':
      return t('cmk.reason.pot_jump', { channel: channelName(r.channel), jump: inUnit(r.channel, r.jump) });
    case 'pot_noise':
      return t('cmk.reason.pot_noise', { channel: channelName(r.channel), scatter: inUnit(r.channel, r.scatter) });
    case 'not_following':
      return t('cmk.reason.not_following', { channel: channelName(r.channel), expected: inUnit(r.channel, r.expected), moved: inUnit(r.channel, r.moved) });
    case 'joint_out_of_limits':
      return t('cmk.reason.joint_out_of_limits', { joint: r.joint, value: decimal(r.value_deg, 1) });
    case 'following_error':
      return t('cmk.reason.following_error', { joint: r.joint, error: decimal(r.error_deg, 1) });
    case 'collision':
      return t('cmk.reason.collision', { first: r.parts[0], second: r.parts[1] });
    case 'gripper_timeout':
      return t('cmk.reason.gripper_timeout', { channel: channelName(r.channel), percent: decimal(r.percent, 1) });
    default:
      return fallback || r.reason;
  }
}

/// A refusal's params in words: the command, the mode it needs, the recording, angles to 0.1°.
function wordedParams(params = {}) {
  const words = { ...params };
  for (const [name, value] of Object.entries(params)) {
    if (name.endsWith('_deg') && typeof value === 'number') words[name] = decimal(value, 1);
  }
  if (params.command) words.command = commandName(params.command);
  if (params.needs) words.needs = modeName(params.needs);
  if (params.what) words.what = word('cmk.recording_kind', params.what);
  return words;
}

/// A refusal of `kind` worded with `params`; `fallback` when the catalogue has no wording of it,
/// or its wording needs params that are not there (an event names only the command).
function refusalKind(kind, params, fallback) {
  const text = has(`error.${kind}`) ? t(`error.${kind}`, wordedParams(params)) : fallback;
  return /\{\w+\}/.test(text) ? fallback : text;
}

/// An error as this page says it: the catalogue's wording of its kind, else the server's.
function refusal(error) {
  if (!(error instanceof ApiError)) return String((error && error.message) || error);
  return errorText({ kind: error.kind, message: error.message, params: wordedParams(error.params) });
}

const endKind = (end) => (typeof end === 'string' ? end : end && end.end);

/// How an automatic run ended: the state's `{ end: KIND, reason? }`, or an event's KIND alone.
function runEnd(end) {
  const kind = endKind(end);
  const reason = end && end.reason;
  if (kind === 'stopped' && reason) return t('cmk.run.stopped', { reason: stopText(reason) });
  if (kind === 'refused' && reason) {
    // The loop's refusal: `{ kind, …params }`, or its English sentence.
    const refused = typeof reason === 'object' ? refusalKind(reason.kind, { command: 'run', ...reason }, reason.kind) : reason;
    return t('cmk.run.refused', { reason: refused });
  }
  return word('cmk.run.end', kind);
}

/// An event of the log in words, from its kind and params; the server's English for a kind
/// this page does not know.
function eventText(event) {
  const p = event.params || {};
  switch (event.kind) {
    case 'mode_changed':
      return t('cmk.event.mode_changed', { from: modeName(p.from), to: modeName(p.to) });
    case 'lifecycle':
      return t('cmk.event.lifecycle', { from: word('cmk.lifecycle', p.from), to: word('cmk.lifecycle', p.to) });
    case 'link':
      return p.connected ? t('cmk.event.link_up', { connections: p.connections }) : t('cmk.event.link_down');
    case 'stopped':
      return t('cmk.event.stopped', { reason: stopText(p.reason, p.text || event.text) });
    case 'stop_cleared':
      return t('cmk.event.stop_cleared');
    case 'refused':
      return refusalKind(p.reason_kind, p, event.text);
    case 'run_finished':
      return endKind(p.end) === 'completed'
        ? t('cmk.event.run_completed', { points: p.points, duration: decimal(p.duration_s, 1) })
        : t('cmk.event.run_ended', { end: runEnd(p.end) });
    case 'self_test_finished':
      return t(p.ok ? 'cmk.event.self_test_passed' : 'cmk.event.self_test_failed');
    case 'unreachable':
      return t('cmk.event.unreachable');
    case 'channel_fault': {
      const fault = typeof p.fault === 'object' && p.fault ? p.fault.fault : p.fault;
      return t('cmk.event.channel_fault', { channel: channelName(p.channel), fault: word('cmk.fault', fault) });
    }
    default:
      return event.text;
  }
}

// --- What the page says ----------------------------------------------------------------------

/// Says `text` in `panel`'s message line (`said-PANEL`) and in the header; red when `error`.
function tell(panel, text, error = false) {
  if (!text) return;
  const line = $(`said-${panel}`);
  line.textContent = text;
  line.classList.toggle('error', error);
  say(text, error);
}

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
  page.id = me.id;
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
addEventListener('pageshow', (event) => event.persisted && identify().catch((e) => tell('mode', refusal(e), true)));

/// Sends one command with the operator's credentials. A server that forgot the operator (it
/// restarted) gets this tab registered again; a lock the server says this page does not hold
/// is dropped.
async function command(op, fields = {}) {
  const body = () => ({ operator: page.operator, lock: page.lock, op, ...fields });
  try {
    return await post('/api/cmk/command', body());
  } catch (e) {
    if (!(e instanceof ApiError)) throw e;
    if (e.kind === 'not_authenticated') {
      dropLock();
      await identify();
      return post('/api/cmk/command', body());
    }
    if (e.kind === 'not_holder') dropLock();
    throw e;
  }
}

/// Sends `op` and says, in `panel`'s line, why it was refused or what it did (`success(answer)`;
/// by default the catalogue's `cmk.done.OP`).
async function act(panel, op, fields = {}, success = () => word('cmk.done', op, '')) {
  try {
    const answer = (await command(op, fields)) || {};
    tell(panel, success(answer));
    return answer;
  } catch (e) {
    tell(panel, refusal(e), true);
    return undefined;
  }
}

function dropLock() {
  page.lock = null;
  clearInterval(page.beating);
  page.beating = null;
  render();
}

async function takeLock() {
  const answer = await act('mode', 'take_lock');
  if (!answer || !answer.lock) return;
  page.lock = answer.lock;
  clearInterval(page.beating);
  page.beating = setInterval(async () => {
    try {
      await command('heartbeat');
    } catch (e) {
      dropLock();
      tell('mode', t('cmk.lock.lost', { why: refusal(e) }), true);
    }
  }, HEARTBEAT_MS);
  render();
}

async function releaseLock() {
  await act('mode', 'release_lock');
  dropLock();
}

// --- The panels' parts, built once -------------------------------------------------------------

/// The channels' bars: the slave's beside the master's, with the zero line at 0 V.
function buildBars([lo, hi]) {
  const short = (i) => (SHORT_NAMES[i] ? t(SHORT_NAMES[i]) : `J${(i % 8) + 1}`);
  const zero = `${(100 * -lo) / (hi - lo)}%`;
  const bar = (i) =>
    el(
      'div',
      { class: 'bar', title: channelName(i) },
      el('span', { class: 'label' }, `${i} ${short(i)}`),
      el('span', { class: 'track' }, el('span', { class: 'zero', style: { left: zero } }), el('span', { class: 'fill', id: `bar-${i}` })),
      el('span', { class: 'volts', id: `volts-${i}` }),
    );
  $('bars').replaceChildren(
    el('div', { class: 'muted' }, t('cmk.bars.slave')),
    el('div', { class: 'muted' }, t('cmk.bars.master')),
    ...[0, 1, 2, 3, 4, 5, 6, 7].flatMap((i) => [bar(i), bar(i + 8)]),
  );
}

/// The master panel's sliders, within the joint limits (and 0–100 % for the gripper); Enter
/// in a value moves the master.
function buildMaster(limits) {
  const slider = (i, name, [lo, hi], step, unit) => {
    const range = el('input', { type: 'range', id: `master-${i}`, min: lo, max: hi, step });
    const value = el('input', { type: 'number', id: `master-value-${i}`, step: 'any', 'data-enter': 'master-send' });
    range.oninput = () => (value.value = range.value);
    value.onchange = () => (range.value = value.value);
    return el('label', {}, name, range, value, unit);
  };
  $('master-sliders').replaceChildren(
    ...limits.map((limit, i) => slider(i, JOINTS[i], limit, 0.5, '°')),
    slider(6, t('cmk.gripper'), [0, 100], 1, '%'),
  );
}

/// The master panel's targets from readings, within the sliders' ranges (a gripper reads a
/// little past 100 % when closed, which the server would refuse as a target).
function setMaster(joints, gripper) {
  const ranges = [...page.state.limits_deg, [0, 100]];
  [...joints, gripper].map((v, i) => Math.min(ranges[i][1], Math.max(ranges[i][0], v))).forEach((v, i) => {
    $(`master-${i}`).value = v;
    $(`master-value-${i}`).value = fmt(v, 1);
  });
}

/// A table row's numbers after its label cell (the cells are made on first use).
function fillRow(row, values, digits = 2) {
  while (row.cells.length <= values.length) row.append(el('td'));
  values.forEach((v, i) => {
    set(row.cells[i + 1], { textContent: fmt(v, digits) });
  });
}

// --- What the server sends ---------------------------------------------------------------------

/// A state is taken as it comes (its events at once, so that none is missed) and shown paced:
/// the newest, in a frame, leaving most of the main thread to the heartbeat and the operator
/// however loaded the machine (see `paced`).
function onState(state) {
  const first = !page.state;
  page.state = state;
  if (first) {
    buildBars(state.ad_range_v);
    buildMaster(state.limits_deg);
  }
  takeEvents(state);
  renderSoon();
}

const renderSoon = paced(render);

/// Everything shown comes from the last state; the page adds only its own lock's buttons.
function render() {
  const state = page.state;
  if (!state) return;
  const holder = state.holder;
  const mine = page.lock !== null && !!holder && holder.alive && page.id !== null && holder.id === page.id;
  renderStopBar(state, mine);
  renderLines(state, mine);
  renderControls(state, mine);
  const s = state.snapshot;
  if (!s) return;
  renderJoints(state, s);
  showBars(s.analog_in_v, state.ad_range_v);
  renderAutomatic(state, s.status);
  renderRecording(state);
  renderSelfTest(state);
  renderCalibration(state.calibration);
  renderMaster(state, s, mine);
}

function renderStopBar(state, mine) {
  const stop = state.stop;
  const emergency = !!(stop && stop.emergency);
  $('stopbar').classList.toggle('emergency', emergency);
  $('stopbar').classList.toggle('protective', !!stop && !emergency);
  const reason = state.snapshot && state.snapshot.stop ? state.snapshot.stop.reason : null;
  set($('stop-state'), { textContent: stop ? t(emergency ? 'cmk.stop.emergency' : 'cmk.stop.protective', { reason: stopText(reason, stop.text) }) : t('cmk.stop.none') });
  set($('estop-reset'), { hidden: !emergency, disabled: !mine });
  set($('acknowledge'), { hidden: !stop || emergency, disabled: !mine });
}

/// The stop bar's lines: pressure, KMC, mode, the lock's holder, the I/O and the cell.
function renderLines(state, mine) {
  const lines = state.lines;
  set($('pressure'), {
    textContent: t(lines ? (lines.pressure_ok ? 'cmk.pressure.on' : 'cmk.pressure.off') : 'cmk.pressure.unknown'),
    className: lines && lines.pressure_ok ? 'on' : 'off',
  });
  const kmc = lines
    ? [t(lines.kmc_computer ? 'cmk.kmc.computer' : 'cmk.kmc.master'), lines.master_cut ? t('cmk.kmc.cut') : null].filter(Boolean).join(' · ')
    : t('cmk.kmc.unknown');
  set($('kmc'), { textContent: kmc });
  set($('mode'), { textContent: t('cmk.mode.shown', { mode: modeName(state.mode) }) });
  const lifecycle = state.snapshot?.lifecycle;
  set($('lifecycle'), {
    textContent: lifecycle ? t('cmk.lifecycle.shown', { state: word('cmk.lifecycle', lifecycle) }) : '—',
    className: lifecycle === 'error' || lifecycle === 'unconfigured' ? 'off' : '',
  });
  const holder = state.holder;
  const held = holder
    ? [t('cmk.holder', { name: holder.name }), holder.alive ? null : t('cmk.holder.lapsed'), mine ? t('cmk.holder.you') : null].filter(Boolean).join(' ')
    : t('cmk.holder.free');
  set($('holder'), { textContent: held });
  set($('io'), { textContent: state.io });
  set($('cell'), { textContent: t('cmk.cell', { cell: state.cell }) });
}

/// The modes' buttons and every control that needs the lock.
function renderControls(state, mine) {
  for (const button of document.querySelectorAll('#modes button')) {
    button.classList.toggle('on', button.dataset.mode === state.mode);
    set(button, { disabled: !mine });
  }
  set($('take-lock'), { disabled: mine });
  set($('release-lock'), { disabled: !mine });
  for (const b of document.querySelectorAll('.needs-lock')) set(b, { disabled: !mine });
}

function renderJoints(state, s) {
  const rows = $('joints-table').tBodies[0].rows;
  fillRow(rows[0], s.slave_deg);
  fillRow(rows[1], s.master_deg);
  fillRow(rows[2], s.reference_deg);
  fillRow(rows[3], s.tracking_error_deg);
  set($('animation-row'), { hidden: !state.animation });
  if (state.animation) fillRow(rows[4], state.animation.joints_deg);
  fillRow($('tcp-row'), s.tcp);
  const status = t('cmk.joints.status', {
    gripper: decimal(s.gripper_percent, 1),
    rotation: decimal(s.rotation_deg, 1),
    cycle: s.cycle,
    period: decimal(s.period_s * 1000, 1),
    read: decimal(s.io_read_us / 1000, 2),
    overruns: s.overruns,
  });
  set($('gripper-state'), { textContent: status });
}

function showBars(volts, [lo, hi]) {
  volts.forEach((v, i) => {
    const bar = $(`bar-${i}`);
    const from = Math.min(0, v) - lo;
    // To 0.1 % of the track: a finer change is below a pixel, and would still cost a layout.
    set(bar.style, { left: `${((100 * from) / (hi - lo)).toFixed(1)}%`, width: `${((100 * Math.abs(v)) / (hi - lo)).toFixed(1)}%` });
    set($(`volts-${i}`), { textContent: fmt(v, 3) });
  });
}

const errors = (values) => values.map((e) => fmt(e, 2)).join(' ');

function renderAutomatic(state, status) {
  if (status.mode === 'automatic') {
    const phase = word('cmk.phase', status.phase);
    set($('progress'), { value: status.progress });
    set($('progress-text'), { textContent: t('cmk.progress', { item: status.item, items: status.items, phase, percent: fmt(100 * status.progress, 0) }) });
    set($('run-error'), { textContent: t('cmk.progress.error', { errors: errors(status.max_tracking_error_deg) }) });
  } else {
    set($('progress'), { value: 0 });
    set($('run-error'), { textContent: '' });
    set($('progress-text'), { textContent: idleProgress(status) });
  }
  const run = state.run;
  const summary = run
    ? t('cmk.run.summary', { end: runEnd(run.end), points: run.points, items: run.items, duration: decimal(run.duration_s, 1), errors: errors(run.max_tracking_error_deg) })
    : '';
  set($('run-summary'), { textContent: summary });
}

// What the progress line says outside automatic runs: the self-test's step, or whether the
// slave follows the master (it holds until the master is brought to it, §6's bumpless switch).
function idleProgress(status) {
  if (status.mode === 'self_test') return t('cmk.progress.self_test', { step: status.step, steps: status.steps });
  if (status.mode === 'master_slave') return t(status.aligned ? 'cmk.progress.follows' : 'cmk.progress.align');
  return '—';
}

function renderRecording(state) {
  set($('recording'), { textContent: state.recording ? t('cmk.recording.live', { path: state.recording }) : t('cmk.recording.none') });
  $('recording').classList.toggle('live', !!state.recording);
  set($('trajectory-recording'), { textContent: state.trajectory_recording ? t('cmk.recording.trajectory_live', { path: state.trajectory_recording }) : '' });
}

function renderSelfTest(state) {
  const report = state.self_test;
  if (!report) return;
  const key = JSON.stringify([report, state.self_test_tolerance_lsb]);
  if (key !== page.report) showReport(report, state.self_test_tolerance_lsb);
  page.report = key;
}

/// The self-test's table: each A/D channel's largest error against the tolerance (in two
/// halves, to fit), then the digital lines.
function showReport(report, tolerance) {
  const verdict = (ok) => (ok ? 'ok' : 'fail');
  const half = (channels) =>
    el(
      'table',
      { class: 'report' },
      el('thead', {}, el('tr', {}, el('th', { class: 'name' }, 'A/D'), channels.map((a) => el('th', {}, a.channel)))),
      el(
        'tbody',
        {},
        el('tr', {}, el('td', { class: 'name' }, t('cmk.self_test.max_error')), channels.map((a) => el('td', { class: verdict(a.ok) }, fmt(a.max_error_lsb, 1)))),
        el('tr', {}, el('td', { class: 'name' }, t('cmk.self_test.tolerance')), channels.map(() => el('td', {}, fmt(tolerance, 1)))),
      ),
    );
  const digital = el(
    'table',
    { class: 'report' },
    el('tbody', {}, el('tr', {}, el('td', { class: 'name' }, t('cmk.self_test.digital')), report.digital.map((d) => el('td', { class: verdict(d.ok) }, d.line)))),
  );
  $('self-test-result').textContent = t(report.ok ? 'cmk.self_test.passed' : 'cmk.self_test.failed');
  $('self-test-result').className = verdict(report.ok);
  $('self-test-table').replaceChildren(half(report.analog.slice(0, 8)), half(report.analog.slice(8)), digital);
}

function renderCalibration(calibration) {
  set($('calibration-file'), { textContent: t('cmk.calibration.file', { file: calibration.file || t('cmk.calibration.nominal') }) });
  const wizard = calibration.wizard;
  if (!wizard) {
    set($('calibration-step'), { textContent: t('cmk.calibration.idle') });
    return;
  }
  const done = Math.min(wizard.done + 1, wizard.steps);
  const step = wizard.step;
  const now = step
    ? t('cmk.calibration.step', { done, steps: wizard.steps, joint: step.joint + 1, end: word('cmk.calibration', step.end), mark: decimal(step.mark_deg, 1) })
    : t('cmk.calibration.all', { done, steps: wizard.steps });
  set($('calibration-step'), { textContent: now });
}

/// The virtual master's panel (none on a real device: its master moves by hand).
function renderMaster(state, s, mine) {
  const panel = state.master_panel;
  set($('master-note'), { textContent: t(panel === false ? 'cmk.master.real' : panel ? 'cmk.master.virtual' : 'cmk.master.unknown') });
  set($('master-send'), { disabled: !(panel && mine) });
  set($('master-cut'), { disabled: !panel, checked: !!(state.lines && state.lines.master_cut) });
  if (panel && !page.mastered) {
    page.mastered = true;
    setMaster(s.master_deg, s.gripper_percent);
  }
}

// --- The event log -----------------------------------------------------------------------------

/// True when `event` passes the log's filter (a kind, `alarm`, or none).
function shown(event, filter) {
  if (!filter) return true;
  return filter === 'alarm' ? !!event.alarm : event.kind === filter;
}

function countEvents() {
  const visible = log.items.filter(({ item }) => !item.hidden).length;
  $('events-count').textContent = t('cmk.events.count', { shown: visible, kept: log.items.length });
}

function filterEvents() {
  const filter = $('event-filter').value;
  for (const { event, item } of log.items) item.hidden = !shown(event, filter);
  countEvents();
}

/// Adds the events newer than the log's newest (newest on top), keeping the last 1000.
function appendEvents(events) {
  const fresh = events.filter((e) => e.seq > log.lastSeq).sort((a, b) => a.seq - b.seq);
  if (!fresh.length) return;
  const filter = $('event-filter').value;
  const items = fresh.map((event) => {
    const item = el('li', { class: event.alarm ? 'alarm' : null, 'data-kind': event.kind }, el('span', { class: 't' }, `${fmt(event.time_s, 1)} s`), ' ', eventText(event));
    item.hidden = !shown(event, filter);
    log.items.push({ event, item });
    return item;
  });
  $('events').prepend(...items.reverse());
  log.lastSeq = fresh[fresh.length - 1].seq;
  for (const { item } of log.items.splice(0, Math.max(0, log.items.length - EVENTS_KEPT))) item.remove();
  countEvents();
}

/// Asks for every kept event after the log's newest (once at a time); the server not
/// answering, the log goes on from `newest` (a state's), with the gap.
async function fetchEvents(newest = []) {
  if (log.fetching) return;
  log.fetching = true;
  try {
    const answer = await get(`/api/cmk/events?after=${log.lastSeq}`);
    appendEvents(answer.events);
  } catch (e) {
    appendEvents(newest);
    say(refusal(e), true);
  } finally {
    log.fetching = false;
  }
}

/// The state's newest events go to the log; a gap between them and the log (the first state,
/// a slow page, a lost connection) is filled from the server's backlog. A server that started
/// over (its seqs behind the log's) starts the log over too.
function takeEvents(state) {
  if (log.fetching) return;
  const events = state.events || [];
  const last = state.events_last_seq;
  if (last === undefined || last === null || last === log.lastSeq) return;
  if (last < log.lastSeq) {
    for (const { item } of log.items) item.remove();
    log.items = [];
    log.lastSeq = 0;
  }
  const oldest = events.reduce((seq, e) => Math.min(seq, e.seq), Infinity);
  if (oldest > log.lastSeq + 1) fetchEvents(events);
  else appendEvents(events);
}

$('event-filter').replaceChildren(
  el('option', { value: '' }, t('cmk.events.all')),
  el('option', { value: 'alarm' }, t('cmk.events.alarms')),
  ...EVENT_KINDS.map((kind) => el('option', { value: kind }, word('cmk.kind', kind))),
);
$('event-filter').onchange = filterEvents;

// --- What the operator does --------------------------------------------------------------

$('modes').replaceChildren(...MODES.map((mode) => el('button', { 'data-mode': mode, 'data-testid': `mode-${mode}` }, modeName(mode))));
$('modes').onclick = (event) => {
  const mode = event.target.dataset && event.target.dataset.mode;
  if (!mode) return;
  if (mode === 'automatic') return tell('mode', t('cmk.automatic.hint'));
  if (mode === 'self_test') return selfTest('mode');
  act('mode', 'set_mode', { mode }, () => t('cmk.done.set_mode', { mode: modeName(mode) }));
};
$('take-lock').onclick = takeLock;
$('release-lock').onclick = releaseLock;
$('estop').onclick = () => act('stop', 'emergency_stop');
$('estop-reset').onclick = () => act('stop', 'reset_emergency');
$('acknowledge').onclick = () => act('stop', 'acknowledge');

const space = () => document.querySelector('input[name=space]:checked').value;
function jog(axis, direction) {
  if (space() === 'joint') {
    const step_deg = direction * Number($('step-joint').value);
    const taken = () => t('cmk.done.jog', { axis: JOINTS[axis], step: `${step_deg > 0 ? '+' : ''}${decimal(step_deg, 1)}°` });
    return act('jog', 'jog', { jog: { space: 'joint', joint: axis, step_deg } }, taken);
  }
  const step = direction * Number($(axis < 3 ? 'step-linear' : 'step-angular').value);
  const taken = () => t('cmk.done.jog', { axis: CARTESIAN[axis], step: `${step > 0 ? '+' : ''}${decimal(step, 1)}${axis < 3 ? ' mm' : '°'}` });
  return act('jog', 'jog', { jog: { space: 'cartesian', axis, step, frame: $('frame').value } }, taken);
}

function buildJog() {
  const names = space() === 'joint' ? JOINTS : CARTESIAN;
  const button = (i, dir, sign) =>
    el('button', { class: 'needs-lock', 'data-axis': i, 'data-dir': dir, 'data-testid': `jog-${i}-${dir > 0 ? 'plus' : 'minus'}` }, `${names[i]} ${sign}`);
  $('jog-buttons').replaceChildren(...names.map((n, i) => el('span', { class: 'axis' }, button(i, -1, '−'), button(i, 1, '+'))));
  render();
}
$('jog-buttons').onclick = (event) => {
  const { axis, dir } = event.target.dataset || {};
  if (axis !== undefined) jog(Number(axis), Number(dir));
};
for (const radio of document.querySelectorAll('input[name=space]')) radio.onchange = buildJog;
for (const button of document.querySelectorAll('[data-gripper]')) {
  button.classList.add('needs-lock');
  const action = button.dataset.gripper;
  button.onclick = () => act('gripper', 'gripper', { action }, () => t('cmk.done.gripper', { action: t(`cmk.gripper.${action}`) }));
}

// Esc leaves a field and Enter applies it (the button its `data-enter` names, if any): either
// way the keys go back to the page. Outside the fields the keys jog.
document.addEventListener('keydown', (event) => {
  const field = event.target.closest && event.target.closest('input, select, textarea');
  if (field) {
    if (event.key !== 'Escape' && event.key !== 'Enter') return;
    event.preventDefault();
    field.blur();
    const target = event.key === 'Enter' && field.dataset.enter && $(field.dataset.enter);
    if (target && !target.disabled) target.click();
    return;
  }
  if (event.ctrlKey || event.altKey || event.metaKey) return;
  const key = KEYS[event.key.toLowerCase()];
  if (!key) return;
  event.preventDefault();
  jog(key[0], key[1]);
});

// The gamepad, polled while the space-mouse mode is on: its sticks go to the server as they
// are, and the server applies the deadband and the scale.
function pollGamepad() {
  const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
  const pad = pads[0];
  set($('gamepad'), { textContent: pad ? pad.id.slice(0, 40) : t('cmk.gamepad.none') });
  const driving = pad && page.lock && page.state && page.state.mode === 'space_mouse';
  if (!driving) return;
  const axes = pad.axes.slice(0, 8);
  const moving = axes.some((a) => Math.abs(a) > Number($('deadband').value));
  // A centred stick is sent until the server answers it, so the tool stops at once rather than
  // at the dead man's timeout. One command at a time: a slow server gets the sticks as they
  // are when it answered, and a moving command cannot overtake the centred one.
  if ((!moving && !page.gamepadActive) || page.gamepadSending) return;
  const settings = {
    deadband: Number($('deadband').value),
    linear_mm_s: Number($('scale-linear').value),
    angular_deg_s: Number($('scale-angular').value),
    frame: $('frame').value,
  };
  sendSticks(axes, settings, moving);
}

async function sendSticks(axes, settings, moving) {
  page.gamepadSending = true;
  try {
    await command('gamepad', { axes, settings });
    page.gamepadActive = moving;
  } catch (e) {
    tell('jog', refusal(e), true);
    // Refused, the command reached the server (which then moves nothing); unanswered, it is
    // sent again at the next poll.
    if (e instanceof ApiError && e.status > 0) page.gamepadActive = moving;
  } finally {
    page.gamepadSending = false;
  }
}
setInterval(pollGamepad, GAMEPAD_MS);

// Automatic: the task list.
function addTask(path = '', gripper = '') {
  const choices = ['', 'open', 'close', 'rotate'].map((action) => el('option', { value: action }, t(action ? `cmk.gripper.${action}` : 'cmk.gripper.none')));
  const select = el('select', { class: 'task-gripper' }, choices);
  select.value = gripper;
  const remove = el('button', { class: 'remove', title: t('cmk.tasks.remove') }, '✕');
  const row = el(
    'tr',
    {},
    el('td', { class: 'name' }, el('input', { class: 'path task-path', list: 'ref-files', placeholder: t('cmk.tasks.placeholder'), value: path })),
    el('td', { class: 'name' }, select),
    el('td', {}, remove),
  );
  remove.onclick = () => row.remove();
  $('tasks').tBodies[0].append(row);
}
$('add-task').onclick = () => addTask();
$('run').classList.add('needs-lock');
$('run').onclick = () => {
  const tasks = [...$('tasks').tBodies[0].rows]
    .map((row) => ({ path: row.querySelector('.task-path').value.trim(), gripper: row.querySelector('.task-gripper').value || null }))
    .filter((task) => task.path);
  act('automatic', 'run', { tasks, speed_percent: Number($('speed').value) }, () => t('cmk.done.run', { tasks: tasks.length }));
};

// Recording: what a recording command did, worded from the answer or from the path sent.
for (const id of ['record-start', 'record-stop', 'record-position', 'record-point', 'trajectory-start', 'trajectory-stop']) {
  $(id).classList.add('needs-lock');
}
const record = (op, fields = {}, success) => act('recording', op, fields, success);
const saved = (op, path) => (answer) => t(`cmk.done.${op}`, { path: answer.path || path, points: answer.points });
$('record-start').onclick = () => record('start_recording', { path: $('mcap-path').value }, saved('start_recording', $('mcap-path').value));
$('record-stop').onclick = () =>
  record('stop_recording', {}, ({ summary }) => (summary ? t('cmk.done.stop_recording.summary', summary) : t('cmk.done.stop_recording')));
$('record-position').onclick = () => record('record_position', { path: $('ref-path').value }, saved('record_position', $('ref-path').value));
$('record-point').onclick = () => record('record_point', { path: $('ref-path').value }, saved('record_point', $('ref-path').value));
$('trajectory-start').onclick = () =>
  record('record_trajectory', { path: $('ref-path').value, min_change_deg: Number($('min-change').value) }, saved('record_trajectory', $('ref-path').value));
$('trajectory-stop').onclick = () => record('stop_trajectory', {}, saved('stop_trajectory', (page.state && page.state.trajectory_recording) || ''));

// Self-test (from its panel, or the modes' button).
function selfTest(panel = 'self-test') {
  return act(panel, 'self_test', { tolerance_lsb: Number($('tolerance').value) });
}
$('self-test').classList.add('needs-lock');
$('self-test').onclick = () => selfTest();

// Calibration.
for (const id of ['calibration-start', 'calibration-record', 'calibration-back', 'calibration-cancel', 'calibration-finish', 'calibration-load']) {
  $(id).classList.add('needs-lock');
}
const calibrate = (op, fields) => act('calibration', op, fields, (answer) => t(`cmk.done.${op}`, { path: answer.path || (fields && fields.path) }));
$('calibration-start').onclick = () => calibrate('calibration_start');
$('calibration-record').onclick = () => calibrate('calibration_record');
$('calibration-back').onclick = () => calibrate('calibration_back');
$('calibration-cancel').onclick = () => calibrate('calibration_cancel');
$('calibration-finish').onclick = () => calibrate('calibration_finish', { path: $('calibration-path').value });
$('calibration-load').onclick = () => calibrate('calibration_load', { path: $('calibration-path').value });

// The master arm.
$('master-send').onclick = () => {
  const value = (i) => Number($(`master-value-${i}`).value);
  act('master', 'master', { target: { joints_deg: [0, 1, 2, 3, 4, 5].map(value), gripper_percent: value(6) } });
};
$('master-from-slave').onclick = () => page.state && page.state.snapshot && setMaster(page.state.snapshot.slave_deg, page.state.snapshot.gripper_percent);
$('master-cut').onchange = () => {
  const pressed = $('master-cut').checked;
  act('master', 'master_cut', { pressed }, () => t(pressed ? 'cmk.done.master_cut.pressed' : 'cmk.done.master_cut.released'));
};

// --- Start -----------------------------------------------------------------------------------

buildJog();
addTask();
columns(document.querySelector('.cmkpanels'), 400, 8);
try {
  await identify();
} catch (e) {
  tell('mode', refusal(e), true);
}
stream('/api/cmk/ws', { cmk: onState }, (up, socket) => {
  if (!up) return say(t('common.lost'), true);
  page.socket = socket;
  hello();
  // Events may have come and gone while the socket was down.
  fetchEvents();
});
get('/api/files')
  .then((files) => $('ref-files').replaceChildren(...files.filter((f) => f.kind === 'trajectory').map((f) => el('option', { value: f.path }))))
  .catch((e) => tell('automatic', refusal(e), true));
