// @ts-check
// The appearance editor in a real browser (docs/editor.md "Page"): Debian's chromium, driven by
// playwright-core, against the real `appfab editor` on a free loopback port. The page loads, a
// variation is clicked and the recipe and images change, an unavailable variation cannot be chosen,
// the export writes the recipe and its weighing plan, and the server's log shows no error. A
// screenshot is kept in $APPFAB_EDITOR_ARTEFACTS (the build tree). The time from an interaction to
// the last updated image is printed (p95), not asserted.
//
// Environment (set by CTest, tests/editor/CMakeLists.txt): APPFAB_BIN (the appfab executable),
// APPFAB_EDITOR_ARTEFACTS (folder for the screenshot), CHROMIUM (default /usr/bin/chromium);
// APPFAB_EDITOR_ARGS adds options to `appfab editor` (for measuring, e.g. "--threads 1").
// Without Chromium or playwright-core the test fails, saying what to install: nothing is skipped.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const appfab = process.env.APPFAB_BIN || path.join(here, '..', '..', 'build', 'release', 'bin', 'appfab');
const chromium_path = process.env.CHROMIUM || '/usr/bin/chromium';
const artefacts = process.env.APPFAB_EDITOR_ARTEFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'editor-artefacts-'));
// Generous: a loaded 2-core machine. Every wait is on an event or a response, never a sleep.
const kTimeoutMs = 120_000;
const kInteractions = 12;

/** @returns {Promise<typeof import('playwright-core')>} */
async function load_playwright() {
  try {
    return await import('playwright-core');
  } catch (e) {
    throw new Error(`playwright-core is not installed in ${here}: run scripts/setup (npm ci there). ${e}`);
  }
}

/**
 * Starts `appfab editor` on a free port; resolves with the process, its URL and its stderr so far.
 * @param {string[]} args
 */
function start_editor(args) {
  const child = spawn(appfab, ['editor', '--port', '0', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  const log = { text: '' };
  child.stderr.setEncoding('utf8');
  child.stderr.on('data', (d) => { log.text += d; });
  const url = new Promise((resolve, reject) => {
    let out = '';
    child.stdout.setEncoding('utf8');
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/^(http:\/\/127\.0\.0\.1:\d+\/)$/m);
      if (m) resolve(m[1]);
    });
    child.on('exit', (code) => reject(new Error(`appfab editor exited (${code}) before serving:\n${log.text}`)));
    setTimeout(() => reject(new Error(`appfab editor printed no URL in ${kTimeoutMs} ms:\n${log.text}`)), kTimeoutMs).unref();
  });
  return { child, log, url };
}

/** @param {number[]} xs @param {number} q */
function quantile(xs, q) {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.ceil(q * s.length) - 1)];
}

