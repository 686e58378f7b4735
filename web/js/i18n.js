// One language at a time. Every string a page shows comes from the catalogue (`catalogue.js`)
// in English and Portuguese; the language is the one chosen in the header's switch, or else
// the browser's first (Portuguese for `pt…`, English otherwise). The pages keep the thesis's
// names (Sistema, Simula, Trajeto, Obstáculo, CMK) in both.
//
// The server words its errors in English for API users and adds a `kind` and `params`; the
// pages word them from the catalogue's `error.KIND` entry, and fall back to the server's
// sentence for a kind the catalogue does not know.

import { CATALOGUE } from './catalogue.js';

const STORED = 'trajeto.language';
export const LANGUAGES = { en: 'English', pt: 'Português' };

function chosen() {
  let stored = null;
  try {
    stored = localStorage.getItem(STORED);
  } catch {
    // Storage refused (a private window): the browser's language.
  }
  if (stored && LANGUAGES[stored]) return stored;
  const first = (navigator.languages && navigator.languages[0]) || navigator.language || 'en';
  return first.toLowerCase().startsWith('pt') ? 'pt' : 'en';
}

/// The page's language: `en` or `pt`.
export const language = chosen();
document.documentElement.lang = language;

/// A number as the language writes it in a sentence (a comma for Portuguese decimals).
function wordNumber(value) {
  return language === 'pt' && typeof value === 'number' ? String(value).replace('.', ',') : String(value);
}

/// The catalogue's text for `key` in the page's language, with `{name}` replaced by
/// `params.name`. An unknown key shows as itself (the catalogue test lists every key used).
export function t(key, params = {}) {
  const entry = CATALOGUE[key];
  const text = entry ? entry[language] : key;
  return text.replace(/\{(\w+)\}/g, (whole, name) => (name in params ? wordNumber(params[name]) : whole));
}

/// True when the catalogue has `key`.
export const has = (key) => Object.hasOwn(CATALOGUE, key);

/// An error as the page shows it: the catalogue's wording of the server's `kind`, or the
/// server's own sentence.
export function errorText(error) {
  const key = `error.${error.kind}`;
  return error.kind && has(key) ? t(key, error.params || {}) : error.message;
}

/// Fills the page's static text: `data-i18n` (the text), `data-i18n-title` and
/// `data-i18n-placeholder`.
export function translate(root = document) {
  for (const element of root.querySelectorAll('[data-i18n]')) element.textContent = t(element.dataset.i18n);
  for (const element of root.querySelectorAll('[data-i18n-title]')) element.title = t(element.dataset.i18nTitle);
  for (const element of root.querySelectorAll('[data-i18n-placeholder]')) element.placeholder = t(element.dataset.i18nPlaceholder);
}

/// The header's language switch: the choice is kept for every page and the page reloads in it.
export function languageSwitch(header = document.querySelector('header')) {
  if (!header || header.querySelector('#language')) return;
  const select = document.createElement('select');
  select.id = 'language';
  select.dataset.testid = 'language';
  select.title = t('common.language');
  for (const [code, name] of Object.entries(LANGUAGES)) select.add(new Option(name, code, false, code === language));
  select.onchange = () => {
    try {
      localStorage.setItem(STORED, select.value);
    } catch {
      return;
    }
    location.reload();
  };
  header.append(select);
}
