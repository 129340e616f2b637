// End-to-end test of the viewer in headless Chromium: serves www/ in-process, drops a synthetic
// PLY sequence (mm, Z up, one malformed file), and checks what a user would: the frames load in
// natural order, the convention is detected and shown, the malformed file is named in an
// error, the picture shows an upright person and changes with the frame slider, and no request
// leaves 127.0.0.1. Runs on WebGL2 (canvas) and, when the browser has an adapter, on WebGPU
// (offscreen + readback). Then the fit: on the tiny demo sequence (made in the worker), a fit
// is cancelled (the page returns to ready with a message), and a preview fit runs to the end,
// reports progress, draws the body over the scan and offers result.glb and result.json.
// Needs the wasm package in www/pkg (`npm run build`).
//
// Usage: node tests/e2e/run.mjs   (exit status 0 when every check passed)

import { chromium } from 'playwright-core';
import { accessSync, constants, existsSync, mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { delimiter, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve } from '../../scripts/serve.mjs';
import { binaryPly, personPoints, truncatedPly } from './person.mjs';

const started = Date.now();
const WWW = fileURLToPath(new URL('../../www/', import.meta.url));
const TIMEOUT_MS = 30_000;

const results = [];
let failures = 0;

function check(name, ok, detail = '') {
  results.push({ name, ok, detail });
  if (!ok) failures++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}${detail ? ` (${detail})` : ''}`);
}

function findOnPath(names) {
  for (const dir of (process.env.PATH || '').split(delimiter)) {
    for (const name of names) {
      const full = join(dir, name);
      try {
        accessSync(full, constants.X_OK);
        return full;
      } catch {
        // not here
      }
    }
  }
  return null;
}

const FRAMES = 3;

/** The frames, deliberately out of order (natural order is frame1, frame2, frame10). */
function sequence() {
  const frames = [1, 2, 10].map((num, k) => ({
    name: `frame${num}.ply`,
    bytes: binaryPly(personPoints(k, FRAMES), 1000),
  }));
  return [frames[2], frames[0], { name: 'broken.ply', bytes: truncatedPly() }, frames[1]];
}

/** The sequence's height in metres: the extent along Z of every frame together. */
/** The person's height as the core detects it: per frame the Z extent without the most extreme
 * 0.1 % on each side (stray outliers), then the union over frames. */
function sequenceHeight() {
  let [lo, hi] = [Infinity, -Infinity];
  for (let k = 0; k < FRAMES; k++) {
    const z = personPoints(k, FRAMES).map(({ p }) => p[2]).sort((a, b) => a - b);
    const trim = Math.floor(z.length / 1000);
    lo = Math.min(lo, z[trim]);
    hi = Math.max(hi, z[z.length - 1 - trim]);
  }
  return hi - lo;
}

/** Pixel statistics: how many differ from the background (the corner pixel) and their box. */
function analyse({ width, height, data }) {
  const bg = [data[0], data[1], data[2]];
  let count = 0;
  let [x0, y0, x1, y1] = [width, height, -1, -1];
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < width; x++) {
      const o = (y * width + x) * 4;
      const d = Math.max(Math.abs(data[o] - bg[0]), Math.abs(data[o + 1] - bg[1]), Math.abs(data[o + 2] - bg[2]));
      if (d > 12) {
        count++;
        x0 = Math.min(x0, x);
        y0 = Math.min(y0, y);
        x1 = Math.max(x1, x);
        y1 = Math.max(y1, y);
      }
    }
  }
  return { count, fraction: count / (width * height), boxW: x1 - x0 + 1, boxH: y1 - y0 + 1, bg };
}

function differingPixels(a, b) {
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]) > 24) n++;
  }
  return n;
}

/** The viewer's offscreen render at width x height, read back through the page. */
async function readPixels(page, width, height) {
  const { w, h, b64 } = await page.evaluate(
    async ([width, height]) => {
      const { width: w, height: h, data } = await window.bodyfuse.readPixels(width, height);
      let s = '';
      for (let i = 0; i < data.length; i += 0x8000) s += String.fromCharCode(...data.subarray(i, i + 0x8000));
      return { w, h, b64: btoa(s) };
    },
    [width, height],
  );
  return { width: w, height: h, data: Buffer.from(b64, 'base64') };
}

async function dropFiles(page, files) {
  await page.evaluate((files) => {
    const dt = new DataTransfer();
    for (const { name, b64 } of files) {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      dt.items.add(new File([bytes], name, { type: 'application/octet-stream' }));
    }
    const target = document.getElementById('dropzone');
    for (const type of ['dragenter', 'dragover', 'drop']) {
      target.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
    }
  }, files.map(({ name, bytes }) => ({ name, b64: bytes.toString('base64') })));
}

async function streamBytes(stream) {
  const chunks = [];
  for await (const chunk of stream) chunks.push(chunk);
  return Buffer.concat(chunks);
}

async function setFrame(page, index) {
  await page.evaluate((i) => {
    const slider = document.getElementById('frame');
    slider.value = String(i);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, index);
  await page.waitForFunction((i) => document.body.dataset.frame === String(i), index);
}

/** The sequence as a folder on disk (with a file that is not a PLY, which the page skips). */
function sequenceFolder() {
  const root = mkdtempSync(join(tmpdir(), 'bodyfuse-e2e-'));
  const dir = join(root, 'scans');
  mkdirSync(dir);
  for (const { name, bytes } of sequence()) writeFileSync(join(dir, name), bytes);
  writeFileSync(join(dir, 'notes.txt'), 'not a scan\n');
  return { root, dir };
}

/**
 * Hands files to the page: a synthetic drop, or the folder picker (whose files the page reads
 * lazily, so the folder stays until cleanup). Resolves to the prefix the names get.
 */
async function giveFiles(page, input, cleanup) {
  if (input === 'drop') {
    await dropFiles(page, sequence());
    return '';
  }
  const { root, dir } = sequenceFolder();
  cleanup.push(() => rmSync(root, { recursive: true, force: true }));
  await page.setInputFiles('#folder-input', dir);
  return 'scans/';
}

/** One pass over the page on one backend. input: 'drop' or 'folder'. */
async function runPage(context, base, { label, query, expectBackend, input }) {
  const page = await context.newPage();
  const consoleErrors = [];
  page.on('console', (m) => m.type() === 'error' && consoleErrors.push(m.text()));
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.setDefaultTimeout(TIMEOUT_MS);
  await page.goto(base + query);
  await page.waitForFunction(() => ['ready', 'failed'].includes(document.body.dataset.state));
  const state = await page.evaluate(() => document.body.dataset.state);
  const backendText = await page.textContent('#backend');
  check(`${label}: page starts`, state === 'ready', `${backendText}; ${await page.textContent('#status')}`);
  if (state !== 'ready') return page.close();
  const backend = await page.evaluate(() => document.body.dataset.backend);
  check(`${label}: backend is ${expectBackend}`, backend === expectBackend, backendText);
  const isolated = await page.evaluate(() => self.crossOriginIsolated);
  check(`${label}: cross-origin isolated`, isolated === true);

  const canvas = page.locator('#view');
  const blankShot = await canvas.screenshot();

  const cleanup = [];
  const prefix = await giveFiles(page, input, cleanup);
  await page.waitForFunction(() => ['loaded', 'failed'].includes(document.body.dataset.state));
  cleanup.forEach((f) => f());
  const s = await page.evaluate(() => ({
    state: document.body.dataset.state,
    names: window.bodyfuse.state.names,
    errors: window.bodyfuse.state.errors,
    shownErrors: document.getElementById('errors').textContent,
    convention: document.getElementById('convention').textContent,
    frames: window.bodyfuse.viewer.frameCount,
    points: window.bodyfuse.viewer.framePoints(0),
    status: document.getElementById('status').textContent,
  }));
  check(`${label}: good frames load (${input})`, s.state === 'loaded' && s.frames === 3, s.status);
  check(
    `${label}: natural frame order`,
    JSON.stringify(s.names) === JSON.stringify(['frame1.ply', 'frame2.ply', 'frame10.ply'].map((n) => prefix + n)),
    s.names.join(', '),
  );
  check(`${label}: all points uploaded`, s.points === 4200, `${s.points} in frame 1`);
  check(
    `${label}: malformed file named in an error`,
    s.errors.length === 1 && s.errors[0].startsWith(`${prefix}broken.ply: `) && s.shownErrors.includes('broken.ply'),
    s.errors.join(' | '),
  );
  const height = Number(/height ([\d.]+) m/.exec(s.convention)?.[1]);
  check(
    `${label}: units and up axis detected and shown`,
    /mm \(detected\)/.test(s.convention) && /up \+z \(detected\)/.test(s.convention) &&
      Math.abs(height - sequenceHeight()) < 0.006,
    `${s.convention}; expected height ${sequenceHeight().toFixed(3)} m`,
  );

  const first = await readPixels(page, 320, 320);
  const a = analyse(first);
  check(`${label}: splats drawn (offscreen readback)`, a.fraction > 0.02, `${(a.fraction * 100).toFixed(1)}% of pixels`);
  check(`${label}: person upright`, a.count > 0 && a.boxH > 1.8 * a.boxW, `box ${a.boxW}x${a.boxH} px`);
  const loadedShot = await canvas.screenshot();
  check(`${label}: canvas shows the scan`, !loadedShot.equals(blankShot));

  await setFrame(page, 2);
  const last = await readPixels(page, 320, 320);
  const changed = differingPixels(first, last);
  check(`${label}: frame slider changes the picture`, changed > 500, `${changed} pixels differ`);
  const b = analyse(last);
  check(`${label}: raised arms widen the silhouette`, b.boxW > a.boxW * 1.5, `${a.boxW} -> ${b.boxW} px`);
  // The visible canvas catches up with the slider a few frames later (with WebGPU in headless
  // Chromium after an offscreen render and a readback): wait for it, up to 10 s on a busy machine.
  let lastShot = await canvas.screenshot();
  for (let tries = 0; tries < 100 && lastShot.equals(loadedShot); tries++) {
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    await page.waitForTimeout(100);
    lastShot = await canvas.screenshot();
  }
  check(`${label}: canvas follows the slider`, !lastShot.equals(loadedShot));

  // Save PNG downloads the current view at the canvas size.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save')]);
  const png = await streamBytes(await download.createReadStream());
  const size = await page.evaluate(() => [document.getElementById('view').width, document.getElementById('view').height]);
  const pngOk = png.subarray(0, 8).equals(Buffer.from([137, 80, 78, 71, 13, 10, 26, 10])) &&
    png.readUInt32BE(16) === size[0] && png.readUInt32BE(20) === size[1];
  check(`${label}: Save PNG downloads the view`, pngOk && download.suggestedFilename() === 'frame10.png',
    `${download.suggestedFilename()}, ${png.length} bytes, ${pngOk ? `${size[0]}x${size[1]}` : 'not a PNG of the canvas size'}`);

  // A new load replaces the sequence: one good file through the file picker.
  const [, good] = sequence();
  await page.setInputFiles('#file-input', [{ name: good.name, mimeType: 'application/octet-stream', buffer: good.bytes }]);
  await page.waitForFunction(() => document.body.dataset.frames === '1' && document.body.dataset.state === 'loaded');
  const again = await page.evaluate(() => ({
    names: window.bodyfuse.state.names,
    errors: window.bodyfuse.state.errors.length,
    shown: document.getElementById('errors-box').hidden,
    frames: window.bodyfuse.viewer.frameCount,
  }));
  check(
    `${label}: a new load (file picker) replaces the sequence`,
    again.names.length === 1 && again.names[0] === good.name && again.errors === 0 && again.shown && again.frames === 1,
    JSON.stringify(again),
  );

  check(`${label}: no console errors`, consoleErrors.length === 0, consoleErrors.slice(0, 3).join(' | '));
  await page.close();
}

/** Pixels of the fitted body's colour (the viewer's BODY_COLOR, a light teal, shaded). */
function bodyPixels({ data }) {
  let n = 0;
  for (let i = 0; i < data.length; i += 4) {
    const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
    if (g > 120 && b > 110 && g > r + 70 && b > r + 60) n++;
  }
  return n;
}

async function downloadBytes(page, selector) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  return { name: download.suggestedFilename(), bytes: await streamBytes(await download.createReadStream()) };
}

/** The fit on the demo sequence (2 frames of 2500 points), on WebGL2: cancel, then a preview fit. */
async function runFit(context, base) {
  const label = 'fit';
  const page = await context.newPage();
  const consoleErrors = [];
  page.on('console', (m) => m.type() === 'error' && consoleErrors.push(m.text()));
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.setDefaultTimeout(TIMEOUT_MS);
  await page.goto(`${base}?backend=webgl&demo=2x2500`);
  await page.waitForFunction(() => ['ready', 'failed'].includes(document.body.dataset.state));
  check(`${label}: Fit body disabled before a load`, await page.isDisabled('#fit'));
  await page.click('#demo');
  await page.waitForFunction(() => ['loaded', 'failed'].includes(document.body.dataset.state));
  const frames = await page.evaluate(() => window.bodyfuse.state.loaded);
  check(`${label}: demo sequence loads`, frames === 2, `${frames} frames`);
  check(`${label}: Fit body enabled once loaded`, !(await page.isDisabled('#fit')));
  const scanOnly = await readPixels(page, 320, 320);

  // Cancel: a full fit, stopped once progress arrives; the page is ready again with a message.
  await page.selectOption('#fit-effort', 'full');
  await page.click('#fit');
  await page.waitForFunction(() => window.bodyfuse.fit.state.iterations >= 2);
  check(`${label}: Cancel shown while fitting, the body toggle not`,
    (await page.isVisible('#fit-cancel')) && !(await page.isVisible('#show-body')));
  const cancelAt = Date.now();
  await page.click('#fit-cancel');
  await page.waitForFunction(() => document.body.dataset.fit !== 'running');
  const cancelled = await page.evaluate(() => ({
    fit: document.body.dataset.fit, status: document.getElementById('fit-status').textContent,
    enabled: !document.getElementById('fit').disabled, cancelHidden: document.getElementById('fit-cancel').hidden,
    body: window.bodyfuse.viewer.hasBody(0),
  }));
  cancelled.cancelHidden &&= !(await page.isVisible('#fit-cancel'));
  check(`${label}: cancel returns to ready with a message`,
    cancelled.fit === 'cancelled' && /cancelled/i.test(cancelled.status) && cancelled.enabled && cancelled.cancelHidden && !cancelled.body,
    `${JSON.stringify(cancelled)}, ${Date.now() - cancelAt} ms`);

  // A preview fit to the end.
  await page.selectOption('#fit-effort', 'preview');
  const fitStart = Date.now();
  await page.click('#fit');
  await page.waitForFunction(() => ['done', 'failed', 'cancelled'].includes(document.body.dataset.fit), null, { timeout: 120_000 });
  const fitMs = Date.now() - fitStart;
  const done = await page.evaluate(() => ({
    fit: document.body.dataset.fit, status: document.getElementById('fit-status').textContent,
    ...window.bodyfuse.fit.state,
  }));
  check(`${label}: preview fit runs to completion`, done.fit === 'done' && done.bodies === 2, `${done.status}; ${fitMs} ms in the page`);
  const stages = ['input', 'alignment', 'segmentation', 'poses', 'fusion_scan', 'fusion_shape', 'tracking'];
  check(`${label}: progress per stage and iteration`,
    JSON.stringify(done.stages) === JSON.stringify(stages) && done.iterations > 5,
    `${done.events} events, ${done.iterations} iterations, stages ${done.stages.join(' ')}`);

  const withBody = await readPixels(page, 320, 320);
  const changed = differingPixels(scanOnly, withBody);
  const [before, after] = [bodyPixels(scanOnly), bodyPixels(withBody)];
  check(`${label}: the body is drawn over the scan`, changed > 500 && after > 1000 && before < 50,
    `${changed} pixels differ; body-coloured ${before} -> ${after}`);
  await page.click('#show-body');
  const hidden = await readPixels(page, 320, 320);
  check(`${label}: the body can be hidden`, bodyPixels(hidden) < 50 && differingPixels(scanOnly, hidden) < 50);
  await page.click('#show-body');

  const glb = await downloadBytes(page, '#downloads a[data-path="result.glb"]');
  check(`${label}: result.glb offered`, glb.name === 'result.glb' && glb.bytes.subarray(0, 4).toString() === 'glTF',
    `${glb.name}, ${glb.bytes.length} bytes`);
  const json = await downloadBytes(page, '#downloads a[data-path="result.json"]');
  let parsed = null;
  try {
    parsed = JSON.parse(json.bytes.toString());
  } catch {
    // checked below
  }
  check(`${label}: result.json offered`, json.name === 'result.json' && parsed !== null && typeof parsed === 'object',
    `${json.name}, ${json.bytes.length} bytes`);
  check(`${label}: no console errors`, consoleErrors.length === 0, consoleErrors.slice(0, 3).join(' | '));
  await page.close();
}

async function main() {
  if (!existsSync(join(WWW, 'pkg', 'bodyfuse_bg.wasm'))) {
    throw new Error('www/pkg is missing: run `npm run build` first');
  }
  const executablePath = findOnPath(['chromium', 'chromium-browser']);
  if (!executablePath) throw new Error("no 'chromium' on PATH");

  const server = await serve({ root: WWW, port: 0 });
  const origin = `http://127.0.0.1:${server.port}`;
  const requests = [];
  const browser = await chromium.launch({
    executablePath,
    headless: true,
    args: [
      '--headless',
      '--no-sandbox',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--disable-quic',
      '--disable-default-apps',
      '--disable-domain-reliability',
      '--metrics-recording-only',
      '--no-pings',
      '--enable-unsafe-webgpu',
    ],
  });
  try {
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 }, acceptDownloads: true });
    context.on('request', (r) => requests.push(r.url()));
    // Anything not for the local server is recorded above and refused here.
    await context.route('**/*', (route) => {
      const url = route.request().url();
      return url.startsWith(origin + '/') ? route.continue() : route.abort('blockedbyclient');
    });
    await runPage(context, origin + '/', { label: 'webgl2', query: '?backend=webgl', expectBackend: 'webgl2', input: 'drop' });
    const hasWebGpu = await (async () => {
      const page = await context.newPage();
      await page.goto(origin + '/');
      const ok = await page.evaluate(async () => !!(navigator.gpu && (await navigator.gpu.requestAdapter())));
      await page.close();
      return ok;
    })();
    if (hasWebGpu) {
      await runPage(context, origin + '/', { label: 'webgpu', query: '', expectBackend: 'webgpu', input: 'folder' });
    } else {
      check('webgpu: adapter available (--enable-unsafe-webgpu)', false, 'navigator.gpu gave no adapter');
    }
    await runFit(context, origin + '/');
    await context.close();
  } finally {
    await browser.close();
    await server.close();
  }
  const outside = requests.filter((u) => !u.startsWith(origin + '/') && !u.startsWith('blob:') && !u.startsWith('data:'));
  check('no request left 127.0.0.1', outside.length === 0 && requests.length > 0, `${requests.length} requests${outside.length ? '; outside: ' + outside.slice(0, 5).join(', ') : ''}`);
}

try {
  await main();
} catch (e) {
  check('e2e ran to the end', false, e?.stack || String(e));
}
const seconds = ((Date.now() - started) / 1000).toFixed(1);
console.log(`\ne2e: ${results.length - failures}/${results.length} checks passed in ${seconds} s`);
process.exit(failures === 0 ? 0 : 1);
