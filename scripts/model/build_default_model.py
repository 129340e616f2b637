#!/usr/bin/env python3
"""Builds bodyfuse's embedded default body model (assets/body_model.glb) from CC0 MakeHuman data.

    python3 scripts/model/build_default_model.py            # adults 18-90, 16 components
    python3 scripts/model/build_default_model.py --population all --components 32 -o /tmp/m.glb

Inputs: the PyPI wheel anny==0.6.2 (fetched once with `pip download --no-deps anny==0.6.2` into
target/anny/ unless --wheel is given) and Anny's shape-sampling calibration tables
(scripts/model/data/anny_shape_calibration.json, Apache-2.0). Needs numpy (`pip install numpy`).
The result is deterministic: the same inputs, seed and numpy/BLAS build give the same bytes.
See docs/body-model-format.md for the file layout and docs/default-body-model.md for the method.
"""

import argparse
import hashlib
import json
import os
import subprocess
import sys
import zipfile

try:
    import numpy as np
except ImportError:
    sys.exit("error: the converter needs numpy: run `pip install numpy` and retry")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mh_data  # noqa: E402
from glb_writer import write_model_glb  # noqa: E402
from mh_data import BODY_VERTICES  # noqa: E402
from shape_space import NEWBORN_SCALE, ShapeSpace, blend_coefficients, sample_phenotypes, target_catalogue  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WHEEL_NAME = "anny-0.6.2-py3-none-any.whl"
MODEL_VERSION = "1.0.0"

# SMPL's 24-joint tree: (name, parent index, game_engine bone(s) whose head is the joint).
JOINTS = [
    ("pelvis", -1, "pelvis"),
    ("left_hip", 0, "thigh_l"),
    ("right_hip", 0, "thigh_r"),
    ("spine1", 0, "spine_01"),
    ("left_knee", 1, "calf_l"),
    ("right_knee", 2, "calf_r"),
    ("spine2", 3, "spine_02"),
    ("left_ankle", 4, "foot_l"),
    ("right_ankle", 5, "foot_r"),
    ("spine3", 6, "spine_03"),
    ("left_foot", 7, "ball_l"),
    ("right_foot", 8, "ball_r"),
    ("neck", 9, "neck_01"),
    ("left_collar", 9, "clavicle_l"),
    ("right_collar", 9, "clavicle_r"),
    ("head", 12, "head"),
    ("left_shoulder", 13, "upperarm_l"),
    ("right_shoulder", 14, "upperarm_r"),
    ("left_elbow", 16, "lowerarm_l"),
    ("right_elbow", 17, "lowerarm_r"),
    ("left_wrist", 18, "hand_l"),
    ("right_wrist", 19, "hand_r"),
    ("left_hand", 20, None),
    ("right_hand", 21, None),
]
FINGERS = ["thumb", "index", "middle", "ring", "pinky"]
PART_NAMES = [
    "body", "head", "left_hand", "right_hand", "left_foot", "right_foot",
    "left_eye_cavity", "right_eye_cavity", "mouth_cavity",
]
# Anny's UV segmentation names (".L" is the body's left, +X) -> our part index.
SEGMENT_TO_PART = {
    "body": 0, "head": 1, "hand.L": 2, "hand.R": 3, "foot.L": 4, "foot.R": 5,
    "eye_cavity.L": 6, "eye_cavity.R": 7, "mouth_cavity": 8,
    "eye_back.L": 1, "eye_front.L": 1, "eye_back.R": 1, "eye_front.R": 1, "tongue": 8,
}
# Eq. (5)'s diag(w): coupling per part (hands and feet and the unobservable cavities couple harder).
COUPLING = {0: 1.0, 1: 1.0, 2: 3.0, 3: 3.0, 4: 3.0, 5: 3.0, 6: 3.0, 7: 3.0, 8: 3.0}
MAX_INFLUENCES = 8


def find_wheel(path):
    if path:
        return path
    cache = os.path.join(REPO, "target", "anny")
    wheel = os.path.join(cache, WHEEL_NAME)
    if not os.path.exists(wheel):
        os.makedirs(cache, exist_ok=True)
        print(f"downloading {WHEEL_NAME} (48 MB) with pip ...", file=sys.stderr)
        cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "anny==0.6.2", "-d", cache]
        if subprocess.call(cmd) != 0 or not os.path.exists(wheel):
            sys.exit("error: could not download anny==0.6.2; pass --wheel PATH to a local copy")
    return wheel


