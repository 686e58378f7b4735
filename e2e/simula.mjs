// The browser suite's Simula scenarios (run by run.mjs): the demo drawn, stepped, played,
// jogged, edited and saved.

import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, open, sleep, until } from './lib.mjs';

export const text = (page, id) => page.getByTestId(id).innerText();
export const number = async (page, id) => Number(await text(page, id));
export const numbers = async (page, id) => (await text(page, id)).trim().split(/\s+/).map(Number);

/// Pixels of the robot's colour in the views, read back right after a frame is drawn.
export function robotPixels(page) {
  return page.evaluate(() => {
    const viewer = window.trajeto.viewer;
    viewer.render();
    const gl = viewer.renderer.getContext();
    const [w, h] = [gl.drawingBufferWidth, gl.drawingBufferHeight];
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let count = 0;
    for (let i = 0; i < px.length; i += 4) {
      const [r, g, b] = [px[i], px[i + 1], px[i + 2]];
      if (r > 120 && r - b > 90 && g > 0.45 * r && g < 0.85 * r) count++;
    }
    return count;
  });
}

export async function simula(context, server) {
  const page = await open(context, server, 'simula.html');
  await until(() => number(page, 'point-count'), (n) => n === 813, 'the demo has 813 points');
  await until(() => robotPixels(page), (n) => n > 2000, 'the robot is drawn');
  return page;
}

export async function shoot(page, name) {
  await sleep(300);
  await page.screenshot({ path: join(ARTIFACTS, `${name}.png`) });
  for (const view of ['view-3d', 'view-plan', 'view-front', 'view-left']) {
    const element = page.getByTestId(view);
    if (await element.isVisible()) await element.screenshot({ path: join(ARTIFACTS, `${name}-${view}.png`) });
  }
}

export const goto = async (page, n) => {
  await page.getByTestId('goto-point').fill(String(n));
  await page.getByTestId('goto-point').press('Enter');
  await until(() => number(page, 'point-index'), (i) => i === n, `at point ${n}`);
  await page.locator('body').click({ position: { x: 5, y: 790 } });
};

