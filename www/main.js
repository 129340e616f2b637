// The page: input (drop, pickers, demo), the worker (parsing and fitting), the wgpu viewer and
// its controls, the fit panel (www/fit.js).
// URL options: ?backend=auto|webgpu|webgl, ?present=auto|surface|readback,
// ?units=auto|mm|cm|dm|m, ?up=auto|y|z, ?demo=FRAMESxPOINTS (the demo sequence's size).

import init, { Viewer, installPanicHook } from './pkg/bodyfuse.js';
import { fromDrop, fromInput } from './files.js';
import { createFitPanel } from './fit.js';
import { download, pngBlob } from './png.js';

const $ = (id) => document.getElementById(id);
const ui = {
  backend: $('backend'), status: $('status'), progress: $('progress'), convention: $('convention'),
  frameInfo: $('frame-info'), errorsBox: $('errors-box'), errors: $('errors'), canvas: $('view'),
  canvasBox: $('canvas-box'), play: $('play'), frame: $('frame'), frameLabel: $('frame-label'),
  pointSize: $('point-size'), reset: $('reset'), save: $('save'), fileInput: $('file-input'),
  folderInput: $('folder-input'), dropzone: $('dropzone'), demo: $('demo'),
};

const params = new URLSearchParams(location.search);
const options = {
  backend: params.get('backend') || 'auto',
  present: params.get('present') || 'auto',
  units: params.get('units') || 'auto',
  up: params.get('up') || 'auto',
  demo: (params.get('demo') || '3x20000').split('x').map(Number),
};

const PLAY_FPS = 12;

/** Page state, also read by the end-to-end test through window.bodyfuse. */
const state = {
  loadId: 0,
  names: [],
  loaded: 0,
  errors: [],
  convention: null,
  playing: false,
};

let viewer = null;
let worker = null;
let workerReady = false;
let fitPanel = null;
/** What the latest load was, to repeat it when the worker is replaced. */
let lastLoad = null;

/** The page is ready once both the worker and the viewer are up. */
function maybeReady() {
  if (!workerReady || !viewer || document.body.dataset.state !== 'starting') return;
  ui.demo.disabled = false;
  if (lastLoad) {
    send(lastLoad);
    return;
  }
  setState('ready');
  setStatus('Drop PLY files or a folder to view them, or try the demo sequence.');
}

function setState(name) {
  document.body.dataset.state = name;
}

function setStatus(text) {
  ui.status.textContent = text;
}

function showProgress(done, total) {
  ui.progress.hidden = total === 0;
  ui.progress.max = Math.max(total, 1);
  ui.progress.value = done;
}

function addError(message) {
  state.errors.push(message);
  const li = document.createElement('li');
  const colon = message.indexOf(': ');
  if (colon > 0) {
    const file = document.createElement('span');
    file.className = 'file';
    file.textContent = message.slice(0, colon);
    li.append(file, message.slice(colon));
  } else {
    li.textContent = message;
  }
  ui.errors.append(li);
  ui.errorsBox.hidden = false;
}

// ---- drawing ----------------------------------------------------------------------------

let dirty = false;
let drawing = false;

function redraw() {
  dirty = true;
  if (!drawing) requestAnimationFrame(drawNow);
}

async function drawNow() {
  if (!viewer || !dirty || drawing) return;
  dirty = false;
  drawing = true;
  try {
    await viewer.draw();
  } catch (e) {
    console.error('draw failed', e);
  } finally {
    drawing = false;
    if (dirty) requestAnimationFrame(drawNow);
  }
}

function fitCanvas() {
  if (!viewer) return;
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(ui.canvasBox.clientWidth * dpr));
  const h = Math.max(1, Math.round(ui.canvasBox.clientHeight * dpr));
  viewer.resize(w, h);
  redraw();
}

// ---- frames and playback ----------------------------------------------------------------

function showFrame(index) {
  if (!viewer || state.names.length === 0) return;
  const i = Math.max(0, Math.min(state.names.length - 1, index));
  viewer.showFrame(i);
  ui.frame.value = String(i);
  const points = viewer.framePoints(i);
  ui.frameLabel.textContent = `${i + 1} / ${state.names.length}`;
  ui.frameInfo.hidden = false;
  ui.frameInfo.textContent = `${state.names[i]} · ${points ? points.toLocaleString('en') + ' points' : 'loading…'}`;
  document.body.dataset.frame = String(i);
  redraw();
}

let playTimer = 0;

function setPlaying(on) {
  state.playing = on && state.names.length > 1;
  ui.play.textContent = state.playing ? '❚❚' : '▶';
  ui.play.setAttribute('aria-label', state.playing ? 'Pause' : 'Play');
  clearInterval(playTimer);
  if (state.playing) {
    playTimer = setInterval(() => {
      const next = (Number(ui.frame.value) + 1) % state.loaded;
      showFrame(next);
    }, 1000 / PLAY_FPS);
  }
}

