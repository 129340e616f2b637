"""Writes a body model as glTF 2.0 binary (.glb) in the layout of docs/body-model-format.md."""

import json
import struct

import numpy as np

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
DTYPES = {FLOAT: "<f4", UBYTE: "u1", USHORT: "<u2", UINT: "<u4"}


class GlbBuilder:
    """Collects accessors into one little-endian binary buffer, each view 4-byte aligned."""

    def __init__(self):
        self.bin = bytearray()
        self.views, self.accessors = [], []

    def accessor(self, array, component, width, target=None, minmax=False):
        array = np.ascontiguousarray(np.asarray(array).astype(DTYPES[component]))
        data = array.tobytes()
        while len(self.bin) % 4:
            self.bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.bin.extend(data)
        self.views.append(view)
        acc = {
            "bufferView": len(self.views) - 1,
            "componentType": component,
            "count": int(array.size // width),
            "type": TYPES[width],
        }
        if minmax:
            flat = array.reshape(-1, width)
            acc["min"] = [float(x) for x in flat.min(axis=0)]
            acc["max"] = [float(x) for x in flat.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def glb(self, document):
        document = dict(document)
        document["accessors"] = self.accessors
        document["bufferViews"] = self.views
        while len(self.bin) % 4:
            self.bin.append(0)
        document["buffers"] = [{"byteLength": len(self.bin)}]
        text = json.dumps(document, separators=(",", ":"), sort_keys=True).encode("utf-8")
        text += b" " * (-len(text) % 4)
        total = 12 + 8 + len(text) + 8 + len(self.bin)
        out = struct.pack("<4sII", b"glTF", 2, total)
        out += struct.pack("<I4s", len(text), b"JSON") + text
        out += struct.pack("<I4s", len(self.bin), b"BIN\x00") + bytes(self.bin)
        return out


def vertex_normals(vertices, triangles):
    """Area-weighted unit vertex normals."""
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    face = np.cross(b - a, c - a)
    normals = np.zeros_like(vertices)
    for i in range(3):
        np.add.at(normals, triangles[:, i], face)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-20)


def write_model_glb(model, metadata):
    """Serialises `model` (a dict of numpy arrays, see build_default_model.py) to .glb bytes."""
    g = GlbBuilder()
    verts = model["template"].astype(np.float32)
    tris = model["triangles"]
    joints = model["joint_template"]
    parents = model["parents"]
    shape = model["shape_basis"]  # (K, V, 3)
    k = shape.shape[0]
    n_joints = len(parents)

    attributes = {
        "POSITION": g.accessor(verts, FLOAT, 3, ARRAY_BUFFER, minmax=True),
        "NORMAL": g.accessor(vertex_normals(verts.astype(np.float64), tris), FLOAT, 3, ARRAY_BUFFER),
    }
    idx, wts = model["skin_joints"], model["skin_weights"]  # (V, S) each, S multiple of 4
    for s in range(idx.shape[1] // 4):
        attributes[f"JOINTS_{s}"] = g.accessor(idx[:, 4 * s : 4 * s + 4], UBYTE, 4, ARRAY_BUFFER)
        attributes[f"WEIGHTS_{s}"] = g.accessor(wts[:, 4 * s : 4 * s + 4], FLOAT, 4, ARRAY_BUFFER)
    attributes["_PART"] = g.accessor(model["part_labels"].astype(np.float32), FLOAT, 1, ARRAY_BUFFER)
    attributes["_COUPLING"] = g.accessor(model["coupling_weights"], FLOAT, 1, ARRAY_BUFFER)
    indices = g.accessor(tris.reshape(-1), UINT, 1, ELEMENT_ARRAY_BUFFER)
    targets = [{"POSITION": g.accessor(shape[i], FLOAT, 3, ARRAY_BUFFER, minmax=True)} for i in range(k)]

    ibm = np.tile(np.eye(4, dtype=np.float32), (n_joints, 1, 1))
    ibm[:, 3, :3] = -joints  # column-major: translation in the last column
    ibm_acc = g.accessor(ibm.reshape(-1), FLOAT, 16)

    nodes = [{"name": "body", "mesh": 0, "skin": 0}]
    for j in range(n_joints):
        p = parents[j]
        offset = joints[j] - (joints[p] if p >= 0 else 0.0)
        node = {"name": model["joint_names"][j], "translation": [float(x) for x in offset]}
        children = [1 + c for c in range(n_joints) if parents[c] == j]
        if children:
            node["children"] = children
        nodes.append(node)

    extras = dict(metadata)
    extras.update(
        {
            "format": "bodyfuse-body-model",
            "format_version": 1,
            "mesh": 0,
            "skin": 0,
            "joint_names": list(model["joint_names"]),
            "parents": [int(p) for p in parents],
            "joint_template": g.accessor(joints, FLOAT, 3),
            "joint_shape_dirs": g.accessor(model["joint_shape_dirs"], FLOAT, 3),
            "shape_components": k,
            "shape_std": [float(x) for x in model["shape_std"]],
            "part_names": list(model["part_names"]),
            "part_labels_attribute": "_PART",
            "coupling_weights_attribute": "_COUPLING",
        }
    )
    document = {
        "asset": {
            "version": "2.0",
            "generator": "bodyfuse scripts/model/build_default_model.py",
            "copyright": metadata["license"],
        },
        "extras": {"bodyfuse_body_model": extras},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": nodes,
        "meshes": [
            {
                "name": "body",
                "primitives": [
                    {"attributes": attributes, "indices": indices, "mode": 4, "targets": targets}
                ],
                "weights": [0.0] * k,
                "extras": {"targetNames": [f"shape_{i:02d}" for i in range(k)]},
            }
        ],
        "skins": [{"joints": list(range(1, n_joints + 1)), "inverseBindMatrices": ibm_acc, "skeleton": 1}],
    }
    return g.glb(document)
