// @ts-check
// The appearance editor's page (spec §3.7.2–3.7.3, Fig. 3.7; docs/editor.md "Page" and "API").
// Plain JavaScript, type-checked by `tsc --checkJs` where TypeScript is installed (the JSDoc types
// below); no framework. Every change goes through the server's JSON API, whose reply is the new
// state; the page then shows it. window.appfabEditor exposes the timings the browser test reports.
'use strict';

/**
 * @typedef {{L: number, a: number, b: number}} Lab
 * @typedef {{rgb8: number[], clipped: boolean, excess: number}} Srgb
 * @typedef {{width_px: number, height_px: number, mm_per_px: number, clipped_columns: number,
 *            max_excess: number}} Preview
 * @typedef {{fractions: number[], rho: number[], lab: Lab, srgb: Srgb, mean_sigma_t_per_mm: number,
 *            profile_r_mm: number[], profile: number[][], available: boolean, reason: string,
 *            delta_e00_to_target: number | null, preview?: Preview, image?: string, image_data?: string,
 *            recipe: {thickness_mm?: number | null}}} RecipeState
 * @typedef {{name: string, kind: string, available: boolean, reason: string,
 *            state: RecipeState | null, image?: string | null, image_data?: string | null}} Variation
 * @typedef {{name: string, rho: number[], lab: Lab, srgb: Srgb, preview?: Preview,
 *            image?: string | null, image_data?: string | null}} Target
 * @typedef {{label: string, lab: Lab, delta_e00_to_target: number | null}} HistoryItem
 * @typedef {{revision: number, pigments: string[], band_centres_nm: number[], current: RecipeState,
 *            variations: Variation[], steps: {lab_step: number, sigma_t_scale: number},
 *            target: Target | null, can_undo: boolean, can_redo: boolean, history: HistoryItem[],
 *            history_index: number, inputs: Record<string, string | null>, illuminant: string,
 *            thickness_mm: number | null}} State
 */

/** Seconds of the last interactions, from the click to the moment every new image has loaded. */
const timings = /** @type {number[]} */ ([]);
/** The parts of each interaction's time, ms from the interaction. */
const phases = /** @type {{reply_ms: number, built_ms: number, images_ms?: number}[]} */ ([]);
/** @type {State | null} */
let shown = null;

/**
 * @param {string} id
 * @returns {HTMLElement}
 */
function $(id) {
  const e = document.getElementById(id);
  if (!e) throw new Error(`page: no element #${id}`);
  return e;
}

/**
 * @param {string} tag
 * @param {Record<string, string>} [attrs]
 * @param {string} [text]
 */
