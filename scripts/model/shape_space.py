"""Phenotype sampling, target blending and the PCA shape space (Eq. 2's B_s).

Blending follows Anny's rule (Apache-2.0): each phenotype value is clamped to its anchors and
split between the two neighbouring anchors; a target tagged with anchor keys S gets the product of
their weights; race weights are p_r / sum(p). Sampling follows Anny's calibration tables.
"""

import numpy as np

from mh_data import MPFB

VARIATIONS = {
    "race": ["african", "asian", "caucasian"],
    "gender": ["male", "female"],
    "age": ["newborn", "baby", "child", "young", "old"],
    "muscle": ["minmuscle", "averagemuscle", "maxmuscle"],
    "weight": ["minweight", "averageweight", "maxweight"],
    "height": ["minheight", "maxheight"],
    "proportions": ["idealproportions", "uncommonproportions"],
    "cupsize": ["mincup", "averagecup", "maxcup"],
    "firmness": ["minfirmness", "averagefirmness", "maxfirmness"],
}
NEWBORN_SCALE = np.array([0.922, 0.75, 0.922])  # x, y (up), z: newborn = scaled baby
ANCHORS = {
    key: (
        np.linspace(-1.0 / 3.0, 1.0, len(values))
        if key == "age"
        else np.linspace(0.0, 1.0, len(values))
    )
    for key, values in VARIATIONS.items()
    if key != "race"
}


def target_catalogue(wheel):
    """The 624 body-shape targets: (wheel path, anchor keys, is_newborn)."""
    macro = MPFB + "targets/macrodetails/"
    out = []
    V = VARIATIONS

    def load_age(age):
        return "baby" if age == "newborn" else age

    for g in V["gender"]:
        for a in V["age"]:
            for m in V["muscle"]:
                for w in V["weight"]:
                    path = f"{macro}universal-{g}-{load_age(a)}-{m}-{w}.target.gz"
                    out.append((path, (g, a, m, w), a == "newborn"))
    for r in V["race"]:
        for g in V["gender"]:
            for a in V["age"]:
                out.append((f"{macro}{r}-{g}-{load_age(a)}.target.gz", (r, g, a), a == "newborn"))
    for g in V["gender"]:
        for a in V["age"]:
            for m in V["muscle"]:
                for w in V["weight"]:
                    for h in V["height"]:
                        path = f"{macro}height/{g}-{load_age(a)}-{m}-{w}-{h}.target.gz"
                        out.append((path, (g, a, m, w, h), a == "newborn"))
    for g in V["gender"]:
        for a in V["age"][2:]:
            for m in V["muscle"]:
                for w in V["weight"]:
                    for p in V["proportions"]:
                        path = f"{macro}proportions/{g}-{a}-{m}-{w}-{p}.target.gz"
                        out.append((path, (g, a, m, w, p), False))
    breast = MPFB + "targets/breast/"
    for a in V["age"]:
        for m in V["muscle"]:
            for w in V["weight"]:
                for c in V["cupsize"]:
                    for f in V["firmness"]:
                        path = f"{breast}female-{a}-{m}-{w}-{c}-{f}.target.gz"
                        if wheel.exists(path):
                            out.append((path, ("female", a, m, w, c, f), False))
    for path, _, _ in out:
        if not wheel.exists(path):
            raise SystemExit(f"error: the wheel lacks target {path}")
    return out


def interpolation_weights(values, anchors):
    """(n, len(anchors)) weights of the two anchors around each (clamped) value."""
    values = np.clip(values, anchors[0], anchors[-1])
    idx = np.clip(np.searchsorted(anchors, values, side="left"), 1, len(anchors) - 1)
    lo, hi = anchors[idx - 1], anchors[idx]
    alpha = (values - lo) / (hi - lo)
    out = np.zeros((len(values), len(anchors)))
    rows = np.arange(len(values))
    out[rows, idx - 1] = 1.0 - alpha
    out[rows, idx] += alpha
    return out


