// The CMK pages' end-to-end scenarios, run by run.mjs against the same console: its virtual
// rig runs in process, behind the real Modbus driver, on its own clock. Every wait is for a
// state the page shows, with room for a loaded machine.

import assert from 'node:assert/strict';
import { existsSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, launch, open, until } from './lib.mjs';

const text = (page, id) => page.getByTestId(id).innerText();
/// The numbers of a table row the page shows, after its label.
const row = async (page, id) => (await page.getByTestId(id).locator('td').allInnerTexts()).slice(1).map(Number);
/// The slave's and the master's joints (deg), the tool's pose (x y z mm, ψ θ φ deg).
const slave = (page) => row(page, 'slave-deg');
const master = (page) => row(page, 'master-deg');
const tcp = (page) => row(page, 'tcp');
const near = (a, b, tolerance) => a.every((v, i) => Math.abs(v - b[i]) < tolerance);

async function cmk(context, server) {
  const page = await open(context, server, 'cmk.html');
  await until(() => text(page, 'mode'), (t) => /^mode \S/.test(t) && !/—/.test(t), 'the supervisor state arrives');
  return page;
}

/// The server's answer to the next command `op` the page sends (its response, refused or not).
const answered = (page, op) =>
  page.waitForResponse((r) => r.url().endsWith('/api/cmk/command') && r.request().postDataJSON()?.op === op, { timeout: 20_000 });

/// The page's newest snapshot of the supervisor (held as it came, before the page shows it).
const snapshot = (page) => page.evaluate(() => window.trajeto.page.state?.snapshot);

/// Takes the control lock; `words` are the page's for "(you)" and "no stop" (English unless
/// told). Each click is made with the button enabled and its answer waited for: a refusal (the
/// lock still held by a page of an earlier run or scenario, until its heartbeat lapses) is
/// waited out, and the click made again; a click that fails fails the test.
export async function takeControl(page, words = { you: '(you)', running: 'no stop' }) {
  const taking = Date.now() + 20_000;
  while (!(await text(page, 'holder')).includes(words.you)) {
    assert.ok(Date.now() < taking, `this page holds the lock: still ${await text(page, 'holder')} after 20000 ms`);
    const answer = answered(page, 'take_lock');
    await page.getByTestId('take-lock').click();
    if ((await answer).ok()) {
      await until(() => text(page, 'holder'), (h) => h.includes(words.you), 'the state names this page the holder');
    } else {
      await until(() => page.evaluate(() => !window.trajeto.page.state.holder?.alive), (free) => free, 'the lock is free or its heartbeat lapsed', 20_000);
    }
  }
  // A stop left by an earlier scenario (a lapsed heartbeat), or one a loaded machine's late
  // I/O answer causes meanwhile, is cleared: the button shown (reset or acknowledge) clicked,
  // and once the server took the click, the test waits until the page shows that stop gone (or
  // another one); a refused click is made again on a newer state.
  const clearing = Date.now() + 20_000;
  for (let shown = await text(page, 'stop-state'); !shown.includes(words.running); shown = await text(page, 'stop-state')) {
    assert.ok(Date.now() < clearing, `no stop in force: still ${shown} after 20000 ms`);
    const [button, op] = (await page.getByTestId('estop-reset').isVisible()) ? ['estop-reset', 'reset_emergency'] : ['acknowledge', 'acknowledge'];
    const before = await snapshot(page);
    const answer = answered(page, op);
    await page.getByTestId(button).click();
    if ((await answer).ok()) await explained(page, until(() => text(page, 'stop-state'), (t) => t !== shown, `the page shows the stop ${op} cleared`));
    else await until(() => snapshot(page), (s) => s.time_s > before.time_s, 'a newer state, to try again on');
  }
}

/// How far `of(snapshot)` (an array of numbers) goes over `window_s` of the supervisor's own
/// clock (the snapshots' `time_s`), from the page's newest snapshot on: a window that a stalled
/// page or a slow test does not shorten or stretch.
async function movedOver(page, of, window_s) {
  const first = await snapshot(page);
  const last = await until(() => snapshot(page), (s) => s.time_s >= first.time_s + window_s, `${window_s} s of the supervisor's clock`);
  return Math.hypot(...of(last).map((v, i) => v - of(first)[i]));
}