test('appfab editor in Chromium', { timeout: 10 * kTimeoutMs }, async (t) => {
  assert.ok(fs.existsSync(chromium_path),
    `Chromium not found at ${chromium_path}: install the Debian package 'chromium' (scripts/setup does)`);
  assert.ok(fs.existsSync(appfab), `appfab not found at ${appfab} (set APPFAB_BIN)`);
  const { chromium } = await load_playwright();

  // Synthetic inputs with known truth: Table A.3's pigments, a start recipe, and a target predicted
  // from another recipe by the forward model (appfab recipe predict).
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'appfab-editor-'));
  t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
  const pigments = path.join(dir, 'pigments.json');
  execFileSync(appfab, ['bench', 'table-a3', '--out', pigments]);
  const set = JSON.parse(fs.readFileSync(pigments, 'utf8'));
  const names = set.components.filter((/** @type {string} */ c) => c !== set.base);
  /** @param {string} name @param {number[]} fractions */
  const recipe = (name, fractions) => ({
    format: 'appfab.recipe', version: 1, name, thickness_mm: 10, max_fraction: 0.05,
    concentrations: Object.fromEntries(names.map((/** @type {string} */ p, /** @type {number} */ i) => [p, fractions[i]])),
  });
  const start = path.join(dir, 'start.json');
  // A light, translucent mix (Table A.3's order: white, yellow, red, green, blue, black), and a redder target.
  const start_fractions = [6e-4, 3e-4, 2e-4, 5e-5, 5e-5, 1e-5];
  assert.equal(names.length, start_fractions.length);
  fs.writeFileSync(start, JSON.stringify(recipe('start', start_fractions)));
  const target_recipe = path.join(dir, 'target-recipe.json');
  fs.writeFileSync(target_recipe, JSON.stringify(recipe('target', [6e-4, 3e-4, 4e-4, 5e-5, 5e-5, 1e-5])));
  const target = path.join(dir, 'target.json');
  execFileSync(appfab, ['recipe', 'predict', '--pigments', pigments, '--recipe', target_recipe, '--out', target]);
  const export_dir = path.join(dir, 'export');

  const editor = start_editor([...(process.env.APPFAB_EDITOR_ARGS || '').split(' ').filter(Boolean), '--pigments', pigments, '--recipe', start, '--target', target, '--export-dir', export_dir]);
  const url = await editor.url;
  t.after(() => { if (editor.child.exitCode === null) editor.child.kill('SIGKILL'); });

  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'editor-chromium-'));
  t.after(() => fs.rmSync(profile, { recursive: true, force: true }));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromium_path,
    headless: true,
    viewport: { width: 1400, height: 1000 },
    args: ['--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await context.newPage();
    page.setDefaultTimeout(kTimeoutMs);
    /** @type {string[]} */
    const page_errors = [];
    page.on('pageerror', (e) => page_errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') page_errors.push(m.text()); });
    /** @type {string[]} */
    const choose_requests = [];
    page.on('request', (r) => { if (r.url().endsWith('/api/choose')) choose_requests.push(r.postData() || ''); });

    // The page loads: current swatch and shadow edge, twelve variations, numbers, profiles.
    await page.goto(url);
    await page.waitForSelector('body[data-revision]');
    const current_image = page.locator('#current-image');
    assert.equal(await current_image.evaluate((/** @type {HTMLImageElement} */ i) => i.naturalWidth), 256);
    assert.match(await page.locator('#current-scale').innerText(), /0\.050 mm per pixel/);
    assert.equal(await page.locator('#colour-variations .variation').count(), 6);
    assert.equal(await page.locator('#translucency-variations .variation').count(), 6);
    assert.equal(await page.locator('#profile-plot polyline').count(), set.band_centres_nm.length);
    assert.match(await page.locator('#current-de').innerText(), /^\d+\.\d\d$/, 'ΔE00 to the target is shown');
    assert.equal(await page.locator('#target-figure').isVisible(), true);

    /** @returns {Promise<any>} */
    const state = () => page.evaluate(() => /** @type {any} */ (window).appfabEditor.state());
    const revision = async () => Number(await page.locator('body').getAttribute('data-revision'));

    // Clicking an available colour variation makes it current: the recipe, swatch and image change.
    const before = await state();
    const before_shot = await current_image.screenshot();
    const card = page.locator('#colour-variations .variation[data-available="true"]').first();
    const id = await card.getAttribute('data-variation');
    const chosen = before.variations.find((/** @type {any} */ v) => v.name === id);
    const rev0 = await revision();
    const reply = page.waitForResponse((r) => r.url().endsWith('/api/choose'));
    await card.click();
    assert.equal((await reply).status(), 200);
    await page.waitForFunction((r) => Number(document.body.dataset.revision) > r, rev0);
    const after = await state();
    assert.deepEqual(after.current.fractions, chosen.state.fractions, `${id} became the current recipe`);
    assert.notDeepEqual(after.current.fractions, before.current.fractions);
    assert.notEqual(await current_image.getAttribute('src'), before.current.image_data);
    assert.ok(!before_shot.equals(await current_image.screenshot()), 'the shadow-edge image changed');
    assert.equal(await page.locator('#undo').isEnabled(), true);
    fs.mkdirSync(artefacts, { recursive: true });
    const shot = path.join(artefacts, 'editor.png');
    await page.screenshot({ path: shot, fullPage: true });
    console.log(`editor browser test: screenshot ${shot}`);

    // More interactions for the latency figure: choose, undo, redo, alternating.
    for (let i = 0; i < kInteractions; ++i) {
      const r0 = await revision();
      const button = i % 3 === 0 ? page.locator('#translucency-variations .variation[data-available="true"]').first()
        : i % 3 === 1 ? page.locator('#undo') : page.locator('#redo');
      const done = page.waitForFunction((r) => Number(document.body.dataset.revision) > r, r0);
      await button.click();
      await done;
    }
    const timings = /** @type {number[]} */ (await page.evaluate(() => /** @type {any} */ (window).appfabEditor.timings));
    const p95 = quantile(timings, 0.95), median = quantile(timings, 0.5);
    const phases = /** @type {{reply_ms: number, built_ms: number}[]} */ (await page.evaluate(() => /** @type {any} */ (window).appfabEditor.phases));
    console.log(`editor browser test: of which the API reply (median) ${quantile(phases.map((p) => p.reply_ms), 0.5).toFixed(1)} ms, ` +
      `the page built ${quantile(phases.map((p) => p.built_ms), 0.5).toFixed(1)} ms`);
    console.log(`editor browser test: page interaction to updated images over ${timings.length} interactions: ` +
      `median ${median.toFixed(1)} ms, p95 ${p95.toFixed(1)} ms (Chromium headless, ${os.cpus().length} cores)`);

    // A large colour step pushes variations out of the gamut: greyed, with the reason, not clickable.
    const r1 = await revision();
    const stepped = page.waitForResponse((r) => r.url().endsWith('/api/step'));
    await page.locator('#lab-step').fill('60');
    await page.locator('#lab-step').blur();  // the input's change event
    assert.equal((await stepped).status(), 200);
    await page.waitForFunction((r) => Number(document.body.dataset.revision) > r, r1);
    const unavailable = page.locator('.variation.unavailable').first();
    assert.ok(await page.locator('.variation.unavailable').count() > 0, 'a 60 ΔE step leaves some variation outside the gamut');
    assert.equal(await unavailable.isDisabled(), true);
    assert.ok((await unavailable.locator('.reason').innerText()).length > 0, 'the reason is shown');
    const r2 = await revision();
    const n_choose = choose_requests.length;
    const fractions = (await state()).current.fractions;
    await unavailable.click({ force: true });  // a disabled button: the click does nothing
    await page.locator('#undo').click();  // a later request: everything the click could have sent is in
    await page.waitForFunction((r) => Number(document.body.dataset.revision) > r, r2);
    assert.equal(choose_requests.length, n_choose, 'no choose request for an unavailable variation');
    assert.deepEqual((await state()).history.length >= 2, true);
    await page.locator('#redo').click();
    await page.waitForFunction((r) => Number(document.body.dataset.revision) > r + 1, r2);
    assert.deepEqual((await state()).current.fractions, fractions);

    // Export: the recipe and its weighing plan land in --export-dir.
    await page.locator('#export-name').fill('browser');
    const exported = page.waitForResponse((r) => r.url().endsWith('/api/export'));
    await page.locator('#export').click();
    assert.equal((await exported).status(), 200);
    await page.waitForSelector('#export-files li');
    const written_recipe = JSON.parse(fs.readFileSync(path.join(export_dir, 'browser.recipe.json'), 'utf8'));
    const written_plan = JSON.parse(fs.readFileSync(path.join(export_dir, 'browser.plan.json'), 'utf8'));
    assert.equal(written_recipe.format, 'appfab.recipe');
    assert.equal(written_recipe.name, 'browser');
    const shown = await state();
    shown.pigments.forEach((/** @type {string} */ p, /** @type {number} */ i) =>
      assert.equal(written_recipe.concentrations[p] || 0, shown.current.fractions[i], p));
    assert.equal(written_plan.format, 'appfab.dilution_plan');
    assert.ok(fs.readFileSync(path.join(export_dir, 'browser.plan.txt'), 'utf8').length > 0);

    await page.screenshot({ path: path.join(artefacts, 'editor-gamut.png'), fullPage: true });
    assert.deepEqual(page_errors, [], 'the page reported no error');
  } finally {
    await context.close();
  }

  // Ctrl-C/SIGTERM: a clean stop, exit 0; the log has no error and no refused request.
  const exited = new Promise((resolve) => editor.child.on('exit', (code, signal) => resolve({ code, signal })));
  editor.child.kill('SIGTERM');
  assert.deepEqual(await exited, { code: 0, signal: null });
  const log = editor.log.text;
  // The server's share of the interactions: its own time per state-changing request.
  const server_ms = [...log.matchAll(/editor: 200 POST \/api\/(?:choose|undo|redo|step) \(([\d.]+) ms\)/g)].map((m) => Number(m[1]));
  console.log(`editor browser test: the server's time per state change (median) ${quantile(server_ms, 0.5).toFixed(1)} ms, ` +
    `p95 ${quantile(server_ms, 0.95).toFixed(1)} ms over ${server_ms.length} requests; load average ${os.loadavg()[0].toFixed(1)}`);
  assert.match(log, /editor: 200 POST \/api\/choose/);
  assert.match(log, /appfab editor: stopped/);
  const bad = log.split('\n').filter((l) => /error|editor: [45]\d\d /i.test(l));
  assert.deepEqual(bad, [], `the server's log:\n${log}`);
});
