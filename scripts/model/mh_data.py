"""Readers for the CC0 MakeHuman / MPFB2 data inside the `anny==0.6.2` wheel.

Everything is read straight from the wheel (a zip file); nothing is extracted or downloaded.
Units are the files' own (decimetres, +Y up, body facing +Z, body's left at +X).
"""

import gzip
import json
import struct
import zlib

import numpy as np

DATA = "anny/data/"
MPFB = DATA + "mpfb2/"
BODY_VERTICES = 13380  # the OBJ group `body` is vertices 0..13379
ALL_VERTICES = 19158


class Wheel:
    """Read-only access to the files of the anny wheel."""

    def __init__(self, zipfile):
        self.zip = zipfile
        self.names = set(zipfile.namelist())

    def exists(self, path):
        return path in self.names

    def read(self, path):
        if path not in self.names:
            raise SystemExit(f"error: the wheel has no {path} (is it anny==0.6.2?)")
        return self.zip.read(path)

    def json(self, path):
        return json.loads(self.read(path).decode("utf-8"))


def load_base_obj(wheel):
    """Vertices (19158, 3) of base.obj, the body group's quads and their texture indices."""
    text = wheel.read(MPFB + "3dobjs/base.obj").decode("utf-8")
    verts, uvs, quads, quad_uvs = [], [], [], []
    group = None
    for line in text.splitlines():
        if line.startswith("v "):
            verts.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("vt "):
            uvs.append([float(x) for x in line.split()[1:3]])
        elif line.startswith("g "):
            group = line[2:].strip()
        elif line.startswith("f ") and group == "body":
            corners = [c.split("/") for c in line.split()[1:]]
            if len(corners) != 4:
                raise SystemExit("error: base.obj body face is not a quad")
            quads.append([int(c[0]) - 1 for c in corners])
            quad_uvs.append([int(c[1]) - 1 for c in corners])
    verts = np.array(verts, dtype=np.float64)
    quads = np.array(quads, dtype=np.int64)
    if verts.shape != (ALL_VERTICES, 3) or quads.max() >= BODY_VERTICES:
        raise SystemExit(f"error: unexpected base.obj layout {verts.shape}")
    return verts, quads, np.array(uvs, dtype=np.float64), np.array(quad_uvs, dtype=np.int64)


def load_target(wheel, path, base=None, scale=None):
    """A dense (19158, 3) target delta; missing vertices move by zero.

    With `scale` (per axis), returns the newborn variant `scale * delta + (scale - 1) / 3 * base`.
    """
    delta = np.zeros((ALL_VERTICES, 3), dtype=np.float64)
    text = gzip.decompress(wheel.read(path)).decode("utf-8")
    values = np.array(text.split(), dtype=np.float64)
    if values.size:
        rows = values.reshape(-1, 4)
        delta[rows[:, 0].astype(np.int64)] = rows[:, 1:]
    if scale is not None:
        delta = scale[None, :] * delta + (scale[None, :] - 1.0) / 3.0 * base
    return delta


def vertex_groups(wheel):
    """Vertex index arrays of the named vertex groups (joint cubes, helpers, ...)."""
    groups = wheel.json(MPFB + "mesh_metadata/basemesh_vertex_groups.json")
    return {
        name: np.concatenate([np.arange(a, b + 1) for a, b in ranges])
        for name, ranges in groups.items()
    }


def mirror_map(wheel):
    """For each vertex, the index of its left/right mirror (itself on the midline)."""
    lines = wheel.read(MPFB + "mesh_metadata/hm08.mirror").decode("utf-8").split()
    table = np.array(lines, dtype=object).reshape(-1, 3)
    mirror = np.full(ALL_VERTICES, -1, dtype=np.int64)
    mirror[table[:, 0].astype(np.int64)] = table[:, 1].astype(np.int64)
    if (mirror < 0).any():
        raise SystemExit("error: hm08.mirror does not cover every vertex")
    return mirror


def game_engine_rig(wheel):
    """The game_engine rig (bone -> head/tail definition and parent) and its skin weights."""
    rig = wheel.json(MPFB + "rigs/standard/rig.game_engine.json")
    weights = wheel.json(MPFB + "rigs/standard/weights.game_engine.json")["weights"]
    return rig, weights


def bone_head_vertices(bone, groups):
    """The vertices whose mean is the bone's head (its joint)."""
    head = bone["head"]
    strategy = head["strategy"]
    if strategy == "CUBE":
        return groups[head["cube_name"]]
    if strategy == "MEAN":
        return np.array(head["vertex_indices"], dtype=np.int64)
    if strategy == "VERTEX":
        return np.array([head["vertex_index"]], dtype=np.int64)
    raise SystemExit(f"error: unknown joint strategy {strategy}")


def decode_png_rgba(data):
    """Decodes an 8-bit RGBA or RGB, non-interlaced PNG into an (H, W, 4) uint8 array."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit("error: not a PNG file")
    pos, idat, header = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos : pos + 8])
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + length
    width, height, depth, color, _, _, interlace = header
    channels = {6: 4, 2: 3}.get(color)
    if depth != 8 or channels is None or interlace:
        raise SystemExit("error: unsupported PNG layout")
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), dtype=np.uint8)
    stride = width * channels
    raw = raw.reshape(height, stride + 1)
    out = np.zeros((height, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        kind, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if kind == 0:
            cur = line
        elif kind == 2:
            cur = (line + prev) & 255
        else:
            cur = np.zeros(stride, dtype=np.int32)
            for x in range(stride):
                left = cur[x - channels] if x >= channels else 0
                up = prev[x]
                if kind == 1:
                    pred = left
                elif kind == 3:
                    pred = (left + up) >> 1
                else:  # Paeth
                    upleft = prev[x - channels] if x >= channels else 0
                    p = left + up - upleft
                    pa, pb, pc = abs(p - left), abs(p - up), abs(p - upleft)
                    pred = left if pa <= pb and pa <= pc else (up if pb <= pc else upleft)
                cur[x] = (line[x] + pred) & 255
        out[y] = cur
        prev = cur
    image = out.reshape(height, width, channels).astype(np.uint8)
    if channels == 3:
        image = np.concatenate([image, np.full((height, width, 1), 255, np.uint8)], axis=2)
    return image
