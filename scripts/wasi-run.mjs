// Runs a wasm32-wasip1 program under Node's WASI (the same V8 engine as Chromium), passing the
// arguments through; cargo uses it as the runner for `--target wasm32-wasip1`, so
// `cargo bench --target wasm32-wasip1 --bench NAME` measures the core as WebAssembly.
import { readFile } from 'node:fs/promises';
import { WASI } from 'node:wasi';
import { argv, env, exit } from 'node:process';

const [program, ...args] = argv.slice(2);
if (!program) {
  console.error('usage: node scripts/wasi-run.mjs PROGRAM.wasm [ARGS...]');
  exit(2);
}
const wasi = new WASI({
  version: 'preview1',
  args: [program, ...args],
  env,
  // The whole file system, so absolute paths (criterion's output under CARGO_TARGET_DIR) resolve.
  preopens: { '/': '/', '.': '.' },
  returnOnExit: true,
});
const module = await WebAssembly.compile(await readFile(program));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
exit(wasi.start(instance));
