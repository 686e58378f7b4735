// The Obstáculo page's strings (see catalogue.js).

export default {
  'obstaculo.view.plan': { en: 'Plan (XY)', pt: 'Planta (XY)' },
  'obstaculo.view.3d': { en: '3D', pt: '3D' },
  'obstaculo.view.front': { en: 'Front (−Y Z)', pt: 'Face (−Y Z)' },
  'obstaculo.view.left': { en: 'Left (−X Z)', pt: 'Esquerda (−X Z)' },
  'obstaculo.path_placeholder': { en: '.def file or .toml cell', pt: 'arquivo .def ou célula .toml' },
  'obstaculo.open': { en: 'Open', pt: 'Abrir' },
  'obstaculo.save': { en: 'Save', pt: 'Salvar' },
  'obstaculo.environment': { en: 'Environment data', pt: 'Dados do meio ambiente' },
  'obstaculo.environment_help': {
    en: 'Each primitive: its pose in its file (editable: x y z mm, ψ θ φ °) and its dimensions, and just below its pose in the world.',
    pt: 'Cada primitiva: pose no seu arquivo (editável: x y z mm, ψ θ φ °) e dimensões, e logo abaixo a pose no mundo.',
  },
  'obstaculo.new_primitive': { en: 'New primitive', pt: 'Nova primitiva' },
  'obstaculo.in': { en: 'in', pt: 'em' },
  'obstaculo.at_top': { en: '(new, at the top)', pt: '(nova no topo)' },
  'obstaculo.kind.box': { en: 'box', pt: 'caixa' },
  'obstaculo.kind.cylinder': { en: 'cylinder', pt: 'cilindro' },
  'obstaculo.kind.sphere': { en: 'sphere', pt: 'esfera' },
  'obstaculo.new_name': { en: 'New', pt: 'Nova' },
  'obstaculo.add': { en: 'Add', pt: 'Adicionar' },
  'obstaculo.keys': {
    en: 'F1–F7 views · PageUp/PageDown active view · + − zoom · arrows pan (B), turn the view (N), turn about Z (H) or Y (J) · P resets the view · Enter in the path opens it · Esc leaves a field',
    pt: 'F1–F7 vistas · PageUp/PageDown vista ativa · + − zoom · setas deslocam (B), giram a vista (N), giram em Z (H) ou em Y (J) · P zera a vista · Enter no caminho o abre · Esc sai de um campo',
  },
  'obstaculo.none_open': { en: 'no file open', pt: 'nenhum arquivo aberto' },
  'obstaculo.group': { en: 'group', pt: 'grupo' },
  'obstaculo.in_file': { en: 'file', pt: 'arquivo' },
  'obstaculo.in_world': { en: 'world', pt: 'mundo' },
  'obstaculo.remove': { en: 'remove', pt: 'remover' },
  'obstaculo.summary': {
    en: '{path}: {primitives} primitives in {groups} groups',
    pt: '{path}: {primitives} primitivas em {groups} grupos',
  },
  'obstaculo.summary_robot': {
    en: '{path}: {primitives} primitives in {groups} groups, robot {robot}',
    pt: '{path}: {primitives} primitivas em {groups} grupos, robô {robot}',
  },
  'obstaculo.status': { en: '{path} · {primitives} primitives', pt: '{path} · {primitives} primitivas' },
  'obstaculo.opened': { en: '{path} opened', pt: '{path} aberto' },
  'obstaculo.open_first': { en: 'open a file first', pt: 'abra um arquivo primeiro' },
  'obstaculo.save_copy': { en: 'Save a copy in the root', pt: 'Salvar cópia na raiz' },
  'obstaculo.save_copy_def': {
    en: 'writes this .def and the .def files it includes into the root folder, then opens the copy',
    pt: 'grava este .def e os arquivos .def que ele inclui na pasta raiz, e abre a cópia',
  },
  'obstaculo.save_copy_cell': {
    en: 'a cell’s parts are saved to the .def files they came from: open one of them to save a copy',
    pt: 'as partes de uma célula são salvas nos arquivos .def de onde vieram: abra um deles para salvar uma cópia',
  },
  'obstaculo.saved': { en: 'saved: {files}', pt: 'salvo: {files}' },
};