function enableControls(on) {
  for (const el of [ui.play, ui.frame, ui.reset, ui.save]) el.disabled = !on;
}

// ---- loading ----------------------------------------------------------------------------

function load(files) {
  if (files.length === 0) {
    setStatus('No PLY files in what was dropped.');
    return;
  }
  send({ type: 'load', files, units: options.units, up: options.up }, `Reading ${files.length} file${files.length === 1 ? '' : 's'}…`);
  showProgress(0, files.length);
}

/** Loads the built-in demo sequence (synthesised in the worker). */
function loadDemo() {
  const [frames, points] = options.demo;
  send({ type: 'demo', frames, points, units: options.units, up: options.up }, `Making a demo sequence of ${frames} frames…`);
}

/** Starts a load in the worker: resets the view and the fit, then posts message. */
function send(message, text = 'Reading…') {
  if (!viewer || !workerReady) {
    setStatus('Still starting: drop the files again in a moment.');
    return;
  }
  const id = ++state.loadId;
  lastLoad = message;
  fitPanel?.reset();
  setPlaying(false);
  enableControls(false);
  viewer?.clear();
  Object.assign(state, { names: [], loaded: 0, errors: [], convention: null });
  ui.errors.replaceChildren();
  ui.errorsBox.hidden = true;
  ui.convention.hidden = true;
  ui.frameInfo.hidden = true;
  ui.frame.max = '0';
  ui.frame.value = '0';
  ui.frameLabel.textContent = '–';
  setState('loading');
  setStatus(text);
  worker.postMessage({ ...message, id });
  redraw();
}

function onWorkerMessage({ data: msg }) {
  if (msg.type === 'ready') {
    workerReady = true;
    maybeReady();
    return;
  }
  if (msg.type === 'fatal') {
    setState('failed');
    setStatus(`Error: ${msg.message}`);
    return;
  }
  if (fitPanel?.onMessage(msg)) return;
  if (msg.id !== state.loadId) return; // a superseded load
  switch (msg.type) {
    case 'progress': {
      const verb = msg.stage === 'read' ? 'Parsing' : 'Uploading frame';
      setStatus(`${verb} ${msg.done + 1} of ${msg.total}: ${msg.name}`);
      showProgress(msg.done, msg.total);
      break;
    }
    case 'error':
      addError(msg.message);
      break;
    case 'sequence': {
      state.names = msg.names;
      state.convention = msg.convention;
      ui.convention.hidden = false;
      ui.convention.textContent = `Units and up axis: ${msg.convention.text}`;
      ui.convention.classList.toggle('warn', !msg.convention.plausible);
      ui.frame.max = String(msg.names.length - 1);
      break;
    }
    case 'frame': {
      try {
        viewer?.setFrame(msg.index, msg.positions, msg.colors);
      } catch (e) {
        addError(`${msg.name}: ${e?.message ?? e}`);
      }
      for (const w of msg.warnings) addError(`${msg.name}: warning: ${w}`);
      state.loaded = msg.index + 1;
      if (msg.index === 0) {
        viewer?.resetView();
        enableControls(true);
        showFrame(0);
      }
      break;
    }
    case 'done': {
      showProgress(0, 0);
      const failed = msg.failed ? `, ${msg.failed} failed` : '';
      if (msg.frames === 0) {
        setState('failed');
        setStatus(`No frame could be loaded${failed}.`);
        break;
      }
      viewer?.resetView();
      showFrame(Number(ui.frame.value));
      setState('loaded');
      document.body.dataset.frames = String(msg.frames);
      fitPanel?.refresh();
      setStatus(`Loaded ${msg.frames} frame${msg.frames === 1 ? '' : 's'}${failed}.`);
      break;
    }
  }
}

// ---- input ------------------------------------------------------------------------------

function wireInput() {
  let depth = 0;
  const dragging = (on) => document.body.classList.toggle('dragging', on);
  document.addEventListener('dragenter', (e) => {
    e.preventDefault();
    depth++;
    dragging(true);
  });
  document.addEventListener('dragleave', () => {
    depth = Math.max(0, depth - 1);
    if (depth === 0) dragging(false);
  });
  document.addEventListener('dragover', (e) => {
    e.preventDefault();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
  });
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    depth = 0;
    dragging(false);
    if (!e.dataTransfer) return;
    fromDrop(e.dataTransfer).then(load, (err) => addError(`drop: ${err?.message ?? err}`));
  });
  for (const input of [ui.fileInput, ui.folderInput]) {
    input.addEventListener('change', () => {
      load(fromInput(input));
      input.value = '';
    });
  }
  ui.dropzone.addEventListener('keydown', (e) => {
    if (e.key === 'Enter' || e.key === ' ') {
      e.preventDefault();
      ui.fileInput.click();
    }
  });
}