export const scenarios = {
  async 'the demo opens with the robot drawn'(context, server) {
    const page = await simula(context, server);
    assert.equal(await number(page, 'point-index'), 1);
    assert.match(await text(page, 'collision'), /free/);
    assert.deepEqual(page.errors, []);
    await shoot(page, 'demo');
    // Table VII.1: F2 shows face and plan (and the 3D view in the free cell), F1 all three.
    await page.keyboard.press('F2');
    assert.ok(await page.getByTestId('view-front').isVisible());
    assert.ok(await page.getByTestId('view-plan').isVisible());
    assert.ok(!(await page.getByTestId('view-left').isVisible()));
    await page.keyboard.press('PageUp');
    assert.match(await page.locator('#layout').innerText(), /F2 · vista plan/);
    await page.keyboard.press('+');
    await page.keyboard.press('ArrowLeft');
    for (const mode of ['n', 'h', 'j']) {
      await page.keyboard.press(mode);
      await page.keyboard.press('ArrowRight');
      await page.keyboard.press('ArrowUp');
    }
    await shoot(page, 'layout-f2');
    await page.keyboard.press('p');
    await page.keyboard.press('F1');
    assert.ok(await page.getByTestId('view-left').isVisible());
    assert.deepEqual(page.errors, []);
  },

  async 'playing the trajectory advances the point index, Esc stops it'(context, server) {
    const page = await simula(context, server);
    await page.fill('#speed', '200');
    await page.getByTestId('play').click();
    await until(() => number(page, 'point-index'), (i) => i > 40, 'the point index advances');
    await page.keyboard.press('Escape');
    await sleep(200);
    const stopped = await number(page, 'point-index');
    await sleep(400);
    assert.equal(await number(page, 'point-index'), stopped, 'Esc stopped the playback');
    await page.keyboard.press('x');
    await until(() => number(page, 'point-index'), (i) => i === stopped + 1, 'X steps forward');
    await page.keyboard.press('z');
    await until(() => number(page, 'point-index'), (i) => i === stopped, 'Z steps back');
    await page.check('input[name=mode][value=manual]');
    await page.locator('body').click({ position: { x: 5, y: 790 } });
    await page.keyboard.press(' ');
    await until(() => number(page, 'point-index'), (i) => i === stopped + 1, 'space steps in manual mode');
  },

  async 'a colliding point of Simulation 3 shows collision, a free one free'(context, server) {
    const page = await simula(context, server);
    await goto(page, 200);
    await until(() => text(page, 'collision'), (t) => /collision/.test(t) && /robot\/robot/.test(t), 'point 200 collides');
    await shoot(page, 'collision-200');
    await goto(page, 1);
    await until(() => text(page, 'collision'), (t) => /free/.test(t), 'point 1 is free');
    // The whole trajectory: Table 8.5's self-collision interval, and a click jumps to it.
    await page.click('#check-all');
    const interval = page.locator('#intervals a', { hasText: 'robot/robot 183–285' });
    await interval.waitFor({ timeout: 15_000 });
    await interval.click();
    await until(() => number(page, 'point-index'), (i) => i === 183, 'the interval jumped to its first point');
    assert.match(await text(page, 'collision'), /collision/);
  },

  async 'jogging a joint and a Cartesian axis moves the arm'(context, server) {
    const page = await simula(context, server);
    await goto(page, 100);
    const q = await numbers(page, 'joints');
    await page.keyboard.press('i');
    await page.keyboard.press('1');
    await until(() => numbers(page, 'joints'), (v) => Math.abs(v[0] - (q[0] + 1)) < 0.011, 'joint 1 moved by +1°');
    const tcp = await numbers(page, 'tcp');
    await page.keyboard.press('l');
    await page.keyboard.press('3');
    await until(() => numbers(page, 'tcp'), (v) => Math.abs(v[2] - (tcp[2] + 10)) < 0.11, 'z moved by +10 mm');
    const after = await numbers(page, 'tcp');
    assert.ok(Math.abs(after[0] - tcp[0]) < 0.11 && Math.abs(after[1] - tcp[1]) < 0.11, 'x and y stayed');
    await page.keyboard.press('0');
    await until(() => numbers(page, 'joints'), (v) => v.every((x) => x === 0), '0 zeroes the joints');
  },

  async 'jogging into a panel shows the collision'(context, server) {
    const page = await simula(context, server);
    await goto(page, 40);
    await page.keyboard.press('l');
    let hit = false;
    for (let k = 0; k < 40 && !hit; k++) {
      const before = await text(page, 'tcp');
      await page.keyboard.press('1');
      await until(() => Promise.all([text(page, 'tcp'), page.locator('#message').innerText()]), ([t, m]) => t !== before || m, 'the jog answered');
      hit = /robot\/panel/.test(await text(page, 'collision'));
    }
    assert.ok(hit, 'pushing along +x from point 40 reaches Painel5p');
    assert.match(await text(page, 'collision'), /collision/);
    await shoot(page, 'jog-into-panel');
  },

  async 'insert and delete a point, save, read the file back'(context, server) {
    const page = await simula(context, server);
    let asked = 0;
    page.on('dialog', (dialog) => {
      asked++;
      dialog.accept();
    });
    await goto(page, 10);
    await page.keyboard.press('i');
    await page.keyboard.press('2');
    await page.click('#insert');
    await until(() => number(page, 'point-count'), (n) => n === 814, 'a point was inserted');
    assert.equal(await number(page, 'point-index'), 11);
    await page.click('#delete');
    await until(() => number(page, 'point-count'), (n) => n === 813, 'the point was deleted');
    await page.click('#undo');
    await until(() => number(page, 'point-count'), (n) => n === 814, 'undo puts it back');
    await page.fill('#save-path', 'saved.ref');
    await page.click('#save');
    await until(() => page.locator('#message').innerText(), (m) => /saved\.ref/.test(m), 'saved');
    const path = join(server.root, 'saved.ref');
    const rows = (file) => readFileSync(file, 'utf8').split('\n').filter((l) => /^-?\d/.test(l.trim()));
    assert.equal(rows(path).length, 814, 'the file has the 814 points');
    assert.match(readFileSync(path, 'utf8'), /simulation3\.toml/, 'its header names the cell');
    // Someone else changes the file: saving over it asks first (the dialog is accepted).
    writeFileSync(path, readFileSync(path, 'utf8').replace('nome da trajetoria      : saved', 'nome da trajetoria      : other'));
    await page.click('#delete');
    await until(() => number(page, 'point-count'), (n) => n === 813, 'deleted again');
    await page.fill('#save-path', '');
    await page.click('#save');
    await until(() => page.locator('#message').innerText(), (m) => /salvo em saved\.ref/.test(m), 'saved after asking');
    assert.equal(rows(path).length, 813);
    assert.equal(asked, 1, 'overwriting a file changed on disk was asked first');
    const download = page.waitForEvent('download');
    await page.click('#download');
    const file = await (await download).path();
    assert.equal(rows(file).length, 813, 'the download is the trajectory');
  },

};