def blend_coefficients(phenotypes, catalogue):
    """(n, targets) blend coefficients of the sampled phenotypes (Anny's product rule)."""
    n = len(phenotypes["age"])
    weight = {}
    for key, names in VARIATIONS.items():
        if key == "race":
            p = np.stack([phenotypes[r] for r in names], axis=1)
            w = p / p.sum(axis=1, keepdims=True)
        else:
            w = interpolation_weights(phenotypes[key], ANCHORS[key])
        for i, name in enumerate(names):
            weight[name] = w[:, i]
    coeffs = np.ones((n, len(catalogue)))
    for t, (_, keys, _) in enumerate(catalogue):
        for key in keys:
            coeffs[:, t] *= weight[key]
    return coeffs


def _interp(x, xs, ys):
    return np.interp(x, np.asarray(xs), np.asarray(ys))


def sample_phenotypes(rng, n, calibration, years):
    """Samples n plausible phenotypes with morphological ages uniform in `years` (lo, hi)."""
    morph_age = rng.uniform(years[0], years[1], n)
    mapping = calibration["boys"]["morphological_age_mapping"]
    age = _interp(morph_age, mapping["morphological_age_anchors"], mapping["anny_age_anchors"])
    gender = rng.uniform(0.0, 1.0, n)
    out = {"age": age, "gender": gender}
    for key in ["height", "weight", "muscle", "proportions"]:
        draws = {}
        for table in ["boys", "girls"]:
            dist = calibration[table][f"conditional_{key}_distribution"]
            a = _interp(age, dist["age_anchors"], dist["alpha_anchors"])
            b = _interp(age, dist["age_anchors"], dist["beta_anchors"])
            draws[table] = rng.beta(a, b)
        out[key] = np.where(gender <= 0.5, draws["boys"], draws["girls"])
    for key in ["african", "asian", "caucasian", "cupsize", "firmness"]:
        out[key] = rng.uniform(0.0, 1.0, n)
    return out


class ShapeSpace:
    """PCA of pelvis-centred bodies, computed exactly in the target-coefficient space.

    Bodies are x(c) = 0.1 * (base' + c D') over the shipped vertices (metres), where ' means
    centred on the body's own pelvis joint. With coefficient covariance S and Gram matrix
    G = 0.01 D' D'^T, the non-zero eigenpairs of the vertex covariance D'^T S D' / 100 follow from the
    small symmetric matrix S^(1/2) G S^(1/2).
    """

    def __init__(self, deltas, base, coeffs):
        # deltas: (T, 3V) centred target deltas in dm; base: (3V,) centred base in dm.
        self.deltas = deltas
        self.base = base
        self.mean_coeffs = coeffs.mean(axis=0)
        centred = coeffs - self.mean_coeffs
        self.coeff_cov = centred.T @ centred / len(coeffs)
        gram = 0.01 * (deltas @ deltas.T)
        lam, u = np.linalg.eigh(self.coeff_cov)
        lam = np.clip(lam, 0.0, None)
        root = u * np.sqrt(lam)[None, :]  # S = root root^T
        small = root.T @ gram @ root
        s, v = np.linalg.eigh(0.5 * (small + small.T))
        order = np.argsort(s)[::-1]
        s, v = np.clip(s[order], 0.0, None), v[:, order]
        self.total_variance = float(np.trace(gram @ self.coeff_cov))
        self.variances = s
        keep = s > 1e-12 * s[0]
        # Coefficient-space directions whose images are the unit principal directions.
        self.directions = (root @ v[:, keep]) / np.sqrt(s[keep])[None, :]
        self.gram = gram

    def mean_body(self):
        return 0.1 * (self.base + self.mean_coeffs @ self.deltas)

    def basis(self, k):
        """(k, 3V) shape blend shapes B_s, scaled so that beta has unit variance."""
        a = self.directions[:, :k] * np.sqrt(self.variances[:k])[None, :]
        basis = 0.1 * (a.T @ self.deltas)
        # Deterministic sign: each component's largest-magnitude entry is positive.
        sign = np.sign(basis[np.arange(k), np.argmax(np.abs(basis), axis=1)])
        return basis * sign[:, None], sign

    def projector(self, k, sign):
        """(T, k) matrix P with beta = (c - mean) P for any coefficient vector c."""
        p = self.gram @ self.directions[:, :k] / np.sqrt(self.variances[:k])[None, :]
        return p * sign[None, :]

    def explained(self, k):
        return float(self.variances[:k].sum() / self.total_variance)