function el(tag, attrs = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

/** @param {number} x @param {number} [digits] */
function fmt(x, digits = 3) {
  if (x === null || x === undefined || !Number.isFinite(x)) return '–';
  return x.toFixed(digits);
}

/** @param {Srgb} c */
function css_colour(c) {
  return `rgb(${c.rgb8[0]}, ${c.rgb8[1]}, ${c.rgb8[2]})`;
}

/** @param {Lab} lab */
function lab_text(lab) {
  return `L* ${fmt(lab.L, 2)}  a* ${fmt(lab.a, 2)}  b* ${fmt(lab.b, 2)}`;
}

/** @param {string | null} message */
function show_error(message) {
  const box = $('error');
  box.hidden = !message;
  box.textContent = message || '';
}

/**
 * Sends one API request; the reply (a state, or the export's files) on success, else throws with the
 * server's message.
 * @param {string} method
 * @param {string} path
 * @param {unknown} [body]
 */
async function api(method, path, body) {
  /** @type {RequestInit} */
  const init = { method, headers: {} };
  if (body !== undefined) {
    init.body = JSON.stringify(body);
    init.headers = { 'Content-Type': 'application/json' };
  }
  const res = await fetch(path, init);
  const doc = await res.json().catch(() => null);
  if (!res.ok) throw new Error(doc && doc.error ? doc.error : `${method} ${path}: HTTP ${res.status}`);
  return doc;
}

/**
 * Sets an <img> to `src` and resolves when it has loaded (or failed: the error is shown).
 * @param {HTMLImageElement} img
 * @param {string | null | undefined} src
 * @returns {Promise<void>}
 */
function load_image(img, src) {
  return new Promise((resolve) => {
    if (!src) {
      img.removeAttribute('src');
      resolve();
      return;
    }
    if (img.getAttribute('src') === src && img.complete) {
      resolve();
      return;
    }
    img.onload = () => resolve();
    img.onerror = () => {
      show_error(`image ${src} did not load`);
      resolve();
    };
    img.src = src;
  });
}

/**
 * The numbers of the current recipe: concentrations, Lab, ΔE00 to the target, ⟨σ_t⟩, ρ per band.
 * @param {State} s
 */
function render_numbers(s) {
  const body = /** @type {HTMLTableElement} */ ($('numbers')).tBodies[0];
  body.replaceChildren();
  /** @param {string} k @param {string} v @param {string} [id] */
  const row = (k, v, id) => {
    const tr = el('tr');
    tr.append(el('th', {}, k));
    const td = el('td', id ? { id } : {}, v);
    tr.append(td);
    body.append(tr);
  };
  const c = s.current;
  s.pigments.forEach((p, i) => row(`c ${p}`, `${fmt(100 * c.fractions[i], 4)} %`, `conc-${p}`));
  row('Lab (' + s.illuminant + ')', lab_text(c.lab), 'current-lab');
  row('ΔE00 to target', c.delta_e00_to_target === null ? 'no target' : fmt(c.delta_e00_to_target, 2), 'current-de');
  row('⟨σt⟩', `${fmt(c.mean_sigma_t_per_mm, 3)} /mm`);
  s.band_centres_nm.forEach((nm, i) => row(`ρ ${nm} nm`, fmt(c.rho[i], 4)));
  row('thickness', s.thickness_mm === null ? 'semi-infinite' : `${fmt(s.thickness_mm, 2)} mm`);
  if (!c.available) row('gamut', c.reason);
}

/**
 * A colour for band centre `nm` (for the plot's lines): a rough spectral hue.
 * @param {number} nm
 */
function band_colour(nm) {
  const hue = Math.max(0, Math.min(270, 270 - ((nm - 430) * 270) / (660 - 430)));
  return `hsl(${hue.toFixed(0)}, 80%, 40%)`;
}

/**
 * The profiles R_d(r) of the current recipe per band (SVG, log scale).
 * @param {State} s
 */
function render_profiles(s) {
  const W = 560, H = 260, L = 56, R = 110, T = 12, B = 36;
  const r = s.current.profile_r_mm;
  const bands = s.current.profile;
  let lo = Infinity, hi = -Infinity;
  for (const band of bands)
    for (const v of band)
      if (v > 0) {
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
  const box = $('profile-plot');
  if (!r.length || !Number.isFinite(lo)) {
    box.textContent = 'no profile';
    return;
  }
  // Six decades below the peak: deeper tails of dense materials would flatten everything else.
  const l1 = Math.ceil(Math.log10(hi)), l0 = Math.max(Math.floor(Math.log10(lo)), l1 - 6);
  const floor = 10 ** l0;
  const rmax = r[r.length - 1];
  /** @param {number} x */
  const X = (x) => L + ((W - L - R) * x) / rmax;
  /** @param {number} v */
  const Y = (v) => T + ((H - T - B) * (l1 - Math.log10(v))) / Math.max(1, l1 - l0);
  const ns = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(ns, 'svg');
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  svg.setAttribute('role', 'img');
  svg.setAttribute('aria-label', 'reflectance profiles of the current recipe');
  /** @param {string} tag @param {Record<string, string | number>} a @param {string} [text] */
  const add = (tag, a, text) => {
    const e = document.createElementNS(ns, tag);
    for (const [k, v] of Object.entries(a)) e.setAttribute(k, String(v));
    if (text) e.textContent = text;
    svg.append(e);
  };
  add('rect', { x: L, y: T, width: W - L - R, height: H - T - B, fill: 'none', stroke: '#999' });
  for (let e = l0; e <= l1; ++e) {
    add('line', { x1: L, x2: W - R, y1: Y(10 ** e), y2: Y(10 ** e), stroke: '#ddd' });
    add('text', { x: L - 6, y: Y(10 ** e) + 4, 'text-anchor': 'end', 'font-size': 11 }, `1e${e}`);
  }
  const ticks = 5;
  for (let i = 0; i <= ticks; ++i) {
    const x = (rmax * i) / ticks;
    add('text', { x: X(x), y: H - B + 16, 'text-anchor': 'middle', 'font-size': 11 }, x.toFixed(1));
  }
  add('text', { x: (L + W - R) / 2, y: H - 4, 'text-anchor': 'middle', 'font-size': 12 }, 'r (mm)');
  bands.forEach((band, bi) => {
    const pts = [];
    for (let i = 0; i < r.length; ++i) {
      if (!(band[i] > 0)) continue;
      pts.push(`${X(r[i]).toFixed(1)},${Y(Math.max(band[i], floor)).toFixed(1)}`);
      if (band[i] < floor) break;  // the curve leaves the plot at its floor
    }
    const colour = band_colour(s.band_centres_nm[bi]);
    add('polyline', { points: pts.join(' '), fill: 'none', stroke: colour, 'stroke-width': 1.6 });
    add('text', { x: W - R + 10, y: T + 14 + 16 * bi, fill: colour, 'font-size': 12 }, `${s.band_centres_nm[bi]} nm`);
  });
  box.replaceChildren(svg);
}

const kLabels = /** @type {Record<string, string>} */ ({
  '+L': 'lighter (+L*)', '-L': 'darker (−L*)', '+a': 'redder (+a*)', '-a': 'greener (−a*)',
  '+b': 'yellower (+b*)', '-b': 'bluer (−b*)', '+T': 'denser (+T: ⟨σt⟩ × s)', '-T': 'more translucent (−T: ⟨σt⟩ ÷ s)',
  '+S': '+S (same colour, same ⟨σt⟩)', '-S': '−S', '+R': '+R (same colour, same ⟨σt⟩)', '-R': '−R',
});

/**
 * One variation card: a button when available (click: choose it), a disabled, greyed card with the
 * reason when not. Returns the images it loads.
 * @param {Variation} v
 * @param {State} s
 * @returns {{card: HTMLElement, loads: Promise<void>[]}}
 */
function variation_card(v, s) {
  const card = /** @type {HTMLButtonElement} */ (el('button', {
    type: 'button', class: 'variation', 'data-variation': v.name, 'data-available': String(v.available),
  }));
  const thumbs = el('div', { class: 'thumbs' });
  const swatch = el('div', { class: 'swatch' });
  const img = /** @type {HTMLImageElement} */ (el('img', { class: 'edge', alt: `shadow edge of ${v.name}`, width: '96', height: '96' }));
  // An unavailable variation has no picture: its place is blacked out (Fig. 3.7).
  thumbs.append(swatch, v.available && v.state ? img : el('div', { class: 'edge blackout' }));
  card.append(el('span', { class: 'label' }, kLabels[v.name] || v.name), thumbs);
  /** @type {Promise<void>[]} */
  const loads = [];
  if (v.available && v.state) {
    swatch.style.background = css_colour(v.state.srgb);
    if (v.state.srgb.clipped) swatch.classList.add('clipped');
    loads.push(load_image(img, v.image_data || v.image));
    const de = v.state.delta_e00_to_target;
    const dsig = v.state.mean_sigma_t_per_mm / s.current.mean_sigma_t_per_mm;
    card.append(el('span', { class: 'detail' },
      `${lab_text(v.state.lab)}` + (de === null ? '' : `  ΔE00 ${fmt(de, 2)}`) + `  ⟨σt⟩ ×${fmt(dsig, 3)}`));
    card.title = `choose ${v.name}`;
    card.addEventListener('click', () => act('choose', { id: v.name }));
  } else {
    card.classList.add('unavailable');
    card.disabled = true;
    card.setAttribute('aria-disabled', 'true');
    card.title = v.reason;
    card.append(el('span', { class: 'detail reason' }, v.reason || 'unavailable'));
  }
  return { card, loads };
}

/**
 * Shows a state; resolves when every image of it has loaded. `built` is called when the page has
 * been built, before the images have loaded.
 * @param {State} s
 * @param {() => void} [built]
 */
async function render(s, built) {
  shown = s;
  const c = s.current;
  /** @type {Promise<void>[]} */
  const loads = [];
  $('inputs').textContent = Object.entries(s.inputs).filter(([, v]) => v).map(([k, v]) => `${k}: ${v}`).join('  ·  ');
  const sw = $('current-swatch');
  sw.style.background = css_colour(c.srgb);
  sw.classList.toggle('clipped', c.srgb.clipped);
  $('current-clipped').hidden = !c.srgb.clipped;
  loads.push(load_image(/** @type {HTMLImageElement} */ ($('current-image')), c.image_data || c.image));
  $('current-scale').textContent = c.preview ? `${fmt(c.preview.mm_per_px, 3)} mm per pixel, ` +
    `${fmt(c.preview.mm_per_px * c.preview.width_px, 1)} mm wide` : '';
  const t = s.target;
  $('target-figure').hidden = !t;
  if (t) {
    $('target-swatch').style.background = css_colour(t.srgb);
    $('target-name').textContent = `${t.name}: ${lab_text(t.lab)}`;
    const ti = /** @type {HTMLImageElement} */ ($('target-image'));
    ti.hidden = !t.image;
    loads.push(load_image(ti, t.image_data || t.image));
  }
  render_numbers(s);
  for (const [kind, box] of [['colour', $('colour-variations')], ['translucency', $('translucency-variations')]]) {
    const cards = /** @type {HTMLElement} */ (box);
    cards.replaceChildren();
    for (const v of s.variations.filter((x) => x.kind === kind)) {
      const made = variation_card(v, s);
      cards.append(made.card);
      loads.push(...made.loads);
    }
  }
  /** @type {HTMLButtonElement} */ ($('undo')).disabled = !s.can_undo;
  /** @type {HTMLButtonElement} */ ($('redo')).disabled = !s.can_redo;
  const lab_step = /** @type {HTMLInputElement} */ ($('lab-step'));
  const scale = /** @type {HTMLInputElement} */ ($('sigma-t-scale'));
  if (document.activeElement !== lab_step) lab_step.value = String(s.steps.lab_step);
  if (document.activeElement !== scale) scale.value = String(s.steps.sigma_t_scale);
  render_profiles(s);
  const hist = $('history');
  hist.replaceChildren();
  s.history.forEach((h, i) => {
    const li = el('li', i === s.history_index ? { class: 'current' } : {},
      `${h.label}: ${lab_text(h.lab)}` + (h.delta_e00_to_target === null ? '' : `, ΔE00 ${fmt(h.delta_e00_to_target, 2)}`));
    hist.append(li);
  });
  if (built) built();
  await Promise.all(loads);
  document.body.dataset.revision = String(s.revision);
}

/**
 * One interaction: the API call, then the new state shown with all its images; the time from the
 * interaction to the last image is kept in `timings`, and its parts (reply, page built, images) in
 * `phases`. Interactions run one after the other, in the order they were made.
 * @param {string} action
 * @param {unknown} [body]
 */
function act(action, body) {
  const t0 = performance.now();
  queue = queue.then(() => run_action(action, body, t0));
  return queue;
}

/** @type {Promise<void>} */
let queue = Promise.resolve();

/**
 * @param {string} action
 * @param {unknown} body
 * @param {number} t0
 */
async function run_action(action, body, t0) {
  $('status').textContent = `${action}…`;
  try {
    const s = await api('POST', `api/${action}`, body === undefined ? {} : body);
    const t_reply = performance.now();
    await render(s, () => phases.push({ reply_ms: t_reply - t0, built_ms: performance.now() - t0 }));
    const ms = performance.now() - t0;
    timings.push(ms);
    phases[phases.length - 1].images_ms = ms;
    $('status').textContent = `${action}: updated in ${ms.toFixed(0)} ms (revision ${s.revision})`;
    show_error(null);
  } catch (e) {
    show_error(e instanceof Error ? e.message : String(e));
    $('status').textContent = `${action} refused`;
  }
}

async function export_files() {
  const name = /** @type {HTMLInputElement} */ ($('export-name')).value;
  try {
    const doc = await api('POST', 'api/export', { name });
    const list = $('export-files');
    list.replaceChildren();
    for (const [what, path] of Object.entries(doc.files)) list.append(el('li', {}, `${what}: ${path}`));
    $('status').textContent = `exported ${Object.keys(doc.files).length} files`;
    show_error(null);
  } catch (e) {
    show_error(e instanceof Error ? e.message : String(e));
  }
}

function wire() {
  $('undo').addEventListener('click', () => act('undo'));
  $('redo').addEventListener('click', () => act('redo'));
  $('export').addEventListener('click', () => export_files());
  const steps = () => {
    const lab_step = Number(/** @type {HTMLInputElement} */ ($('lab-step')).value);
    const scale = Number(/** @type {HTMLInputElement} */ ($('sigma-t-scale')).value);
    if (shown && shown.steps.lab_step === lab_step && shown.steps.sigma_t_scale === scale) return;
    act('step', { colour_step: lab_step, translucency_step: scale });
  };
  $('lab-step').addEventListener('change', steps);
  $('sigma-t-scale').addEventListener('change', steps);
}

async function start() {
  wire();
  try {
    const s = await api('GET', 'api/state');
    await render(s);
    $('status').textContent = `ready (revision ${s.revision})`;
  } catch (e) {
    show_error(e instanceof Error ? e.message : String(e));
  }
}

/** What the browser test reads. */
// @ts-ignore: a property of the page's own
window.appfabEditor = { timings, phases, state: () => shown };
document.addEventListener('DOMContentLoaded', start);
