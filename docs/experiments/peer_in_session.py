#!/usr/bin/env python3
"""A peer on motif's in-session split: hmmlearn GaussianHMM (8 states, diag, hmmlearn's own
k-means initialisation, min_covar 1e-2), one per action and per (action, style), on the same
standardised thesis features over all joints (Butterworth-4 at 6 Hz, zero phase) and the same
training / held-out takes as config/train/in-session.toml (read from the model file).

Measured 2026-12-13: action 74/76, style 74/76 (motif on the same split: 76/76, 76/76).

Run from the repository root:
    bash docs/experiments/extract_features.sh
    motif train --config config/train/in-session.toml -o /tmp/in-all.motif
    motif model export /tmp/in-all.motif --json > /tmp/in-all.json
    .venv-reference/bin/python docs/experiments/peer_in_session.py
"""
import glob, json, os, re, numpy as np, warnings
warnings.filterwarnings("ignore")
from hmmlearn.hmm import GaussianHMM
doc = json.load(open("/tmp/in-all.json"))
val = set(f.replace(".bvh.gz", "") for f in doc["info"]["validation_files"])
train_files = set(f.replace(".bvh.gz", "") for f in doc["info"]["training_files"])
smap = {"feminine":"feminine","masculine":"masculine","exhausted":"tired","active":"energetic","youthful":"young","elderly":"old","normal":"neutral"}
clips = []
for f in sorted(glob.glob("/tmp/xs/feat/dataset-2_*.csv")):
    n = os.path.basename(f)[:-4]
    _, action, style, _ = re.match(r"dataset-(\d)_([^_]+)_([^_]+)_(\d+)", n).groups()
    clips.append(dict(name=n, action=action, style=smap[style], x=np.loadtxt(f, delimiter=",", skiprows=1)[:, 2:]))
tr = [c for c in clips if c["name"] in train_files]; te = [c for c in clips if c["name"] in val]
allx = np.concatenate([c["x"] for c in tr]); m, s = allx.mean(0), allx.std(0) + 1e-9
for c in clips: c["z"] = (c["x"] - m) / s
def fit(cs):
    h = GaussianHMM(n_components=8, covariance_type="diag", n_iter=35, random_state=1, min_covar=1e-2)
    h.fit(np.concatenate([c["z"] for c in cs]), [len(c["z"]) for c in cs]); return h
actions = {a: fit([c for c in tr if c["action"] == a]) for a in ["walk", "run"]}
styles = {(a, st): fit([c for c in tr if c["action"] == a and c["style"] == st]) for a in ["walk", "run"] for st in sorted(set(smap.values()))}
ra = rs = 0
for c in te:
    a = max(actions, key=lambda k: actions[k].score(c["z"]) / len(c["z"]))
    st = max([k[1] for k in styles if k[0] == a], key=lambda k: styles[(a, k)].score(c["z"]) / len(c["z"]))
    ra += a == c["action"]; rs += st == c["style"]
print(f"hmmlearn GaussianHMM (8 states, diag, its own k-means init), same split: action {ra}/{len(te)}, style {rs}/{len(te)}")
