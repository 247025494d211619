#!/usr/bin/env python3
"""Cross-session style with per-performer normalisation (an experiment, not shipped).

Each Bandai capture session (one performer) is told apart by its Hips OFFSET; here it only
groups clips for normalisation, never as a feature. Features are standardised (a) globally
over dataset-2, or (b) per session over every walk/run/dash clip of that session, with no
style labels (like speaker normalisation in speech). Then one Gaussian HMM per (action,
style) on dataset-2 (hmmlearn, 8 states, diag) classifies the style of dataset-1's 21 walk,
run and dash clips in the seven mapped styles, given the true action; and a nearest-centroid
classifier on per-clip mean |z| and std of z does the same.

Measured 2026-12-13: global 5/21 (HMM) and 5/21 (centroid); per session 7/21 and 7/21.

Run from the repository root, after `cargo build --release` and tests/reference/setup.sh:
    bash docs/experiments/extract_features.sh
    .venv-reference/bin/python docs/experiments/performer_normalisation.py
"""
import glob, os, re, sys, numpy as np, warnings
warnings.filterwarnings("ignore")
from hmmlearn.hmm import GaussianHMM
style_map = {"feminine":"feminine","masculine":"masculine","masculinity":"masculine","exhausted":"tired","tired":"tired",
             "active":"energetic","youthful":"young","childish":"young","elderly":"old","old":"old","normal":"neutral"}
clips = []
for f in sorted(glob.glob("/tmp/xs/feat/*.csv")):
    n = os.path.basename(f)[:-4]
    ds, action, style, take = re.match(r"dataset-(\d)_([^_]+)_([^_]+)_(\d+)", n).groups()
    x = np.loadtxt(f, delimiter=",", skiprows=1)[:, 2:]
    off = open(f[:-4] + ".offset").read().split()[1:]
    session = ds + ":" + ",".join(f"{float(v):.1f}" for v in off)
    clips.append(dict(name=n, ds=ds, action="walk" if action == "walk" else "run", style=style_map.get(style), raw=style, x=x, session=session))
print("sessions:", sorted({(c["ds"], c["session"]) for c in clips}))
train = [c for c in clips if c["ds"] == "2" and c["style"]]
test = [c for c in clips if c["ds"] == "1" and c["style"]]
print(len(train), "train,", len(test), "test")

def normalise(mode):
    allx = np.concatenate([c["x"] for c in train])
    g = (allx.mean(0), allx.std(0) + 1e-9)
    stats = {}
    if mode == "session":
        for s in {c["session"] for c in clips}:
            xs = np.concatenate([c["x"] for c in clips if c["session"] == s])  # every clip of that performer, no labels
            stats[s] = (xs.mean(0), xs.std(0) + 1e-9)
    for c in clips:
        m, sd = stats.get(c["session"], g) if mode == "session" else g
        c["z"] = (c["x"] - m) / sd

def run(mode, states=8, summary=False):
    normalise(mode)
    styles = sorted({c["style"] for c in train})
    correct = 0
    if summary:
        feat = lambda c: np.concatenate([np.abs(c["z"]).mean(0), c["z"].std(0)])
        cent = {(a, s): np.mean([feat(c) for c in train if c["action"] == a and c["style"] == s], 0) for a in ["walk","run"] for s in styles}
        for c in test:
            f = feat(c)
            best = min(styles, key=lambda s: np.sum((f - cent[(c["action"], s)])**2))
            correct += best == c["style"]
        return correct
    models = {}
    for a in ["walk", "run"]:
        for s in styles:
            xs = [c["z"] for c in train if c["action"] == a and c["style"] == s]
            m = GaussianHMM(n_components=states, covariance_type="diag", n_iter=35, random_state=1, min_covar=1e-2)
            m.fit(np.concatenate(xs), [len(x) for x in xs])
            models[(a, s)] = m
    for c in test:
        best = max(styles, key=lambda s: models[(c["action"], s)].score(c["z"]) / len(c["z"]))
        correct += best == c["style"]
    return correct

for mode in ["global", "session"]:
    print(mode, "HMM (true action):", run(mode), "/ 21;", "summary nearest-centroid:", run(mode, summary=True), "/ 21")
