// The strings every page shares, and the wording of the server's errors by `kind` (see
// catalogue.js and README, "Console errors").

export default {
  'common.language': { en: 'Language of the pages', pt: 'Idioma das páginas' },
  'common.lost': { en: 'connection lost; reconnecting…', pt: 'conexão perdida; reconectando…' },
  'error.network': {
    en: 'the console does not answer ({detail}): is trajeto serve still running?',
    pt: 'o console não responde ({detail}): o trajeto serve ainda está rodando?',
  },
};
