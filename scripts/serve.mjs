// Static server for the page in www/: 127.0.0.1 only, no dependencies.
// Sends cross-origin isolation headers and a strict Content-Security-Policy; never serves
// anything outside www/. Run `node scripts/serve.mjs` (PORT picks the port, default: the first
// free one from 8080), or import { serve } from it.

import { createServer } from 'node:http';
import { createReadStream } from 'node:fs';
import { stat } from 'node:fs/promises';
import { extname, join, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const HOST = '127.0.0.1';
const DEFAULT_ROOT = fileURLToPath(new URL('../www/', import.meta.url));

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.wgsl': 'text/plain; charset=utf-8',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
  '.ply': 'application/octet-stream',
  '.map': 'application/json; charset=utf-8',
};

const CSP = [
  "default-src 'self'",
  "script-src 'self' 'wasm-unsafe-eval'",
  "worker-src 'self'",
  "connect-src 'self'",
  "img-src 'self' blob: data:",
  "style-src 'self'",
  "font-src 'self'",
  "object-src 'none'",
  "base-uri 'none'",
  "form-action 'none'",
  "frame-ancestors 'self'",
].join('; ');

/** Headers sent with every response. */
export const SECURITY_HEADERS = {
  'Content-Security-Policy': CSP,
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
  'Cross-Origin-Resource-Policy': 'same-origin',
  'X-Content-Type-Options': 'nosniff',
  'Referrer-Policy': 'no-referrer',
  'Permissions-Policy': 'camera=(), microphone=(), geolocation=()',
};

/** Maps a request path onto a file under root, or null when it would leave root. */
function fileFor(root, urlPath) {
  let path;
  try {
    path = decodeURIComponent(urlPath.split('?')[0].split('#')[0]);
  } catch {
    return null;
  }
  if (path.includes('\0')) return null;
  if (path.endsWith('/')) path += 'index.html';
  const full = resolve(root, '.' + path);
  return full === root || full.startsWith(root.endsWith(sep) ? root : root + sep) ? full : null;
}

function send(res, status, text, head = false) {
  res.writeHead(status, { ...SECURITY_HEADERS, 'Content-Type': 'text/plain; charset=utf-8' });
  res.end(head ? undefined : text);
}

/** The request handler for a server of the files under root. */
export function handler(root = DEFAULT_ROOT) {
  const base = resolve(root);
  return async (req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') return send(res, 405, 'method not allowed\n');
    const head = req.method === 'HEAD';
    const file = fileFor(base, req.url || '/');
    if (!file) return send(res, 403, 'forbidden\n', head);
    let info;
    try {
      info = await stat(file);
    } catch {
      return send(res, 404, 'not found\n', head);
    }
    if (info.isDirectory()) {
      res.writeHead(301, { ...SECURITY_HEADERS, Location: (req.url || '/').split('?')[0] + '/' });
      return res.end();
    }
    if (!info.isFile()) return send(res, 404, 'not found\n', head);
    res.writeHead(200, {
      ...SECURITY_HEADERS,
      'Content-Type': MIME[extname(file).toLowerCase()] || 'application/octet-stream',
      'Content-Length': info.size,
      'Cache-Control': 'no-cache',
    });
    if (head) return res.end();
    createReadStream(file).on('error', () => res.destroy()).pipe(res);
  };
}

function listen(server, port) {
  return new Promise((ok, fail) => {
    const onError = (e) => {
      server.off('listening', onListening);
      fail(e);
    };
    const onListening = () => {
      server.off('error', onError);
      ok(server.address().port);
    };
    server.once('error', onError);
    server.once('listening', onListening);
    server.listen(port, HOST);
  });
}

/**
 * Starts serving root on 127.0.0.1. port: a number to use exactly (0: any free port), or
 * undefined for the PORT environment variable, else the first free port from 8080.
 * Resolves to { server, port, url, close() }.
 */
export async function serve({ root = DEFAULT_ROOT, port } = {}) {
  const server = createServer(handler(root));
  const wanted = port ?? (process.env.PORT ? Number(process.env.PORT) : undefined);
  let bound;
  if (wanted !== undefined) {
    bound = await listen(server, wanted);
  } else {
    for (let p = 8080; p < 8180 && bound === undefined; p++) {
      try {
        bound = await listen(server, p);
      } catch (e) {
        if (e.code !== 'EADDRINUSE') throw e;
      }
    }
    if (bound === undefined) throw new Error('no free port in 8080-8179 (set PORT)');
  }
  const url = `http://${HOST}:${bound}/`;
  return { server, port: bound, url, close: () => new Promise((ok) => server.close(ok)) };
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const { url } = await serve();
  console.log(`bodyfuse: serving www/ at ${url}`);
}
