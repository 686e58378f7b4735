// The strings every page shares, and the wording of the server's errors by `kind` (see
// catalogue.js and README, "Console errors"). CMK's own kinds are worded in cmk.js.

export default {
  'common.language': { en: 'Language of the pages', pt: 'Idioma das páginas' },
  'common.lost': { en: 'connection lost; reconnecting…', pt: 'conexão perdida; reconectando…' },
  'common.built_in': { en: 'built in, read-only', pt: 'embutido, só leitura' },
  'common.built_in_title': {
    en: 'a file of the built-in demo, not on disk: it opens, and "save as" writes a copy into the root',
    pt: 'um arquivo da demonstração embutida, fora do disco: abre, e "salvar como" grava uma cópia na raiz',
  },
  'error.network': {
    en: 'the console does not answer ({detail}): is trajeto serve still running?',
    pt: 'o console não responde ({detail}): o trajeto serve ainda está rodando?',
  },
  'error.no_session': {
    en: 'this tab’s session is gone (left idle too long): reload the page',
    pt: 'a sessão desta aba expirou (ficou ociosa demais): recarregue a página',
  },
  'error.too_many_sessions': {
    en: 'too many tabs are open on this console ({max}): close one and reload',
    pt: 'abas demais abertas neste console ({max}): feche uma e recarregue',
  },
  'error.busy': {
    en: 'this tab is already running a job: wait for it or cancel it',
    pt: 'esta aba já executa uma tarefa: aguarde ou cancele',
  },
  'error.bad_json': { en: 'the console did not understand the request: {detail}', pt: 'o console não entendeu o pedido: {detail}' },
  // Simula's jogs and edits and CMK's jogs alike (a `command` param only from CMK).
  'error.beyond_limit': {
    en: 'J{joint} would go to {value_deg}°, beyond its limits ({min_deg}° to {max_deg}°)',
    pt: 'a J{joint} iria a {value_deg}°, além dos limites ({min_deg}° a {max_deg}°)',
  },
  'error.no_joint': { en: 'the arm has no joint {joint}', pt: 'o braço não tem a junta {joint}' },
  'error.bad_value': {
    en: '{field} = {value} is out of range ({range})',
    pt: '{field} = {value} está fora da faixa ({range})',
  },
  'error.no_file': { en: '{path}: no such file', pt: '{path}: arquivo inexistente' },
  'error.bad_file': { en: '{path}: {problem}', pt: '{path}: {problem}' },
  'error.exists': {
    en: '{path} exists: save again to overwrite it, or choose another name',
    pt: '{path} já existe: salve de novo para sobrescrevê-lo, ou escolha outro nome',
  },
  'error.built_in': {
    en: '{path} is a built-in demo file and read-only: save it under another name (it is written into the root)',
    pt: '{path} é um arquivo da demonstração embutida, só leitura: salve com outro nome (ele é gravado na raiz)',
  },
  'error.outside_root': {
    en: '{path} is outside the console’s root directory',
    pt: '{path} está fora do diretório raiz do console',
  },
  'error.unauthorized': {
    en: 'this page has no valid token: open the address trajeto serve printed',
    pt: 'esta página não tem um token válido: abra o endereço que o trajeto serve mostrou',
  },
  'error.cross_origin': {
    en: 'the console answers only its own pages',
    pt: 'o console só responde às suas próprias páginas',
  },
  'error.timed_out': {
    en: 'the request took longer than {limit_s} s and was dropped',
    pt: 'o pedido levou mais de {limit_s} s e foi abandonado',
  },
  'error.wrong_extension': { en: '{path}: this file must be a .{extension}', pt: '{path}: este arquivo deve ser um .{extension}' },
  'error.no_file_named': { en: 'no file named: type a file’s name first', pt: 'nenhum arquivo indicado: digite primeiro o nome de um arquivo' },
  'error.not_a_task': { en: 'not a task: {problem}', pt: 'não é uma tarefa: {problem}' },
  'error.job_stopped': {
    en: 'the {job} stopped after {points} points: {reason}',
    pt: 'o trabalho ({job}) parou após {points} pontos: {reason}',
  },
  'error.too_many_parts': { en: 'a scene has at most {limit} primitives', pt: 'uma cena tem no máximo {limit} primitivas' },
  'error.bad_primitive': {
    en: '{part}: {field} = {value} is out of range ({range})',
    pt: '{part}: {field} = {value} está fora da faixa ({range})',
  },
  'error.no_page': { en: 'nothing at {path}', pt: 'nada em {path}' },
  'error.internal': {
    en: 'the console failed inside ({what}, a bug): see its terminal',
    pt: 'o console falhou internamente ({what}, um defeito): veja o seu terminal',
  },
};