/// The event log's entries: `[kind, text, shown]` each, newest first.
const logged = (page) =>
  page.getByTestId('events').evaluate((list) => [...list.children].map((item) => [item.dataset.kind, item.textContent, !item.hidden]));

/// What does not fit at the page's viewport: the page itself scrolling, a box beyond the
/// viewport's sides (the event log, the header and the stop bar within it whole), a box whose
/// content overflows it. `whole`: every panel must be in view without scrolling the panels (at
/// 1280×800 they scroll beside the log, under the stop bar).
const misfits = (page, whole) =>
  page.evaluate((whole) => {
    const [width, height] = [innerWidth, innerHeight];
    const problems = [];
    const root = document.scrollingElement;
    if (root.scrollWidth > width || root.scrollHeight > height) problems.push(`the page scrolls: ${root.scrollWidth}×${root.scrollHeight}`);
    const name = (e) => e.id || e.className || e.tagName;
    const boxes = [...document.querySelectorAll('header, header > *, .stopbar, .stopbar > *, .cmkgrid, .card')];
    for (const box of boxes) {
      const r = box.getBoundingClientRect();
      const inView = r.top >= 0 && r.bottom <= height + 0.5;
      const fixed = !box.closest('.cmkgrid') || whole;
      if (r.left < -0.5 || r.right > width + 0.5 || (fixed && !inView)) problems.push(`${name(box)} is at ${Math.round(r.left)},${Math.round(r.top)}–${Math.round(r.right)},${Math.round(r.bottom)}`);
      // A line cut with an ellipsis on purpose (the header's message: the panel's line has it whole).
      const cut = getComputedStyle(box).textOverflow === 'ellipsis';
      if (!cut && box.scrollWidth > box.clientWidth + 1) problems.push(`${name(box)} overflows: ${box.scrollWidth} > ${box.clientWidth} px wide`);
      if (box.matches('.card') && box.scrollHeight > box.clientHeight + 1) problems.push(`${name(box)} overflows: ${box.scrollHeight} > ${box.clientHeight} px high`);
    }
    const grid = document.querySelector('.cmkgrid');
    if (whole && grid.scrollHeight > grid.clientHeight + 1) problems.push(`the panels scroll: ${grid.scrollHeight} > ${grid.clientHeight} px`);
    return problems;
  }, whole);

/// Waits for `waiting`; a failure carries what the page said meanwhile (a refusal or a stop says
/// why in the event log and the message line).
async function explained(page, waiting) {
  try {
    return await waiting;
  } catch (e) {
    const events = (await text(page, 'events')).split('\n').slice(0, 20).join(' | ');
    throw new Error(`${e.message}; events: ${events}; message: ${await page.locator('#message').innerText()}`);
  }
}

async function mode(page, name, shown) {
  await explained(page, page.getByTestId(`mode-${name}`).click());
  await explained(page, until(() => text(page, 'mode'), (t) => t === `mode ${shown}`, `mode ${shown}`));
  // The loop's lifecycle follows: inactive when idle, active when a mode drives.
  const lifecycle = name === 'idle' ? 'loop inactive' : 'loop active';
  await explained(page, until(() => text(page, 'lifecycle'), (t) => t === lifecycle, lifecycle));
}

async function leave(page) {
  await mode(page, 'idle', 'idle');
  await page.getByTestId('release-lock').click();
  await until(() => text(page, 'holder'), (t) => /free/.test(t), 'the lock is free');
}

const shoot = (page, name) => page.screenshot({ path: join(ARTIFACTS, `${name}.png`) });

