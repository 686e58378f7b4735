// The browser suite's Trajeto, Obstáculo and Sistema scenarios (run by run.mjs).

import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, open, sleep, until } from './lib.mjs';
import { number, robotPixels, shoot } from './simula.mjs';

export const scenarios = {
  async 'a two-segment task planned on Trajeto opens in Simula'(context, server) {
    const page = await open(context, server, 'trajeto.html');
    await page.click('#new');
    await page.fill('#task-path', 'two.toml');
    await page.getByTestId('plan').click();
    const summary = await until(() => page.locator('#plan-summary').innerText(), (t) => /pontos/.test(t), 'planned');
    const points = Number(summary.split(' ')[0]);
    assert.ok(points > 40, `${points} points`);
    assert.equal(await page.locator('#report tbody tr').count(), 2, 'a report row per segment');
    await page.screenshot({ path: join(ARTIFACTS, 'trajeto-planned.png') });
    await page.click('#save');
    await until(() => page.locator('#message').innerText(), (m) => /two\.toml/.test(m), 'task saved');
    assert.match(readFileSync(join(server.root, 'two.toml'), 'utf8'), /\[\[segment\]\]/);
    await page.getByTestId('open-in-simula').click();
    await until(() => number(page, 'point-count'), (n) => n === points, 'Simula shows the planned trajectory');
    await until(() => robotPixels(page), (n) => n > 2000, 'the robot is drawn');
    await shoot(page, 'trajeto-in-simula');
  },

  async 'editing a primitive on Obstáculo changes its world coordinates'(context, server) {
    const page = await open(context, server, 'obstaculo.html', '&open=examples/cells/thesis/PAINEL31.DEF');
    const world = (k, i) => page.getByTestId(`world-${k}-${i}`).innerText();
    await until(() => world(1, 0), (x) => x === '700.00', 'Cilindro Superior at x = 700 in the world');
    // Typed key by key, slower than the page sends edits: the field keeps its focus.
    const z = page.locator('input[data-k="1"][data-local="2"]');
    await z.fill('');
    await z.pressSequentially('900', { delay: 200 });
    await until(() => world(1, 0), (x) => x === '800.00', 'moved 100 mm along its file z, which is the world x');
    await shoot(page, 'obstaculo');
    await page.click('#save');
    await until(() => page.locator('#message').innerText(), (m) => /salvo/.test(m), 'saved');
    assert.match(readFileSync(join(server.root, 'examples/cells/thesis/CILIND1.DEF'), 'utf8'), /900/);
  },
};