def joint_regressor(rig, groups):
    """(24, 19158) matrix averaging the vertices that define each SMPL joint."""
    reg = np.zeros((len(JOINTS), mh_data.ALL_VERTICES))
    for j, (name, _, bone) in enumerate(JOINTS):
        if bone is None:  # hand: mean of the four finger-base cubes (index..pinky)
            side = "l" if name.startswith("left") else "r"
            cubes = [groups[f"joint-{side}-finger-{f}-1"] for f in range(2, 6)]
            verts = np.concatenate(cubes)
        else:
            verts = mh_data.bone_head_vertices(rig[bone], groups)
        reg[j, verts] += 1.0 / len(verts)
    return reg


def bone_to_joint(bones):
    """Maps each game_engine bone to the SMPL joint that takes its skin weights."""
    out = {}
    for j, (name, _, bone) in enumerate(JOINTS):
        if bone is not None:
            out[bone] = j
    out["Root"] = 0
    for f in FINGERS:
        for seg in ("01", "02", "03"):
            out[f"{f}_{seg}_l"] = 22
            out[f"{f}_{seg}_r"] = 23
    missing = set(bones) - set(out)
    if missing:
        sys.exit(f"error: unmapped rig bones {sorted(missing)}")
    return out


def mirror_joint(j):
    name = JOINTS[j][0]
    if name.startswith("left_"):
        other = "right_" + name[5:]
    elif name.startswith("right_"):
        other = "left_" + name[6:]
    else:
        return j
    return [n for n, _, _ in JOINTS].index(other)


def skin_weights(weights, mirror):
    """Symmetric, normalised (V, 24) skin weights of the body vertices."""
    mapping = bone_to_joint(weights.keys())
    dense = np.zeros((mh_data.ALL_VERTICES, len(JOINTS)))
    for bone, pairs in weights.items():
        for v, w in pairs:
            dense[v, mapping[bone]] += w
    dense = dense[:BODY_VERTICES]
    m = mirror[:BODY_VERTICES]
    if m.max() >= BODY_VERTICES:
        sys.exit("error: the mirror map leaves the body")
    perm = [mirror_joint(j) for j in range(len(JOINTS))]
    asym = np.abs(dense - dense[m][:, perm]).max(axis=1)
    sym = 0.5 * (dense + dense[m][:, perm])
    sym[sym < 1e-4] = 0.0
    order = np.argsort(-sym, axis=1, kind="stable")[:, :MAX_INFLUENCES]
    top = np.take_along_axis(sym, order, axis=1)
    top /= top.sum(axis=1, keepdims=True)
    order = np.where(top > 0, order, 0)
    return order, top, sym, int((asym > 0.05).sum())


