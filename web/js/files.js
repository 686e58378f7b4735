// The files a console can open, as the pages offer them: those in the root and the built-in
// demo's (read-only: they open, and a save under another name writes a copy into the root).

import { el } from './dom.js';
import { t } from './i18n.js';

/// Fills `datalist` with the files of `kinds` in `files` (`GET /api/files`), built-in ones
/// labelled as such.
export function fillDatalist(datalist, files, kinds) {
  datalist.replaceChildren(
    ...files
      .filter((f) => kinds.includes(f.kind))
      .map((f) => el('option', { value: f.path, label: f.built_in ? `${f.path} · ${t('common.built_in')}` : null })),
  );
}

/// The mark a built-in file carries in a list.
export const builtInMark = () => el('span', { class: 'built-in', title: t('common.built_in_title'), 'data-testid': 'built-in' }, t('common.built_in'));
