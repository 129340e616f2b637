// A small synthetic scan sequence for the end-to-end test: a coloured point-cloud person
// (head, torso, arms, legs as capsules), in millimetres with +Z up like many scanners, whose
// arms rise from frame to frame. Deterministic.

/** A seeded pseudo-random generator in [0, 1). */
function random(seed) {
  let s = seed >>> 0;
  return () => {
    s = (s + 0x6d2b79f5) >>> 0;
    let t = s;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const SKIN = [224, 172, 140];
const SHIRT = [40, 120, 220];
const TROUSERS = [60, 60, 70];

/** Points on a capsule from a to b (metres, Z up) of radius r. */
function capsule(rand, a, b, r, count, color, out) {
  const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  for (let i = 0; i < count; i++) {
    // A random direction, pushed out by r from a random point on the segment.
    const t = rand();
    const z = 2 * rand() - 1;
    const phi = 2 * Math.PI * rand();
    const s = Math.sqrt(1 - z * z);
    out.push({
      p: [a[0] + d[0] * t + r * s * Math.cos(phi), a[1] + d[1] * t + r * s * Math.sin(phi), a[2] + d[2] * t + r * z],
      c: color,
    });
  }
}

/** The person's points in frame k of n (arms from hanging to raised), in metres, Z up. */
export function personPoints(k, n, pointsPerPart = 600) {
  const rand = random(1234 + k);
  const out = [];
  const raise = (Math.PI * 0.8 * k) / Math.max(1, n - 1);
  capsule(rand, [0, 0, 1.63], [0, 0, 1.63], 0.11, pointsPerPart, SKIN, out);
  capsule(rand, [0, 0, 1.0], [0, 0, 1.42], 0.17, pointsPerPart * 2, SHIRT, out);
  for (const side of [-1, 1]) {
    const shoulder = [side * 0.22, 0, 1.42];
    const len = 0.62;
    const hand = [shoulder[0] + side * len * Math.sin(raise), 0, shoulder[2] - len * Math.cos(raise)];
    capsule(rand, shoulder, hand, 0.05, pointsPerPart, SKIN, out);
    capsule(rand, [side * 0.1, 0, 0.95], [side * 0.11, 0, 0.06], 0.07, pointsPerPart, TROUSERS, out);
  }
  return out;
}

/** A binary little-endian PLY (float x y z, uchar red green blue) of points, scaled by scale. */
export function binaryPly(points, scale) {
  const header =
    'ply\nformat binary_little_endian 1.0\ncomment bodyfuse e2e synthetic person\n' +
    `element vertex ${points.length}\n` +
    'property float x\nproperty float y\nproperty float z\n' +
    'property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n';
  const head = Buffer.from(header, 'latin1');
  const body = Buffer.alloc(points.length * 15);
  points.forEach(({ p, c }, i) => {
    const o = i * 15;
    body.writeFloatLE(p[0] * scale, o);
    body.writeFloatLE(p[1] * scale, o + 4);
    body.writeFloatLE(p[2] * scale, o + 8);
    body.writeUInt8(c[0], o + 12);
    body.writeUInt8(c[1], o + 13);
    body.writeUInt8(c[2], o + 14);
  });
  return Buffer.concat([head, body]);
}

/** A file whose header promises far more vertices than it holds. */
export function truncatedPly() {
  const full = binaryPly(personPoints(0, 1, 50), 1000);
  return full.subarray(0, full.length - 200);
}
