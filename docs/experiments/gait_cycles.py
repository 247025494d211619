#!/usr/bin/env python3
"""Cross-session style from the mean gait cycle, time-warped to a common phase (an experiment,
not shipped).

Each clip becomes its mean gait cycle: cycles are cut where the left foot comes down (its height
falls through the lowest third of its range after being in the highest third, as the restyle
module cuts them), each is warped to 32 phase bins, and the cycles are averaged. The cycle holds
the body-frame positions (lateral, up, forward, relative to the hips, in the hips' heading) of
the head, hands, elbows, knees and feet: 9 joints x 3 axes x 32 bins. Every Bandai skeleton has
the same bone lengths, so no size normalisation is needed; the phase warp takes out cadence.
Three variants: the cycle as it is, the cycle less its mean pose (the motion alone), and the
mean pose alone. Per action (walk; run = run + dash), three classifiers are trained on
dataset-2 and tested on dataset-1's 21 walk/run/dash clips in the seven mapped styles (d2->d1),
and the other way round (d1->d2) as a check. Clips with fewer than one whole cycle (the short
dashes) are warped whole.

Measured 2026-12-13 (d2->d1 of 21 / d1->d2 of 387; median 4 cycles per clip):
    cycle:  nearest centroid 8 / 136, shrunk LDA 9 / 77, logistic regression 8 / 166
    motion: nearest centroid 8 / 153, shrunk LDA 8 / 51, logistic regression 8 / 157
    pose:   nearest centroid 7 / 159, shrunk LDA 7 / 94, logistic regression 6 / 156
No better than the HMMs' 8/21 or the whole-clip descriptors' 9/21: taking out cadence and
comparing the cycle phase by phase does not make the styles of one session look like the
same styles of another.

Run from the repository root after tests/reference/setup.sh, with scikit-learn added:
    .venv-reference/bin/pip install scikit-learn
    .venv-reference/bin/python docs/experiments/gait_cycles.py
"""
import os, re, sys, warnings
from multiprocessing import Pool

import numpy as np
from sklearn.discriminant_analysis import LinearDiscriminantAnalysis as LDA
from sklearn.linear_model import LogisticRegression
from sklearn.neighbors import NearestCentroid
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

sys.path.insert(0, "tests/reference")
sys.path.insert(0, "docs/experiments")
from fk_reference import forward_kinematics, load
from gait_descriptors import STYLE_MAP, unit, walk_run_files

warnings.filterwarnings("ignore")
BINS = 32
JOINTS = ["Head", "Hand_L", "Hand_R", "LowerArm_L", "LowerArm_R", "LowerLeg_L", "LowerLeg_R",
          "Foot_L", "Foot_R"]


def contacts(height):
    """Frames where the foot comes down: it falls through the lowest third of its range after
    having been in the highest third."""
    lo, hi = np.min(height), np.max(height)
    low, high = lo + (hi - lo) / 3, hi - (hi - lo) / 3
    out, armed = [], False
    for t in range(1, len(height)):
        if height[t] >= high:
            armed = True
        if armed and height[t - 1] > low >= height[t]:
            out.append(t)
            armed = False
    return out


def warp(segment):
    """`segment` (frames x D) resampled to BINS phase bins."""
    n = len(segment)
    x = np.linspace(0, n - 1, BINS)
    return np.stack([np.interp(x, np.arange(n), segment[:, d]) for d in range(segment.shape[1])], 1)


def mean_cycle(pos, names):
    j = {n: i for i, n in enumerate(names)}
    P = lambda n: pos[:, j[n]].astype(np.float64)
    hips = P("Hips")
    lat = P("UpperLeg_R") - P("UpperLeg_L"); lat[:, 1] = 0; lat = unit(lat)
    fwd = unit(np.cross(lat, np.array([0, 1, 0.])))
    vel = np.gradient(hips, axis=0); vel[:, 1] = 0
    if np.mean(np.sum(vel * fwd, -1)) < 0:
        fwd, lat = -fwd, -lat
    body = np.concatenate([np.stack([np.sum((P(n) - hips) * lat, -1), (P(n) - hips)[:, 1],
                                     np.sum((P(n) - hips) * fwd, -1)], -1) for n in JOINTS], 1)
    cuts = contacts(P("Foot_L")[:, 1])
    cycles = [warp(body[a:b + 1]) for a, b in zip(cuts, cuts[1:]) if b - a >= 8]
    if not cycles:
        cycles = [warp(body)]
    return np.mean(cycles, 0), len(cycles)


def clip(path):
    name = os.path.basename(path)[: -len(".bvh.gz")]
    ds, action, style, _ = re.match(r"dataset-(\d)_([^_]+)_([^_]+)_(\d+)", name).groups()
    mocap = load(path)
    joints, pos, _, _ = forward_kinematics(mocap)
    cycle, n = mean_cycle(pos, [j[0] for j in joints])
    return dict(ds=ds, action="walk" if action == "walk" else "run", style=STYLE_MAP.get(style),
                cycle=cycle, cycles=n)


VARIANTS = {
    "cycle": lambda c: c.ravel(),
    "motion": lambda c: (c - c.mean(0)).ravel(),
    "pose": lambda c: c.mean(0),
}


def classifiers():
    scaled = lambda m: make_pipeline(StandardScaler(), m)
    return {"centroid": scaled(NearestCentroid()),
            "lda": scaled(LDA(solver="lsqr", shrinkage="auto")),
            "logreg": scaled(LogisticRegression(C=0.1, max_iter=3000))}


def run(train, test, name, variant):
    correct = 0
    X = lambda cs: np.array([VARIANTS[variant](c["cycle"]) for c in cs])
    for a in ["walk", "run"]:
        tr = [c for c in train if c["action"] == a]
        te = [c for c in test if c["action"] == a]
        try:
            m = classifiers()[name].fit(X(tr), [c["style"] for c in tr])
        except ValueError:  # LDA needs more samples than classes
            m = classifiers()["centroid"].fit(X(tr), [c["style"] for c in tr])
        correct += int(np.sum(m.predict(X(te)) == np.array([c["style"] for c in te])))
    return correct, len(test)


def main():
    files = walk_run_files()
    with Pool(2) as pool:
        clips = [c for c in pool.map(clip, files) if c["style"]]
    d2 = [c for c in clips if c["ds"] == "2"]
    d1 = [c for c in clips if c["ds"] == "1"]
    print(f"{len(d2)} dataset-2 clips, {len(d1)} dataset-1 clips; "
          f"cycles per clip: median {np.median([c['cycles'] for c in clips]):.0f}")
    for variant in VARIANTS:
        for name in classifiers():
            f, b = run(d2, d1, name, variant), run(d1, d2, name, variant)
            print("%-7s %-9s d2->d1 %2d/%d   d1->d2 %3d/%d" % (variant, name, *f, *b))


if __name__ == "__main__":
    main()