function wireView() {
  const c = ui.canvas;
  let drag = null;
  c.addEventListener('contextmenu', (e) => e.preventDefault());
  c.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 || e.button === 1 };
    c.setPointerCapture(e.pointerId);
    c.classList.add('grabbing');
  });
  c.addEventListener('pointermove', (e) => {
    if (!drag || !viewer) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan || e.shiftKey) viewer.pan(dx, dy, c.clientHeight);
    else viewer.rotate(dx, dy, c.clientHeight);
    redraw();
  });
  const end = (e) => {
    drag = null;
    c.classList.remove('grabbing');
    if (c.hasPointerCapture(e.pointerId)) c.releasePointerCapture(e.pointerId);
  };
  c.addEventListener('pointerup', end);
  c.addEventListener('pointercancel', end);
  c.addEventListener(
    'wheel',
    (e) => {
      e.preventDefault();
      const lines = e.deltaMode === 1 ? e.deltaY : e.deltaY / 100;
      viewer?.zoom(-lines);
      redraw();
    },
    { passive: false },
  );
  c.addEventListener('dblclick', () => {
    viewer?.resetView();
    redraw();
  });

  ui.frame.addEventListener('input', () => showFrame(Number(ui.frame.value)));
  ui.play.addEventListener('click', () => setPlaying(!state.playing));
  ui.reset.addEventListener('click', () => {
    viewer?.resetView();
    redraw();
  });
  ui.pointSize.addEventListener('input', () => {
    viewer?.setPointSize(Number(ui.pointSize.value) * (window.devicePixelRatio || 1));
    redraw();
  });
  ui.save.addEventListener('click', savePng);
  ui.demo.addEventListener('click', loadDemo);
  document.addEventListener('keydown', (e) => {
    // Focused controls keep their own keys (a focused button clicks on Space, a slider steps).
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLButtonElement) return;
    if (state.names.length === 0) return;
    if (e.key === ' ') {
      e.preventDefault();
      setPlaying(!state.playing);
    } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      e.preventDefault();
      const step = e.key === 'ArrowRight' ? 1 : -1;
      showFrame((Number(ui.frame.value) + step + state.loaded) % Math.max(state.loaded, 1));
    }
  });
  new ResizeObserver(fitCanvas).observe(ui.canvasBox);
}

/** The current view rendered offscreen at the canvas size: { width, height, data }. */
function readPixels(width = ui.canvas.width, height = ui.canvas.height) {
  if (!viewer) return Promise.reject(new Error('the viewer is not ready'));
  return viewer.readPixels(width, height);
}

async function savePng() {
  try {
    const blob = await pngBlob(await readPixels());
    const i = Number(ui.frame.value);
    const stem = (state.names[i] || 'view').split(/[\\/]/).pop().replace(/\.ply$/i, '');
    download(blob, `${stem}.png`);
  } catch (e) {
    addError(`save PNG: ${e?.message ?? e}`);
  }
}

// ---- start ------------------------------------------------------------------------------

function startWorker() {
  workerReady = false;
  worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = onWorkerMessage;
  worker.onerror = (e) => {
    setState('failed');
    setStatus(`Error: the worker failed: ${e.message || 'see the console'}`);
  };
}

/** Replaces a busy worker (a fit cannot be cancelled without shared memory); reloads the files. */
function restartWorker() {
  worker.terminate();
  setState('starting');
  startWorker();
}

async function start() {
  wireInput();
  wireView();
  startWorker();
  fitPanel = createFitPanel({
    worker: () => worker,
    viewer: () => viewer,
    frameCount: () => (document.body.dataset.state === 'loaded' ? state.loaded : 0),
    redraw,
    restartWorker,
    addError,
    overrides: () => ({ units: options.units, up: options.up }),
  });
  await init();
  installPanicHook();
  try {
    viewer = await Viewer.create(ui.canvas, options.backend, options.present);
  } catch (e) {
    ui.backend.textContent = 'no graphics';
    setState('failed');
    setStatus(`Error: ${e?.message ?? e}`);
    throw e;
  }
  ui.backend.textContent = `${viewer.backend} (${viewer.presentation}) · ${viewer.adapter}`;
  document.body.dataset.backend = viewer.backend;
  viewer.setPointSize(Number(ui.pointSize.value) * (window.devicePixelRatio || 1));
  fitCanvas();
  maybeReady();
}

const started = start();
window.bodyfuse = { state, started, readPixels, load, get fit() { return fitPanel; }, get viewer() { return viewer; } };
