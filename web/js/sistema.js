// Sistema, the launcher: the robot, the cell, the files in the root, each opened in its page.

import { attempt, get, navigation, rewriteUrl } from './api.js';

const PAGES = {
  trajectory: ['simula', 'Simula'],
  task: ['trajeto', 'Trajeto'],
  cell: ['obstaculo', 'Obstáculo'],
  definition: ['obstaculo', 'Obstáculo'],
};
const escape = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

rewriteUrl({});
navigation(null);

function link(file) {
  const page = PAGES[file.kind];
  if (!page) return `<span class="kind">${file.kind}</span>${escape(file.path)}`;
  return `<span class="kind">${file.kind}</span><a href="${page[0]}.html?open=${encodeURIComponent(file.path)}">${escape(file.path)}</a> → ${page[1]}`;
}

attempt(async () => {
  const info = await get('/api/info');
  const opened = info.opened.length
    ? `<div>Abertos no início: ${info.opened.map((f) => link(f)).join(' · ')}</div>`
    : '';
  document.getElementById('about').innerHTML = `
    <div>Robô <b>${escape(info.robot)}</b> · célula <b>${escape(info.cell || 'nenhuma')}</b> ·
    trajetória <b>${escape(info.trajectory || '—')}</b> (${info.points} pontos) · raiz <b>${escape(info.root)}</b> ·
    ${info.sessions} abas abertas · trajeto ${escape(info.version)}</div>
    <div>CMK: <b>${escape(info.cmk || 'sem supervisor')}</b></div>${opened}`;
  document.getElementById('go-cmk').classList.toggle('disabled', !info.cmk);
  const files = await get('/api/files');
  document.getElementById('files').innerHTML = files.length
    ? files.map((f) => `<li>${link(f)}</li>`).join('')
    : '<li>nenhum arquivo .ref, .toml ou .def na raiz</li>';
});
