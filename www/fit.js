// The "Fit body" panel: starts the sequence pipeline in the worker on the loaded frames, shows
// its progress (stage, frame, iteration), cancels it, draws each frame's detailed body over the
// scans and offers the output files. Cancel: a SharedArrayBuffer flag the worker's wasm polls at
// every progress event (the page is cross-origin isolated); without one, the worker is replaced.

const STAGES = {
  input: 'Reading the input',
  alignment: 'Cloth alignment',
  segmentation: 'Skin/cloth labels',
  poses: 'Body poses',
  fusion_scan: 'Fusion scan',
  fusion_shape: 'Fusion shape',
  tracking: 'Detailed tracking',
};
const ORDER = Object.keys(STAGES);

const $ = (id) => document.getElementById(id);

/**
 * host: { worker() -> Worker, viewer() -> Viewer|null, frameCount() -> n, redraw(),
 *         restartWorker(), addError(message), overrides() -> { units, up } (the load's) }.
 */
export function createFitPanel(host) {
  const ui = {
    fit: $('fit'), cancel: $('fit-cancel'), effort: $('fit-effort'), allCloth: $('fit-all-cloth'),
    status: $('fit-status'), progress: $('fit-progress'), showBody: $('show-body'),
    showBodyLabel: $('show-body-label'), downloads: $('downloads'),
  };
  const flag = self.crossOriginIsolated ? new Int32Array(new SharedArrayBuffer(4)) : null;
  const state = {
    id: 0, running: false, events: 0, iterations: 0, stages: [], last: null, bodies: 0, files: [], seconds: 0,
  };
  let urls = [];
  let stage = null;

  const setFit = (name) => { document.body.dataset.fit = name; };
  const say = (text) => {
    ui.status.hidden = false;
    ui.status.textContent = text;
  };

  function clearResult() {
    for (const url of urls) URL.revokeObjectURL(url);
    urls = [];
    ui.downloads.replaceChildren();
    ui.downloads.hidden = true;
    ui.showBodyLabel.hidden = true;
    host.viewer()?.clearBodies();
    Object.assign(state, { bodies: 0, files: [] });
  }

  function refresh() {
    ui.fit.disabled = state.running || host.frameCount() === 0;
    ui.cancel.hidden = !state.running;
    ui.cancel.disabled = false;
    ui.effort.disabled = state.running;
    ui.allCloth.disabled = state.running;
  }

  function start() {
    if (state.running || host.frameCount() === 0) return;
    clearResult();
    state.id += 1;
    Object.assign(state, { running: true, events: 0, iterations: 0, stages: [], last: null });
    stage = null;
    if (flag) Atomics.store(flag, 0, 0);
    const options = { ...host.overrides(), effort: ui.effort.value, allCloth: ui.allCloth.checked };
    host.worker().postMessage({ type: 'fit', id: state.id, options, cancel: flag?.buffer ?? null });
    ui.progress.hidden = false;
    ui.progress.max = ORDER.length;
    ui.progress.value = 0;
    say('Fitting: starting…');
    setFit('running');
    refresh();
    host.redraw();
  }

  function finish(name, text) {
    state.running = false;
    ui.progress.hidden = true;
    say(text);
    setFit(name);
    refresh();
  }

  /** Stops a running fit (at the worker's next progress event). */
  function cancel() {
    if (!state.running) return;
    if (flag) {
      Atomics.store(flag, 0, 1);
      ui.cancel.disabled = true;
      say('Cancelling after the current iteration…');
      return;
    }
    // No shared memory: the busy worker cannot hear us, so it is replaced (and reloads).
    host.restartWorker();
    finish('cancelled', 'Fit cancelled (the worker was restarted).');
  }

  function describe(e) {
    const where = e.frame === null || e.frame === undefined ? '' : ` · frame ${e.frame + 1} of ${host.frameCount()}`;
    const name = STAGES[e.stage] ?? e.stage ?? '';
    switch (e.kind) {
      case 'iteration':
        return `${name}${where} · ${e.step} iteration ${e.iteration} · E = ${e.energy.toPrecision(4)}`;
      case 'frameStarted':
        return `${name}${where}: ${e.name}`;
      default:
        return `${name}${where}`;
    }
  }

  function onProgress(e) {
    state.events += 1;
    state.last = e;
    if (e.kind === 'warning') host.addError(`warning: ${e.message}`);
    if (e.kind === 'iteration') state.iterations += 1;
    if (e.kind === 'stageStarted') {
      stage = e.stage;
      state.stages.push(e.stage);
    }
    if (e.kind === 'stageFinished') ui.progress.value = ORDER.indexOf(e.stage) + 1;
    if (e.kind !== 'note' && e.kind !== 'warning' && e.kind !== 'stageFinished') say(`Fitting: ${describe(e)}`);
    document.body.dataset.fitStage = stage ?? '';
  }

  function link(path, bytes) {
    const type = path.endsWith('.json') ? 'application/json' : path.endsWith('.glb') ? 'model/gltf-binary' : 'application/octet-stream';
    const url = URL.createObjectURL(new Blob([bytes], { type }));
    urls.push(url);
    const a = document.createElement('a');
    a.href = url;
    a.download = path.replaceAll('/', '_');
    a.textContent = path;
    a.dataset.path = path;
    const li = document.createElement('li');
    li.append(a);
    return li;
  }

  function onDone(msg) {
    const viewer = host.viewer();
    let drawn = 0;
    for (const body of msg.bodies) {
      if (!body.positions) continue;
      try {
        viewer?.setBody(body.index, body.positions, msg.faces);
        drawn++;
      } catch (e) {
        host.addError(`${body.name}: ${e?.message ?? e}`);
      }
    }
    state.bodies = drawn;
    state.files = msg.files.map((f) => f.path);
    state.seconds = msg.seconds;
    const top = msg.files.filter((f) => !f.path.includes('/'));
    const perFrame = msg.files.filter((f) => f.path.includes('/'));
    ui.downloads.replaceChildren(...top.map((f) => link(f.path, f.bytes)));
    if (perFrame.length) {
      const details = document.createElement('details');
      const summary = document.createElement('summary');
      summary.textContent = `per-frame files (${perFrame.length})`;
      const list = document.createElement('ul');
      list.append(...perFrame.map((f) => link(f.path, f.bytes)));
      details.append(summary, list);
      const li = document.createElement('li');
      li.append(details);
      ui.downloads.append(li);
    }
    ui.downloads.hidden = false;
    ui.showBodyLabel.hidden = false;
    viewer?.showBodies(ui.showBody.checked);
    finish('done', `Fitted: ${msg.summary}`);
    host.redraw();
  }

  /** Handles the worker's fit-* messages; true when the message was one. */
  function onMessage(msg) {
    if (!msg.type?.startsWith('fit-')) return false;
    if (msg.id !== state.id || !state.running) return true;
    switch (msg.type) {
      case 'fit-progress':
        onProgress(msg.event);
        break;
      case 'fit-done':
        onDone(msg);
        break;
      case 'fit-cancelled':
        finish('cancelled', 'Fit cancelled.');
        break;
      case 'fit-error':
        host.addError(`fit: ${msg.message}`);
        finish('failed', `The fit failed: ${msg.message}`);
        break;
    }
    return true;
  }

  /** A new sequence replaces the old: a running fit is cancelled, the old bodies go. */
  function reset() {
    if (state.running) {
      if (flag) Atomics.store(flag, 0, 1);
      state.running = false;
    }
    clearResult();
    ui.status.hidden = true;
    ui.progress.hidden = true;
    setFit('idle');
    refresh();
  }

  ui.fit.addEventListener('click', start);
  ui.cancel.addEventListener('click', cancel);
  ui.showBody.addEventListener('change', () => {
    host.viewer()?.showBodies(ui.showBody.checked);
    host.redraw();
  });
  setFit('idle');
  refresh();
  return { onMessage, refresh, reset, cancel, state, get running() { return state.running; } };
}
