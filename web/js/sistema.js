// Sistema, the launcher: the robot, the cell, the files in the root and the built-in demo's
// (marked read-only), each opened in its page.

import { attempt, get, navigation, rewriteUrl } from './api.js';
import { el } from './dom.js';
import { builtInMark } from './files.js';
import { t } from './i18n.js';

const PAGES = {
  trajectory: ['simula', 'Simula'],
  task: ['trajeto', 'Trajeto'],
  cell: ['obstaculo', 'Obstáculo'],
  definition: ['obstaculo', 'Obstáculo'],
};
const KINDS = ['trajectory', 'trace', 'task', 'cell', 'definition', 'other'];

rewriteUrl({});
navigation(null);

/// A file's kind, its name linked to the page that opens it, and its mark when built in.
function link(file) {
  const page = PAGES[file.kind];
  const kind = el('span', { class: 'kind' }, KINDS.includes(file.kind) ? t(`sistema.kind.${file.kind}`) : file.kind);
  const mark = file.built_in ? builtInMark() : null;
  if (!page) return [kind, file.path, mark];
  return [kind, el('a', { href: `${page[0]}.html?open=${encodeURIComponent(file.path)}` }, file.path), ` → ${page[1]}`, mark];
}

attempt(async () => {
  const info = await get('/api/info');
  const b = (text) => el('b', {}, text);
  const about = [
    el(
      'div',
      {},
      `${t('sistema.robot')} `, b(info.robot),
      ` · ${t('sistema.cell')} `, b(info.cell || t('sistema.no_cell')),
      ` · ${t('sistema.trajectory')} `, b(info.trajectory || '—'), ` ${t('sistema.points', { points: info.points })}`,
      ` · ${t('sistema.root')} `, b(info.root),
      ` · ${t('sistema.tabs', { count: info.sessions })} · trajeto ${info.version}`,
    ),
    el('div', {}, 'CMK: ', b(info.cmk || t('sistema.no_supervisor'))),
  ];
  if (info.opened.length) {
    about.push(el('div', {}, `${t('sistema.opened')} `, info.opened.flatMap((f, i) => [i ? ' · ' : '', ...link(f)])));
  }
  document.getElementById('about').replaceChildren(...about);
  document.getElementById('go-cmk').classList.toggle('disabled', !info.cmk);
  const files = await get('/api/files');
  document.getElementById('files').replaceChildren(
    ...(files.length ? files.map((f) => el('li', { 'data-testid': 'file' }, link(f))) : [el('li', {}, t('sistema.no_files'))]),
  );
});
