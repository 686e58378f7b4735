// The catalogue: every string of the pages, `key: { en, pt }`, one part per page (lang/) and
// the parts every page shares. `e2e/catalogue.mjs` checks that each entry has both languages
// with the same parameters, and that every key a page uses is here.

import cmk from './lang/cmk.js';
import common from './lang/common.js';
import obstaculo from './lang/obstaculo.js';
import simula from './lang/simula.js';
import sistema from './lang/sistema.js';
import trajeto from './lang/trajeto.js';

export const CATALOGUE = Object.freeze({ ...common, ...sistema, ...simula, ...trajeto, ...obstaculo, ...cmk });