export const scenarios = {
  async 'CMK: record a position and an MCAP, jog away, run the position back in automatic mode'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await page.getByTestId('record-start').click();
    await until(() => text(page, 'recording'), (t) => t === 'recording cmk.mcap', 'the MCAP recording runs');
    await mode(page, 'keyboard', 'keyboard');
    const home = await slave(page);
    await page.fill('#ref-path', 'home.ref');
    await page.click('#record-position');
    await until(() => text(page, 'said-recording'), (m) => /position saved in home\.ref/.test(m), 'the position is saved');
    await page.getByTestId('jog-0-plus').click();
    await explained(page, until(() => slave(page), (q) => Math.abs(q[0] - (home[0] + 2)) < 0.4, 'J1 moved away by +2°', 20_000));
    await page.locator('#tasks .task-path').first().fill('home.ref');
    await page.locator('#tasks .task-gripper').first().selectOption('open');
    await page.getByTestId('run').click();
    await explained(page, until(() => text(page, 'run-summary'), (t) => /completed/.test(t), 'the run completed', 30_000));
    const back = await slave(page);
    assert.ok(Math.abs(back[0] - home[0]) < 0.5, `J1 is back at ${home[0]}: ${back[0]}`);
    await shoot(page, 'cmk-automatic');
    await page.getByTestId('record-stop').click();
    await until(() => text(page, 'recording'), (t) => t === 'no recording', 'the recording stopped');
    const mcap = join(server.root, 'cmk.mcap');
    assert.ok(existsSync(mcap) && statSync(mcap).size > 1000, 'the MCAP file is in the root');
    assert.ok(existsSync(join(server.root, 'home.ref')), 'the position file is in the root');
    assert.deepEqual(page.errors, []);
    await leave(page);
  },


  async 'CMK: take the lock, switch to keyboard, jog a joint by button and by key; another tab watches'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await mode(page, 'keyboard', 'keyboard');
    await until(() => text(page, 'pressure'), (t) => t === 'pressure on', 'the pressure is up');
    const before = await slave(page);
    await page.getByTestId('jog-0-plus').click();
    await explained(page, until(() => slave(page), (q) => Math.abs(q[0] - (before[0] + 2)) < 0.4, 'J1 moved by +2°', 20_000));
    // Enter in a field applies it and gives the keys back to the page; so does Esc.
    await page.locator('#step-joint').fill('2');
    await page.locator('#step-joint').press('Enter');
    await page.keyboard.press('w');
    await explained(page, until(() => slave(page), (q) => Math.abs(q[1] - (before[1] + 2)) < 0.4, 'the W key moved J2 by +2°', 20_000));
    await page.locator('#deadband').focus();
    await page.keyboard.press('Escape');
    await page.keyboard.press('s');
    await explained(page, until(() => slave(page), (q) => Math.abs(q[1] - before[1]) < 0.4, 'after Esc, the S key moved J2 back', 20_000));
    assert.equal(await page.evaluate(() => document.activeElement.tagName), 'BODY', 'no field keeps the focus');
    const watcher = await cmk(context, server);
    const me = await page.locator('#me').innerText();
    await until(() => text(watcher, 'holder'), (t) => t === `control: ${me}`, 'the other tab sees who holds the lock');
    assert.ok(!(await watcher.getByTestId('mode-keyboard').isEnabled()), 'a watcher cannot switch modes');
    assert.ok(!(await watcher.getByTestId('jog-0-plus').isEnabled()), 'nor jog');
    await shoot(page, 'cmk-keyboard');
    await shoot(watcher, 'cmk-watcher');
    assert.deepEqual(page.errors, []);
    assert.deepEqual(watcher.errors, []);
    await leave(page);
  },

  async 'CMK: a gamepad in space-mouse mode moves the tool along x, and a centred stick stops it'(context, server) {
    const page = await cmk(context, server);
    // A standard-layout pad whose axes the test sets: the page polls navigator.getGamepads.
    await page.evaluate(() => {
      window.testPad = { id: 'test pad (standard)', connected: true, mapping: 'standard', axes: [0, 0, 0, 0], buttons: [] };
      Object.defineProperty(navigator, 'getGamepads', { configurable: true, value: () => [window.testPad] });
    });
    await until(() => text(page, 'gamepad'), (t) => t === 'test pad (standard)', 'the page sees the pad');
    await takeControl(page);
    await mode(page, 'space_mouse', 'space mouse');
    const before = await tcp(page);
    // A small deflection: 0.3 past a 0.15 deadband is 18 mm/s at the 100 mm/s scale, so that
    // the time a loaded machine takes to see the 10 mm and centre the stick does not carry the
    // tool into the valve panel ahead of it (at full deflection a second is 100 mm).
    await page.evaluate(() => { window.testPad.axes = [0.3, 0, 0, 0]; });
    const moved = await explained(page, until(() => tcp(page), (p) => p[0] - before[0] > 10, 'the tool moved 10 mm along +x', 20_000));
    const drift = Math.abs(moved[1] - before[1]) + Math.abs(moved[2] - before[2]);
    assert.ok(drift < moved[0] - before[0], `mostly along x: ${before} → ${moved}`);
    // Centred, the stick is sent as such (again until the server answers), and the tool
    // stops: within 20 s, half a second of the supervisor's clock in which it goes less than
    // 0.5 mm. Still at the stick's 18 mm/s it would go 9 mm in one; it slows through a few
    // such windows (the servos lag their reference).
    const centred = page.waitForResponse((r) => r.url().endsWith('/api/cmk/command') && r.request().postDataJSON()?.axes?.every((a) => a === 0), { timeout: 20_000 });
    await page.evaluate(() => { window.testPad.axes = [0, 0, 0, 0]; });
    assert.ok((await explained(page, centred)).ok(), 'the centred stick was taken');
    await explained(page, until(() => movedOver(page, (s) => s.tcp.slice(0, 3), 0.5), (mm) => mm < 0.5, 'the tool stops once the stick is centred', 20_000));
    assert.deepEqual(page.errors, []);
    await leave(page);
  },

  async 'CMK: the emergency stop latches with the pressure off, and resets'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await mode(page, 'keyboard', 'keyboard');
    await until(() => text(page, 'pressure'), (t) => t === 'pressure on', 'the pressure is up');
    await page.getByTestId('estop').click();
    await until(() => text(page, 'stop-state'), (t) => /EMERGENCY LATCHED/.test(t) && /operator/.test(t), 'the page shows the stop latched');
    await until(() => text(page, 'pressure'), (t) => t === 'pressure off', "the rig's pressure is off");
    assert.ok(await page.getByTestId('estop-reset').isVisible(), 'the reset is offered');
    // Latched: a mode switch is refused, and does not bring the pressure back.
    await page.getByTestId('mode-keyboard').click();
    await until(() => text(page, 'said-mode'), (t) => /the arm is stopped/.test(t), 'the switch is refused');
    assert.match(await text(page, 'pressure'), /pressure off/);
    await shoot(page, 'cmk-emergency');
    await page.getByTestId('estop-reset').click();
    await until(() => text(page, 'stop-state'), (t) => /no stop/.test(t), 'reset');
    assert.ok(!(await page.getByTestId('estop-reset').isVisible()), 'the reset is gone');
    await mode(page, 'keyboard', 'keyboard');
    await until(() => text(page, 'pressure'), (t) => t === 'pressure on', 'the pressure is back');
    assert.deepEqual(page.errors, []);
    await leave(page);
  },

  async 'CMK: with the operator table filled first, a fresh page stops the arm'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await mode(page, 'keyboard', 'keyboard');
    await until(() => text(page, 'pressure'), (t) => t === 'pressure on', 'the pressure is up');
    // A script registers more operators than the table holds, and none of them leaves.
    const headers = { Authorization: `Bearer ${server.token}`, 'Content-Type': 'application/json' };
    for (let k = 0; k < 1100; k++) {
      const answer = await fetch(`${server.base}/api/cmk/operators`, { method: 'POST', headers, body: '{}' });
      assert.equal(answer.status, 200, `join ${k}: ${await answer.text()}`);
    }
    const fresh = await cmk(context, server);
    await until(() => text(fresh, 'cell'), (t) => /kraft\.toml/.test(t), 'the page names the guarded cell');
    await fresh.getByTestId('estop').click();
    await until(() => text(fresh, 'stop-state'), (t) => /EMERGENCY LATCHED/.test(t), 'the fresh page shows the stop latched');
    await until(() => text(fresh, 'pressure'), (t) => t === 'pressure off', "the rig's pressure is off");
    await until(() => text(page, 'stop-state'), (t) => /EMERGENCY LATCHED/.test(t), 'the holder sees it too');
    await shoot(fresh, 'cmk-estop-full-table');
    await page.getByTestId('estop-reset').click();
    await until(() => text(page, 'stop-state'), (t) => /no stop/.test(t), 'the holder resets it');
    assert.deepEqual(page.errors, []);
    assert.deepEqual(fresh.errors, []);
    await leave(page);
  },

  async 'CMK: the self-test fills its table, the master arm leads the slave'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await page.getByTestId('self-test').click();
    await explained(page, until(() => text(page, 'self-test-result'), (t) => t === 'passed', 'the self-test passed', 30_000));
    assert.equal(await page.locator('#self-test-table td.ok').count(), 32, '16 A/D channels and 16 lines ok');
    // The master is brought to where the slave is before it takes over (an earlier scenario
    // may have moved the slave away from it), as an operator would.
    await page.click('#master-from-slave');
    await page.getByTestId('master-send').click();
    const aligned = until(async () => [await master(page), await slave(page)], ([m, q]) => near(m, q, 1), 'the master is where the slave is', 20_000);
    await explained(page, aligned);
    await mode(page, 'master_slave', 'master-slave');
    const before = await slave(page);
    const target = before[0] + 6;
    await page.locator('#master-value-0').fill(String(target));
    await page.getByTestId('master-send').click();
    await explained(page, until(() => slave(page), (q) => Math.abs(q[0] - target) < 1, 'the slave follows the master to J1 + 6°', 20_000));
    assert.equal(await text(page, 'progress'), 'master-slave: the slave follows the master');
    await shoot(page, 'cmk-master-selftest');
    // A master left 15° away does not take the slave with a jump: the slave holds, and the page
    // says to align the master first.
    await mode(page, 'idle', 'idle');
    const held = await slave(page);
    await page.locator('#master-value-0').fill(String(held[0] + 15));
    await page.getByTestId('master-send').click();
    await explained(page, until(() => master(page), (m) => Math.abs(m[0] - (held[0] + 15)) < 1, 'the master is 15° away'));
    await mode(page, 'master_slave', 'master-slave');
    await explained(page, until(() => text(page, 'progress'), (t) => /align the master/.test(t), 'the page asks to align the master'));
    // Held over a second of the supervisor's clock: following a master 15° away at the
    // servos' gain (15°/s per degree of error), the slave would have gone most of the way.
    const drifted = await movedOver(page, (s) => s.slave_deg, 1);
    assert.ok(drifted < 1, `the slave held: it went ${drifted}°`);
    assert.ok(Math.abs((await slave(page))[0] - held[0]) < 1, 'the slave is where it was');
    await page.click('#master-from-slave');
    await page.getByTestId('master-send').click();
    await explained(page, until(() => text(page, 'progress'), (t) => /follows the master/.test(t), 'aligned, the slave follows'));
    assert.deepEqual(page.errors, []);
    await leave(page);
  },

  async 'CMK: a refused mode switch and an out-of-range jog say why beside their controls; a lost lock is not claimed, a forgotten operator registers again'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await page.getByTestId('estop').click();
    await until(() => text(page, 'stop-state'), (t) => /EMERGENCY LATCHED/.test(t), 'the stop latched');
    await page.getByTestId('mode-keyboard').click();
    const said = await explained(
      page,
      until(() => text(page, 'said-mode'), (t) => /^the mode switch was refused: the arm is stopped/.test(t), 'the refusal beside the mode buttons'),
    );
    assert.ok(await page.getByTestId('said-mode').evaluate((line) => line.classList.contains('error')), 'in red');
    assert.equal(await text(page, 'message'), said, 'the header says the same, not "you hold the control lock"');
    assert.equal(await text(page, 'mode'), 'mode idle');
    await until(() => text(page, 'lifecycle'), (t) => t === 'loop error', 'a latched stop is the lifecycle\'s error');
    await page.getByTestId('estop-reset').click();
    await until(() => text(page, 'stop-state'), (t) => /no stop/.test(t), 'reset');
    await mode(page, 'keyboard', 'keyboard');
    const before = await slave(page);
    await page.fill('#step-joint', '1e9');
    await page.getByTestId('jog-0-plus').click();
    await explained(page, until(() => text(page, 'said-jog'), (t) => /joint step.*1000000000/.test(t), 'the refusal beside the jog buttons'));
    assert.ok(Math.abs((await slave(page))[0] - before[0]) < 0.5, 'J1 did not sweep to its limit');
    await shoot(page, 'cmk-refusals');
    await page.fill('#step-joint', '2');
    await page.getByTestId('jog-0-plus').click();
    await until(() => text(page, 'said-jog'), (t) => t === 'J1 +2.0° taken', 'a jog that goes through replaces the refusal');
    // A lock the server does not know (one that lapsed, say): the next heartbeat is refused, and
    // the page stops claiming the lock.
    await page.evaluate(() => {
      window.trajeto.page.lock = 'lapsed';
    });
    await until(() => text(page, 'said-mode'), (t) => /does not hold the control lock/.test(t), 'the page says it lost the lock');
    assert.doesNotMatch(await text(page, 'holder'), /\(you\)/);
    assert.ok(!(await page.getByTestId('mode-idle').isEnabled()), 'its mode buttons are off');
    // An operator the server does not know (it restarted, say): the page registers again and
    // the command goes through.
    const known = await text(page, 'me');
    await page.evaluate(() => {
      window.trajeto.page.operator = 'forgotten';
    });
    await takeControl(page);
    assert.notEqual(await text(page, 'me'), known, 'a new operator');
    assert.deepEqual(page.errors, []);
    await leave(page);
  },

  async 'CMK: the event log keeps more than 12 events, filters them by kind, and a fresh page loads them all'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    for (let k = 0; k < 8; k++) {
      await mode(page, 'keyboard', 'keyboard');
      await mode(page, 'idle', 'idle');
    }
    await page.getByTestId('estop').click();
    await until(() => text(page, 'stop-state'), (t) => /EMERGENCY LATCHED/.test(t), 'the stop latched');
    const all = await until(() => logged(page), (items) => items.filter(([kind]) => kind === 'mode_changed').length >= 16, '16 mode changes logged');
    assert.ok(all.length > 12, `more than 12 events: ${all.length}`);
    assert.match(all.find(([kind]) => kind === 'mode_changed')[1], /mode (keyboard|idle) → (keyboard|idle)/);
    await page.getByTestId('event-filter').selectOption('stopped');
    const stops = (await logged(page)).filter(([, , shown]) => shown);
    assert.ok(stops.length >= 1 && stops.every(([kind]) => kind === 'stopped'), `only the stops: ${JSON.stringify(stops)}`);
    assert.match(stops[0][1], /stopped: emergency stop from an operator/);
    assert.match(await text(page, 'events-count'), new RegExp(`^${stops.length} of \\d+$`));
    await page.getByTestId('event-filter').selectOption('mode_changed');
    const changes = (await logged(page)).filter(([, , shown]) => shown);
    assert.ok(changes.length >= 16 && changes.every(([kind]) => kind === 'mode_changed'), 'only the mode changes');
    const box = await page.getByTestId('events-card').boundingBox();
    assert.ok(box.y >= 0 && box.y + box.height <= 800 && box.x + box.width <= 1280, `the log is within 1280×800: ${JSON.stringify(box)}`);
    await shoot(page, 'cmk-events');
    await page.getByTestId('event-filter').selectOption('');
    await page.getByTestId('estop-reset').click();
    await until(() => text(page, 'stop-state'), (t) => /no stop/.test(t), 'reset');
    // A page opened now gets the backlog, more than the 32 events a state carries.
    const kept = (await logged(page)).length;
    const fresh = await cmk(context, server);
    await until(() => logged(fresh), (items) => items.length >= kept, `the fresh page shows the ${kept} events`);
    // A page that missed more events than a state carries (here it held the states' back, as a
    // busy page would) fills the gap from the backlog.
    await page.evaluate(async () => {
      const { page: self, log } = window.trajeto;
      log.fetching = true;
      for (let k = 0; k < 40; k++) {
        const body = JSON.stringify({ operator: self.operator, lock: self.lock, op: 'set_mode', mode: k % 2 ? 'idle' : 'keyboard' });
        await fetch('/api/cmk/command', { method: 'POST', headers: { 'content-type': 'application/json' }, body });
      }
      log.fetching = false;
    });
    await explained(page, until(() => logged(page), (items) => items.length >= kept + 40, `the 40 mode changes after the ${kept} events`));
    assert.deepEqual(page.errors, []);
    assert.deepEqual(fresh.errors, []);
    await leave(page);
  },

  async 'CMK: at 1280×800 and 1920×1080 nothing overflows or clips, and the event log is in view'(context, server) {
    const page = await cmk(context, server);
    await until(() => slave(page), (q) => q.length === 6, 'the joints are shown');
    for (const [width, height] of [[1280, 800], [1920, 1080]]) {
      await page.setViewportSize({ width, height });
      const problems = await misfits(page, width >= 1920);
      assert.deepEqual(problems, [], `at ${width}×${height}: ${problems.join('; ')}`);
      await shoot(page, `cmk-${width}x${height}`);
    }
    await page.setViewportSize({ width: 1280, height: 800 });
    assert.deepEqual(page.errors, []);
  },

  async 'CMK: in Portuguese (pt-BR) the page, its refusals and its events are worded in Portuguese'(context, server) {
    const portuguese = await launch('pt-BR');
    try {
      const page = await open(portuguese, server, 'cmk.html');
      await until(() => text(page, 'mode'), (t) => /^modo \S/.test(t) && !/—/.test(t), 'the state arrives');
      assert.equal(await page.locator('html').getAttribute('lang'), 'pt');
      assert.equal(await page.getByTestId('estop').innerText(), 'PARADA DE EMERGÊNCIA');
      assert.equal(await page.locator('#mode-card h2').innerText(), 'Modo e controle');
      await takeControl(page, { you: '(você)', running: 'nenhuma parada' });
      await page.getByTestId('mode-keyboard').click();
      await explained(page, until(() => text(page, 'mode'), (t) => t === 'modo teclado', 'keyboard mode'));
      await until(() => text(page, 'events'), (t) => /modo parado → teclado/.test(t), 'the event in Portuguese');
      await page.getByTestId('estop').click();
      await until(() => text(page, 'stop-state'), (t) => t === 'EMERGÊNCIA TRAVADA: parada de emergência de um operador', 'the stop in Portuguese');
      await page.getByTestId('mode-keyboard').click();
      await until(() => text(page, 'said-mode'), (t) => /^o supervisor recusou a troca de modo: o braço está parado/.test(t), 'the refusal in Portuguese');
      await until(() => text(page, 'events'), (t) => /o braço parou: parada de emergência/.test(t), 'the stop logged in Portuguese');
      const problems = await misfits(page, false);
      assert.deepEqual(problems, [], `the Portuguese words fit at 1280×800: ${problems.join('; ')}`);
      await shoot(page, 'cmk-pt');
      await page.getByTestId('estop-reset').click();
      await until(() => text(page, 'stop-state'), (t) => t === 'em operação: nenhuma parada', 'reset');
      await page.getByTestId('release-lock').click();
      await until(() => text(page, 'holder'), (t) => t === 'controle livre', 'the lock is free');
      assert.deepEqual(page.errors, []);
    } finally {
      await portuguese.close();
    }
  },
};
