// The worker (a module worker): parses dropped files in wasm and sends frames to the page, and
// runs the fit (the sequence pipeline) on the frames of the latest load. Protocol, fields and
// cancel: docs/browser.md.
//
// In:  { type: 'load', id, files: [{ name, file } | { name, bytes }], units, up }
//      { type: 'demo', id, frames, points, units, up }   a synthetic sequence, then as 'load'
//      { type: 'fit', id, options, cancel }              options: see fitSequence; cancel: a
//                                                        SharedArrayBuffer (Int32 flag) or null
// Out: { type: 'ready' } once the wasm module is up (or { type: 'fatal', message }),
//      { type: 'progress', id, stage: 'read' | 'convert', done, total, name },
//      { type: 'error', id, name, message }                   a file that could not be used,
//      { type: 'sequence', id, names, convention }             the frames that parsed, in order,
//      { type: 'frame', id, index, name, pointCount, warnings, positions, colors },
//      { type: 'done', id, frames, failed },
//      { type: 'fit-progress', id, event }                     every stage/frame/iteration event,
//      { type: 'fit-done', id, bodies: [{ index, name, status, positions }], faces, fusion,
//        files: [{ path, bytes }], summary, warnings, seconds },
//      { type: 'fit-cancelled', id } or { type: 'fit-error', id, message }.
// A newer 'load' supersedes an older one: work for the old id stops at its next await. A fit
// runs synchronously (the worker reads no message meanwhile): only the shared flag stops it.

import init, {
  decideConvention, demoSequence, fitSequence, installPanicHook, naturalOrder, parseFrame,
} from './pkg/bodyfuse.js';

let latest = 0;
/** The files of the latest load that parsed, in sequence order: what a fit runs on. */
let fitInput = { id: 0, files: [] };
const ready = init().then(() => {
  installPanicHook();
  postMessage({ type: 'ready' });
});
ready.catch((e) => postMessage({ type: 'fatal', message: `the wasm module did not start: ${e}` }));

self.onmessage = async (event) => {
  const msg = event.data;
  try {
    await ready;
    if (msg?.type === 'load') {
      latest = msg.id;
      await load(msg);
    } else if (msg?.type === 'demo') {
      latest = msg.id;
      const files = demoSequence(msg.frames ?? 3, msg.points ?? 20000, msg.seed ?? 0);
      await load({ ...msg, files });
    } else if (msg?.type === 'fit') {
      fit(msg);
    }
  } catch (e) {
    postMessage({ type: 'fatal', id: msg?.id, message: String(e?.message ?? e) });
  }
};

async function load({ id, files, units = 'auto', up = 'auto' }) {
  const stale = () => id !== latest;
  const order = naturalOrder(files.map((f) => f.name));
  const total = order.length;
  const parsed = [];
  const sources = [];
  let failed = 0;
  let decided = null;
  try {
    for (let i = 0; i < total; i++) {
      const { name, file, bytes: given } = files[order[i]];
      postMessage({ type: 'progress', id, stage: 'read', done: i, total, name });
      let bytes;
      try {
        bytes = given ?? new Uint8Array(await file.arrayBuffer());
      } catch (e) {
        failed++;
        postMessage({ type: 'error', id, name, message: `${name}: cannot read the file: ${e?.message ?? e}` });
        continue;
      }
      if (stale()) return;
      try {
        parsed.push(parseFrame(name, bytes));
        sources.push({ name, bytes });
      } catch (e) {
        failed++;
        postMessage({ type: 'error', id, name, message: String(e?.message ?? e) });
      }
    }
    fitInput = { id, files: sources };
    if (parsed.length === 0) {
      postMessage({ type: 'done', id, frames: 0, failed });
      return;
    }
    const bounds = new Float32Array(parsed.length * 6);
    parsed.forEach((f, i) => bounds.set(f.bounds, i * 6));
    decided = decideConvention(bounds, parsed.map((f) => f.floor), units, up);
    const convention = {
      text: decided.describe(),
      units: decided.units,
      up: decided.up,
      heightM: decided.heightM,
      plausible: decided.plausible,
    };
    postMessage({ type: 'sequence', id, names: parsed.map((f) => f.name), convention });
    for (let i = 0; i < parsed.length; i++) {
      if (stale()) return;
      const frame = parsed[i];
      postMessage({ type: 'progress', id, stage: 'convert', done: i, total: parsed.length, name: frame.name });
      const positions = frame.positions(decided);
      const colors = frame.colors();
      postMessage(
        {
          type: 'frame', id, index: i, name: frame.name, pointCount: frame.pointCount,
          warnings: frame.warnings, positions, colors,
        },
        [positions.buffer, colors.buffer],
      );
      frame.free();
      parsed[i] = null;
      // Let a newer load in between frames.
      await new Promise((r) => setTimeout(r, 0));
    }
    postMessage({ type: 'done', id, frames: parsed.length, failed });
  } finally {
    for (const f of parsed) f?.free();
    decided?.free();
  }
}

/** Runs the pipeline on the latest load's frames; the result's arrays are transferred. */
function fit({ id, options = {}, cancel = null }) {
  if (fitInput.files.length === 0) {
    postMessage({ type: 'fit-error', id, message: 'no frames are loaded' });
    return;
  }
  const flag = cancel ? new Int32Array(cancel) : null;
  const onProgress = (event) => postMessage({ type: 'fit-progress', id, event });
  let result;
  try {
    result = fitSequence(fitInput.files, JSON.stringify(options), onProgress, flag);
  } catch (e) {
    if (e?.name === 'AbortError') postMessage({ type: 'fit-cancelled', id });
    else postMessage({ type: 'fit-error', id, message: String(e?.message ?? e) });
    return;
  }
  try {
    const bodies = [];
    for (let k = 0; k < result.frameCount; k++) {
      const positions = result.frameBody(k);
      bodies.push({
        index: result.frameIndex(k), name: result.frameName(k), status: result.frameStatus(k), positions,
      });
    }
    const files = [];
    for (let i = 0; i < result.fileCount; i++) files.push({ path: result.filePath(i), bytes: result.fileBytes(i) });
    const faces = result.faces();
    const fusion = result.fusionShape();
    const transfer = [
      faces.buffer, fusion.buffer,
      ...bodies.filter((b) => b.positions).map((b) => b.positions.buffer),
      ...files.map((f) => f.bytes.buffer),
    ];
    postMessage({
      type: 'fit-done', id, bodies, faces, fusion, files,
      summary: result.describe(), warnings: result.warnings, seconds: result.seconds,
    }, transfer);
  } finally {
    result.free();
  }
}
