// The parsing worker (a module worker): reads the dropped files, parses them in wasm, decides the
// sequence's units and up axis once from every frame's bounds, and sends each frame back in
// bodyfuse's frame (metres, +Y up) as transferred ArrayBuffers.
//
// In:  { type: 'load', id, files: [{ name, file }], units, up }
// Out: { type: 'ready' } once the wasm module is up (or { type: 'fatal', message }),
//      { type: 'progress', id, stage: 'read' | 'convert', done, total, name },
//      { type: 'error', id, name, message }                   a file that could not be used,
//      { type: 'sequence', id, names, convention }             the frames that parsed, in order,
//      { type: 'frame', id, index, name, pointCount, warnings, positions, colors },
//      { type: 'done', id, frames, failed }.
// A newer 'load' supersedes an older one: work for the old id stops at its next await.

import init, { decideConvention, installPanicHook, naturalOrder, parseFrame } from './pkg/bodyfuse.js';

let latest = 0;
const ready = init().then(() => {
  installPanicHook();
  postMessage({ type: 'ready' });
});
ready.catch((e) => postMessage({ type: 'fatal', message: `the wasm module did not start: ${e}` }));

self.onmessage = async (event) => {
  const msg = event.data;
  if (msg?.type !== 'load') return;
  latest = msg.id;
  try {
    await ready;
    await load(msg);
  } catch (e) {
    postMessage({ type: 'fatal', id: msg.id, message: String(e?.message ?? e) });
  }
};

async function load({ id, files, units = 'auto', up = 'auto' }) {
  const stale = () => id !== latest;
  const order = naturalOrder(files.map((f) => f.name));
  const total = order.length;
  const parsed = [];
  let failed = 0;
  let decided = null;
  try {
    for (let i = 0; i < total; i++) {
      const { name, file } = files[order[i]];
      postMessage({ type: 'progress', id, stage: 'read', done: i, total, name });
      let bytes;
      try {
        bytes = new Uint8Array(await file.arrayBuffer());
      } catch (e) {
        failed++;
        postMessage({ type: 'error', id, name, message: `${name}: cannot read the file: ${e?.message ?? e}` });
        continue;
      }
      if (stale()) return;
      try {
        parsed.push(parseFrame(name, bytes));
      } catch (e) {
        failed++;
        postMessage({ type: 'error', id, name, message: String(e?.message ?? e) });
      }
    }
    if (parsed.length === 0) {
      postMessage({ type: 'done', id, frames: 0, failed });
      return;
    }
    const bounds = new Float32Array(parsed.length * 6);
    parsed.forEach((f, i) => bounds.set(f.bounds, i * 6));
    decided = decideConvention(bounds, units, up);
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
