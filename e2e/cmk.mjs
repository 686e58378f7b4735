// The CMK pages' end-to-end scenarios, run by run.mjs against the same console: its virtual
// rig runs in process, behind the real Modbus driver, on its own clock. Every wait is for a
// state the page shows, with room for a loaded machine.

import assert from 'node:assert/strict';
import { existsSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, open, sleep, until } from './lib.mjs';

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
  await until(() => text(page, 'mode'), (t) => /modo \S/.test(t) && !/—/.test(t), 'the supervisor state arrives');
  return page;
}

/// Takes the control lock (the previous scenario's page may hold it until its heartbeat lapses).
async function takeControl(page) {
  await until(
    async () => {
      const holder = await text(page, 'holder');
      // A click may race the state that an earlier click's answer brings (the button then
      // turns disabled before this one lands): it is given up, and the holder read again.
      const button = page.getByTestId('take-lock');
      if (!/você/.test(holder) && (await button.isEnabled())) await button.click({ timeout: 1000 }).catch(() => {});
      return holder;
    },
    (h) => /você/.test(h),
    'this page holds the lock',
    20_000,
  );
  // A stop left by an earlier scenario (a lapsed heartbeat) is cleared first.
  for (const button of ['acknowledge', 'estop-reset']) {
    if (await page.getByTestId(button).isVisible()) await page.getByTestId(button).click({ timeout: 1000 }).catch(() => {});
  }
  await until(() => text(page, 'stop-state'), (t) => /nenhuma parada/.test(t), 'no stop in force');
}

/// Waits for `waiting`; a failure carries what the page said meanwhile (a refusal or a stop says
/// why in the event log and the message line).
async function explained(page, waiting) {
  try {
    return await waiting;
  } catch (e) {
    throw new Error(`${e.message}; events: ${await text(page, 'events')}; message: ${await page.locator('#message').innerText()}`);
  }
}

async function mode(page, name, shown) {
  await page.getByTestId(`mode-${name}`).click();
  await explained(page, until(() => text(page, 'mode'), (t) => t === `modo ${shown}`, `mode ${shown}`));
}

async function leave(page) {
  await mode(page, 'idle', 'parado');
  await page.getByTestId('release-lock').click();
  await until(() => text(page, 'holder'), (t) => /livre/.test(t), 'the lock is free');
}

const shoot = async (page, name) => {
  await sleep(300);
  await page.screenshot({ path: join(ARTIFACTS, `${name}.png`) });
};

