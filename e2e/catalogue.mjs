// The catalogue's own test (no browser): every entry has its English and its Portuguese with
// the same `{parameters}`, and every key a page names (`t('…')`, `data-i18n="…"`) is in it.

import assert from 'node:assert/strict';
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { REPO } from './lib.mjs';

const WEB = join(REPO, 'web');

export async function checkCatalogue() {
  const { CATALOGUE } = await import(join(WEB, 'js/catalogue.js'));
  const params = (text) => [...text.matchAll(/\{(\w+)\}/g)].map((m) => m[1]).sort();
  for (const [key, entry] of Object.entries(CATALOGUE)) {
    assert.deepEqual(Object.keys(entry).sort(), ['en', 'pt'], `${key}: an entry has en and pt`);
    for (const language of ['en', 'pt']) {
      assert.ok(typeof entry[language] === 'string' && entry[language].trim(), `${key}: ${language} is empty`);
    }
    assert.deepEqual(params(entry.pt), params(entry.en), `${key}: the two languages take the same parameters`);
  }
  const files = [
    ...readdirSync(join(WEB, 'js')).filter((f) => f.endsWith('.js')).map((f) => join(WEB, 'js', f)),
    ...readdirSync(WEB).filter((f) => f.endsWith('.html')).map((f) => join(WEB, f)),
  ];
  const used = new Set();
  for (const file of files) {
    const text = readFileSync(file, 'utf8');
    for (const m of text.matchAll(/\bt\(\s*'([\w.-]+)'/g)) used.add(m[1]);
    for (const m of text.matchAll(/data-i18n(?:-title|-placeholder)?="([\w.-]+)"/g)) used.add(m[1]);
  }
  const missing = [...used].filter((k) => !Object.hasOwn(CATALOGUE, k));
  assert.deepEqual(missing, [], 'every key the pages use is in the catalogue');
  return { entries: Object.keys(CATALOGUE).length, used: used.size };
}
