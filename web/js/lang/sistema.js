// The Sistema page's strings (see catalogue.js).

export default {
  'sistema.simula': {
    en: 'graphical simulation: the trajectory in the cell, step by step, jog, editing, collisions',
    pt: 'simulação gráfica: a trajetória na célula, passo a passo, jog, edição, colisões',
  },
  'sistema.trajeto': {
    en: 'Cartesian tasks → joint trajectory; interpolation, filters, joining',
    pt: 'tarefas cartesianas → trajetória de juntas; interpolação, filtros, junção',
  },
  'sistema.obstaculo': {
    en: 'the work environment: .def files and cells, environment data',
    pt: 'o ambiente de trabalho: arquivos .def e células, dados do meio ambiente',
  },
  'sistema.cmk': {
    en: 'supervision and control of the hydraulic manipulator: modes, jog, automatic, recording, self-test, calibration',
    pt: 'supervisão e controle do manipulador hidráulico: modos, jog, automático, gravação, auto-teste, calibração',
  },
  'sistema.files': { en: 'Files in the root and of the built-in demo', pt: 'Arquivos na raiz e da demonstração embutida' },
  'sistema.no_files': { en: 'no .ref, .toml or .def file in the root', pt: 'nenhum arquivo .ref, .toml ou .def na raiz' },
  'sistema.opened': { en: 'Opened at start:', pt: 'Abertos no início:' },
  'sistema.robot': { en: 'Robot', pt: 'Robô' },
  'sistema.cell': { en: 'cell', pt: 'célula' },
  'sistema.no_cell': { en: 'none', pt: 'nenhuma' },
  'sistema.trajectory': { en: 'trajectory', pt: 'trajetória' },
  'sistema.points': { en: '({points} points)', pt: '({points} pontos)' },
  'sistema.root': { en: 'root', pt: 'raiz' },
  'sistema.tabs': { en: '{count} tabs open', pt: '{count} abas abertas' },
  'sistema.no_supervisor': { en: 'no supervisor', pt: 'sem supervisor' },
  'sistema.kind.trajectory': { en: 'trajectory', pt: 'trajetória' },
  'sistema.kind.trace': { en: 'trace', pt: 'traço' },
  'sistema.kind.task': { en: 'task', pt: 'tarefa' },
  'sistema.kind.cell': { en: 'cell', pt: 'célula' },
  'sistema.kind.definition': { en: 'definition', pt: 'definição' },
  'sistema.kind.other': { en: 'other', pt: 'outro' },
};