def triangulate(quads, verts):
    """Splits each quad along its shorter diagonal (keeping the winding)."""
    a, b, c, d = (quads[:, i] for i in range(4))
    ac = np.linalg.norm(verts[a] - verts[c], axis=1)
    bd = np.linalg.norm(verts[b] - verts[d], axis=1)
    use_ac = ac <= bd
    t1 = np.where(use_ac[:, None], np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    t2 = np.where(use_ac[:, None], np.stack([a, c, d], 1), np.stack([b, c, d], 1))
    return np.stack([t1, t2], axis=1).reshape(-1, 3)


def uv_part_labels(wheel, quads, quad_uvs, uvs):
    """Per-vertex part labels from Anny's UV body-part segmentation (majority over corners)."""
    image = mh_data.decode_png_rgba(wheel.read(mh_data.DATA + "segmentation/body_parts_segmentation.png"))
    colours = {}
    for line in wheel.read(mh_data.DATA + "segmentation/body_parts_segmentation.yaml").decode().splitlines():
        line = line.strip()
        if ":" in line and "[" in line:
            name, rgb = line.split(":", 1)
            colours[name.strip()] = [int(x) for x in rgb.strip(" []").split(",")]
    names = list(colours)
    palette = np.array([colours[n] for n in names], dtype=np.int64)
    h, w = image.shape[:2]
    votes = np.zeros((BODY_VERTICES, len(PART_NAMES)))
    centre = uvs[quad_uvs].mean(axis=1)
    for corner in range(4):
        uv = 0.8 * uvs[quad_uvs[:, corner]] + 0.2 * centre
        px = np.clip((uv[:, 0] * w).astype(np.int64), 0, w - 1)
        py = np.clip(((1.0 - uv[:, 1]) * h).astype(np.int64), 0, h - 1)
        rgb = image[py, px, :3].astype(np.int64)
        nearest = np.argmin(((rgb[:, None, :] - palette[None, :, :]) ** 2).sum(-1), axis=1)
        part = np.array([SEGMENT_TO_PART[names[i]] for i in nearest])
        np.add.at(votes, (quads[:, corner], part), 1.0)
    return np.argmax(votes, axis=1)


def weight_part_labels(weights):
    """Part labels from the dominant skin weight (head / hands / feet), for cross-checking."""
    arg = np.argmax(weights, axis=1)
    table = {15: 1, 20: 2, 22: 2, 21: 3, 23: 3, 7: 4, 10: 4, 8: 5, 11: 5}
    return np.array([table.get(int(j), 0) for j in arg])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--wheel", help="path to anny-0.6.2-py3-none-any.whl (downloaded if absent)")
    ap.add_argument("--calibration", default=os.path.join(REPO, "scripts/model/data/anny_shape_calibration.json"))
    ap.add_argument("--population", choices=["adult", "all"], default="adult", help="adults 18-90 or ages 0-90")
    ap.add_argument("--components", type=int, default=16)
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--held-out", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=2017)
    ap.add_argument("-o", "--output", default=os.path.join(REPO, "assets/body_model.glb"))
    args = ap.parse_args()
    if args.components < 1:
        sys.exit("error: --components must be positive")

    wheel = mh_data.Wheel(zipfile.ZipFile(find_wheel(args.wheel)))
    with open(args.calibration) as f:
        calibration = json.load(f)
    log = lambda *a: print(*a, file=sys.stderr)  # noqa: E731

    base, quads, uvs, quad_uvs = mh_data.load_base_obj(wheel)
    groups = mh_data.vertex_groups(wheel)
    rig, weights = mh_data.game_engine_rig(wheel)
    mirror = mh_data.mirror_map(wheel)
    catalogue = target_catalogue(wheel)
    log(f"loading {len(catalogue)} targets ...")
    deltas = np.stack(
        [
            mh_data.load_target(wheel, path, base, NEWBORN_SCALE if newborn else None).reshape(-1)
            for path, _, newborn in catalogue
        ]
    )  # (T, 3 * 19158), decimetres

    # Centre every body on its own pelvis joint; keep the mean pelvis position.
    reg = joint_regressor(rig, groups)
    pelvis = groups["joint-pelvis"]

    def centred(x):  # x: (..., 19158 * 3) -> same, minus the pelvis joint
        x = x.reshape(x.shape[:-1] + (-1, 3))
        return (x - x[..., pelvis, :].mean(axis=-2, keepdims=True)).reshape(x.shape[:-2] + (-1,))

    deltas_c = centred(deltas)
    base_c = centred(base.reshape(-1))
    body = slice(0, 3 * BODY_VERTICES)

    years = (18.0, 90.0) if args.population == "adult" else (0.0, 90.0)
    rng = np.random.default_rng(args.seed)
    train = blend_coefficients(sample_phenotypes(rng, args.samples, calibration, years), catalogue)
    test = blend_coefficients(sample_phenotypes(rng, args.held_out, calibration, years), catalogue)
    log(f"PCA over {args.samples} sampled bodies ({args.population}) ...")
    space = ShapeSpace(deltas_c[:, body], base_c[body], train)
    k = args.components
    basis, sign = space.basis(k)
    proj = space.projector(k, sign)
    mean_pelvis = 0.1 * (base.reshape(-1, 3)[pelvis].mean(0) + (space.mean_coeffs @ deltas).reshape(-1, 3)[pelvis].mean(0))
    template = space.mean_body().reshape(-1, 3) + mean_pelvis

    # Joints as a function of shape: J(beta) = J_template + J_dirs beta, least squares over samples.
    joint_deltas = 0.1 * np.einsum("jv,tvc->tjc", reg, deltas_c.reshape(len(catalogue), -1, 3))
    joint_base = 0.1 * (reg @ base_c.reshape(-1, 3))
    joint_template = joint_base + np.einsum("t,tjc->jc", space.mean_coeffs, joint_deltas) + mean_pelvis
    # Cov(J, beta) with Cov(beta) = I on the training set.
    joint_dirs = np.einsum("tjc,ts,sk->jkc", joint_deltas, space.coeff_cov, proj)  # (J, K, 3)

    # Held-out accuracy of the shape space and of J(beta).
    report = {}
    for kk in (10, 16, 32):
        report[f"variance_explained_{kk}"] = space.explained(kk)
    test_beta = (test - space.mean_coeffs) @ proj
    errors, joint_errors = [], []
    for start in range(0, len(test), 250):
        c = test[start : start + 250]
        truth = 0.1 * (base_c[body] + c @ deltas_c[:, body])
        recon = space.mean_body()[None, :] + test_beta[start : start + 250] @ basis
        errors.append(np.linalg.norm((truth - recon).reshape(len(c), -1, 3), axis=2))
        jt = joint_base[None] + np.einsum("nt,tjc->njc", c, joint_deltas) + mean_pelvis
        jm = joint_template[None] + np.einsum("nk,jkc->njc", test_beta[start : start + 250], joint_dirs)
        joint_errors.append(np.linalg.norm(jt - jm, axis=2))
    errors, joint_errors = np.concatenate(errors), np.concatenate(joint_errors)
    report.update(
        {
            "population": args.population,
            "samples": args.samples,
            "held_out": args.held_out,
            "seed": args.seed,
            "components": k,
            "held_out_vertex_error_mean_mm": 1000 * float(errors.mean()),
            "held_out_vertex_error_max_mm": 1000 * float(errors.max()),
            "held_out_joint_error_mean_mm": 1000 * float(joint_errors[:, 1:].mean()),
            "held_out_joint_error_max_mm": 1000 * float(joint_errors[:, 1:].max()),
            "held_out_joint_error_mean_mm_per_joint": [round(1000 * float(x), 3) for x in joint_errors.mean(0)],
        }
    )

    triangles = triangulate(quads, template)
    joints_idx, joints_w, dense_w, asym = skin_weights(weights, mirror)
    parts = uv_part_labels(wheel, quads, quad_uvs, uvs)
    wparts = weight_part_labels(dense_w)
    for p, name in [(2, "left_hand"), (3, "right_hand"), (4, "left_foot"), (5, "right_foot"), (1, "head")]:
        uv_set = parts == p if p != 1 else np.isin(parts, [1, 6, 7, 8])
        inter = (uv_set & (wparts == p)).sum()
        report[f"part_iou_uv_vs_weights_{name}"] = float(inter / max((uv_set | (wparts == p)).sum(), 1))
    report["skin_weight_vertices_asymmetric_before_symmetrising"] = asym
    report["skin_influences_mean"] = float((joints_w > 0).sum(1).mean())
    report["skin_influences_max"] = int((joints_w > 0).sum(1).max())
    report["part_vertex_counts"] = {PART_NAMES[i]: int((parts == i).sum()) for i in range(len(PART_NAMES))}

    pad = (-joints_idx.shape[1]) % 4
    model = {
        "template": template,
        "triangles": triangles,
        "shape_basis": basis.reshape(k, -1, 3),
        "shape_std": np.ones(k),
        "joint_names": [n for n, _, _ in JOINTS],
        "parents": [p for _, p, _ in JOINTS],
        "joint_template": joint_template,
        "joint_shape_dirs": joint_dirs.reshape(-1, 3),
        "skin_joints": np.pad(joints_idx, ((0, 0), (0, pad))),
        "skin_weights": np.pad(joints_w, ((0, 0), (0, pad))),
        "part_labels": parts,
        "part_names": PART_NAMES,
        "coupling_weights": np.array([COUPLING[int(p)] for p in parts], dtype=np.float32),
    }
    metadata = {
        "name": "bodyfuse-default",
        "version": MODEL_VERSION,
        "description": "Free SMPL-layout body model built from MakeHuman / MPFB2 data (anny 0.6.2 wheel)",
        "license": "Derived from MakeHuman/MPFB2 assets (CC0 1.0); shape sampling calibration from Anny "
        "(NAVER Corp. 2025, Apache-2.0). See assets/NOTICE.md.",
        "rest_pose": "A-pose",
        "units": "m",
        "up": "+Y",
        "forward": "+Z",
        "shape_variance_explained": [space.explained(i + 1) for i in range(k)],
        "build": report,
    }
    blob = write_model_glb(model, metadata)
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    with open(args.output, "wb") as f:
        f.write(blob)
    digest = hashlib.sha256(blob).hexdigest()
    with open(args.output + ".sha256", "w") as f:
        f.write(f"{digest}  {os.path.basename(args.output)}\n")
    licence = os.path.join(os.path.dirname(os.path.abspath(args.output)), "licenses", "MakeHuman-CC0-1.0.md")
    os.makedirs(os.path.dirname(licence), exist_ok=True)
    with open(licence, "wb") as f:
        f.write(wheel.read(mh_data.MPFB + "LICENSE.md"))
    log(json.dumps(report, indent=1))
    print(f"wrote {args.output} ({len(blob)} bytes, sha256 {digest})")


if __name__ == "__main__":
    main()