export const scenarios = {
  async 'CMK: record a position and an MCAP, jog away, run the position back in automatic mode'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await page.getByTestId('record-start').click();
    await until(() => text(page, 'recording'), (t) => t === 'gravando cmk.mcap', 'the MCAP recording runs');
    await mode(page, 'keyboard', 'teclado');
    const home = await slave(page);
    await page.fill('#ref-path', 'home.ref');
    await page.click('#record-position');
    await until(() => page.locator('#message').innerText(), (m) => /home\.ref/.test(m), 'the position is saved');
    await page.getByTestId('jog-0-plus').click();
    await until(() => slave(page), (q) => Math.abs(q[0] - (home[0] + 2)) < 0.4, 'J1 moved away by +2°', 20_000);
    await page.locator('#tasks .task-path').first().fill('home.ref');
    await page.locator('#tasks .task-gripper').first().selectOption('open');
    await page.getByTestId('run').click();
    await until(() => text(page, 'run-summary'), (t) => /concluída/.test(t), 'the run completed', 30_000);
    const back = await slave(page);
    assert.ok(Math.abs(back[0] - home[0]) < 0.5, `J1 is back at ${home[0]}: ${back[0]}`);
    await shoot(page, 'cmk-automatic');
    await page.getByTestId('record-stop').click();
    await until(() => text(page, 'recording'), (t) => t === 'sem gravação', 'the recording stopped');
    const mcap = join(server.root, 'cmk.mcap');
    assert.ok(existsSync(mcap) && statSync(mcap).size > 1000, 'the MCAP file is in the root');
    assert.ok(existsSync(join(server.root, 'home.ref')), 'the position file is in the root');
    assert.deepEqual(page.errors, []);
    await leave(page);
  },


  async 'CMK: take the lock, switch to keyboard, jog a joint by button and by key; another tab watches'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await mode(page, 'keyboard', 'teclado');
    await until(() => text(page, 'pressure'), (t) => t === 'pressão ligada', 'the pressure is up');
    const before = await slave(page);
    await page.getByTestId('jog-0-plus').click();
    await until(() => slave(page), (q) => Math.abs(q[0] - (before[0] + 2)) < 0.4, 'J1 moved by +2°', 20_000);
    await page.locator('body').click({ position: { x: 5, y: 790 } });
    await page.keyboard.press('w');
    await until(() => slave(page), (q) => Math.abs(q[1] - (before[1] + 2)) < 0.4, 'the W key moved J2 by +2°', 20_000);
    const watcher = await cmk(context, server);
    const me = await page.locator('#me').innerText();
    await until(() => text(watcher, 'holder'), (t) => t === `controle: ${me}`, 'the other tab sees who holds the lock');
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
    await page.evaluate(() => { window.testPad.axes = [0.8, 0, 0, 0]; });
    const moved = await explained(page, until(() => tcp(page), (p) => p[0] - before[0] > 10, 'the tool moved 10 mm along +x', 20_000));
    const drift = Math.abs(moved[1] - before[1]) + Math.abs(moved[2] - before[2]);
    assert.ok(drift < moved[0] - before[0], `mostly along x: ${before} → ${moved}`);
    await page.evaluate(() => { window.testPad.axes = [0, 0, 0, 0]; });
    let last = await tcp(page);
    await until(
      async () => {
        await sleep(500);
        const now = await tcp(page);
        const step = Math.hypot(now[0] - last[0], now[1] - last[1], now[2] - last[2]);
        last = now;
        return step;
      },
      (step) => step < 0.5,
      'the tool stops once the stick is centred',
      20_000,
    );
    assert.deepEqual(page.errors, []);
    await leave(page);
  },

  async 'CMK: the emergency stop latches with the pressure off, and resets'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await mode(page, 'keyboard', 'teclado');
    await until(() => text(page, 'pressure'), (t) => t === 'pressão ligada', 'the pressure is up');
    await page.getByTestId('estop').click();
    await until(() => text(page, 'stop-state'), (t) => /EMERGÊNCIA TRAVADA/.test(t) && /operator/.test(t), 'the page shows the stop latched');
    await until(() => text(page, 'pressure'), (t) => t === 'pressão desligada', "the rig's pressure is off");
    assert.ok(await page.getByTestId('estop-reset').isVisible(), 'the reset is offered');
    // Latched: a mode switch does not bring the pressure back.
    await page.getByTestId('mode-keyboard').click();
    await sleep(500);
    assert.match(await text(page, 'pressure'), /desligada/);
    await shoot(page, 'cmk-emergency');
    await page.getByTestId('estop-reset').click();
    await until(() => text(page, 'stop-state'), (t) => /nenhuma parada/.test(t), 'reset');
    assert.ok(!(await page.getByTestId('estop-reset').isVisible()), 'the reset is gone');
    await mode(page, 'keyboard', 'teclado');
    await until(() => text(page, 'pressure'), (t) => t === 'pressão ligada', 'the pressure is back');
    assert.deepEqual(page.errors, []);
    await leave(page);
  },

  async 'CMK: with the operator table filled first, a fresh page stops the arm'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await mode(page, 'keyboard', 'teclado');
    await until(() => text(page, 'pressure'), (t) => t === 'pressão ligada', 'the pressure is up');
    // A script registers more operators than the table holds, and none of them leaves.
    const headers = { Authorization: `Bearer ${server.token}`, 'Content-Type': 'application/json' };
    for (let k = 0; k < 1100; k++) {
      const answer = await fetch(`${server.base}/api/cmk/operators`, { method: 'POST', headers, body: '{}' });
      assert.equal(answer.status, 200, `join ${k}: ${await answer.text()}`);
    }
    const fresh = await cmk(context, server);
    await until(() => text(fresh, 'cell'), (t) => /kraft\.toml/.test(t), 'the page names the guarded cell');
    await fresh.getByTestId('estop').click();
    await until(() => text(fresh, 'stop-state'), (t) => /EMERGÊNCIA TRAVADA/.test(t), 'the fresh page shows the stop latched');
    await until(() => text(fresh, 'pressure'), (t) => t === 'pressão desligada', "the rig's pressure is off");
    assert.match(await text(page, 'stop-state'), /EMERGÊNCIA TRAVADA/, 'the holder sees it too');
    await shoot(fresh, 'cmk-estop-full-table');
    await page.getByTestId('estop-reset').click();
    await until(() => text(page, 'stop-state'), (t) => /nenhuma parada/.test(t), 'the holder resets it');
    assert.deepEqual(page.errors, []);
    assert.deepEqual(fresh.errors, []);
    await leave(page);
  },

  async 'CMK: the self-test fills its table, the master arm leads the slave'(context, server) {
    const page = await cmk(context, server);
    await takeControl(page);
    await page.getByTestId('self-test').click();
    await explained(page, until(() => text(page, 'self-test-result'), (t) => t === 'aprovado', 'the self-test passed', 30_000));
    assert.equal(await page.locator('#self-test-table td.ok').count(), 32, '16 A/D channels and 16 lines ok');
    // The master is brought to where the slave is before it takes over (an earlier scenario
    // may have moved the slave away from it), as an operator would.
    await page.click('#master-from-slave');
    await page.getByTestId('master-send').click();
    const aligned = until(async () => [await master(page), await slave(page)], ([m, q]) => near(m, q, 1), 'the master is where the slave is', 20_000);
    await explained(page, aligned);
    await mode(page, 'master_slave', 'mestre-escravo');
    const before = await slave(page);
    const target = before[0] + 6;
    await page.locator('#master-value-0').fill(String(target));
    await page.getByTestId('master-send').click();
    await explained(page, until(() => slave(page), (q) => Math.abs(q[0] - target) < 1, 'the slave follows the master to J1 + 6°', 20_000));
    assert.equal(await text(page, 'progress'), 'mestre-escravo: o escravo segue o mestre');
    await shoot(page, 'cmk-master-selftest');
    // A master left 15° away does not take the slave with a jump: the slave holds, and the page
    // says to align the master first.
    await mode(page, 'idle', 'parado');
    const held = await slave(page);
    await page.locator('#master-value-0').fill(String(held[0] + 15));
    await page.getByTestId('master-send').click();
    await explained(page, until(() => master(page), (m) => Math.abs(m[0] - (held[0] + 15)) < 1, 'the master is 15° away'));
    await mode(page, 'master_slave', 'mestre-escravo');
    await explained(page, until(() => text(page, 'progress'), (t) => /alinhe o mestre/.test(t), 'the page asks to align the master'));
    await sleep(1000);
    assert.ok(Math.abs((await slave(page))[0] - held[0]) < 1, 'the slave held');
    await page.click('#master-from-slave');
    await page.getByTestId('master-send').click();
    await explained(page, until(() => text(page, 'progress'), (t) => /segue o mestre/.test(t), 'aligned, the slave follows'));
    assert.deepEqual(page.errors, []);
    await leave(page);
  },
};
