#!/usr/bin/env python3
"""Cross-session style from whole-clip gait descriptors (an experiment, not shipped).

Instead of frame-level HMMs, each clip becomes 23 interpretable gait descriptors computed
from world joint positions (forward kinematics by tests/reference/fk_reference.py) over its
moving part: speed, stride frequency and length, step width, bounce, lateral sway, trunk and
head lean, shoulder yaw and pelvis / shoulder roll amplitude, arm swing, hand height and
spread, elbow and knee angles, foot lift, toe-out. Per action (walk; run = run + dash), six
classifiers are trained on dataset-2 and tested on dataset-1's 21 walk/run/dash clips in the
seven mapped styles (d2->d1), and the other way round (d1->d2, 387 clips) as a check.

Measured 2026-12-13 (d2->d1 of 21 / d1->d2 of 387): nearest centroid 9 / 102, shrunk LDA 9 / 79,
logistic regression 7 / 97, Gaussian naive Bayes 3 / 83, RBF SVM 2 / 92, random forest 5 / 128.
Greedy feature selection on d1->d2 picks shoulder yaw, arm swing, bounce, knee angle; with
those d2->d1 falls to 6-9/21. Style descriptors that separate the styles inside one capture
session do not carry to another performer: the per-style means (printed) differ in sign
between the datasets for most descriptors (e.g. toe-out for feminine, elbow angle for
energetic); only speed for old and energetic walks and step width / hand spread for feminine
agree.

Run from the repository root after tests/reference/setup.sh, with scikit-learn added:
    .venv-reference/bin/pip install scikit-learn
    .venv-reference/bin/python docs/experiments/gait_descriptors.py
"""
import glob, os, re, sys, warnings
from multiprocessing import Pool

import numpy as np
from sklearn.discriminant_analysis import LinearDiscriminantAnalysis as LDA
from sklearn.ensemble import RandomForestClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.naive_bayes import GaussianNB
from sklearn.neighbors import NearestCentroid
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

sys.path.insert(0, "tests/reference")
from fk_reference import forward_kinematics, load

warnings.filterwarnings("ignore")
B = "../shared/data/bandai-namco-research-motiondataset/dataset"
STYLE_MAP = {"feminine": "feminine", "masculine": "masculine", "masculinity": "masculine",
             "exhausted": "tired", "tired": "tired", "active": "energetic", "youthful": "young",
             "childish": "young", "elderly": "old", "old": "old", "normal": "neutral"}
STYLES = ["neutral", "feminine", "masculine", "tired", "energetic", "young", "old"]


def unit(v): return v / (np.linalg.norm(v, axis=-1, keepdims=True) + 1e-9)
def angle(a, b): return np.degrees(np.arccos(np.clip(np.sum(unit(a)*unit(b), -1), -1, 1)))
def descriptors(pos, names, ft):
    j = {n: i for i, n in enumerate(names)}
    P = lambda n: pos[:, j[n]].astype(np.float64)
    fps = 1 / ft
    hips = P("Hips")
    lat = P("UpperLeg_R") - P("UpperLeg_L"); lat[:, 1] = 0; lat = unit(lat)
    up = np.array([0, 1, 0.])
    fwd = unit(np.cross(lat, up))
    # orient forward along travel
    vel = np.gradient(hips, axis=0) * fps; vel[:, 1] = 0
    if np.mean(np.sum(vel * fwd, -1)) < 0: fwd = -fwd; lat = -lat
    # trim: keep frames where speed above 30% of median speed of the moving part
    sp = np.linalg.norm(vel, axis=-1)
    k = max(5, int(0.5 * fps)); spk = np.convolve(sp, np.ones(k) / k, "same")
    keep = spk > 0.5 * np.percentile(spk, 75)
    if keep.sum() < fps: keep[:] = True
    body = lambda p: np.stack([np.sum((p - hips) * lat, -1), (p - hips)[:, 1], np.sum((p - hips) * fwd, -1)], -1)  # lat, up, fwd
    F = {}
    F["speed"] = np.median(sp[keep])
    d = body(P("Foot_L")) - body(P("Foot_R"))
    sig = d[keep, 2] - d[keep, 2].mean()
    spec = np.abs(np.fft.rfft(sig * np.hanning(len(sig)), n=4096)); fr = np.fft.rfftfreq(4096, ft)
    band = (fr > 0.3) & (fr < 3.5); F["stride_hz"] = fr[band][np.argmax(spec[band])]
    F["stride_len"] = F["speed"] / F["stride_hz"]
    F["foot_sep_fwd"] = np.std(d[keep, 2])
    F["step_width"] = np.mean(np.abs(d[keep, 0]))
    h = hips[keep, 1]; F["hips_height"] = np.mean(h); F["bounce"] = np.std(h - np.convolve(h, np.ones(k)/k, "same"))
    # lateral sway: hips lateral offset from smoothed path
    hl = np.sum(hips * lat, -1)[keep]; F["sway"] = np.std(hl - np.convolve(hl, np.ones(k)/k, "same"))
    trunk = P("Neck") - P("Hips")
    F["trunk_fwd"] = np.degrees(np.mean(np.arctan2(np.sum(trunk*fwd,-1), trunk[:,1])[keep]))
    F["trunk_lat_std"] = np.degrees(np.std(np.arctan2(np.sum(trunk*lat,-1), trunk[:,1])[keep]))
    head = P("Head") - P("Neck")
    F["head_fwd"] = np.degrees(np.mean(np.arctan2(np.sum(head*fwd,-1), head[:,1])[keep])) - F["trunk_fwd"]
    for side in "LR":
        hb = body(P("Hand_" + side))[keep]
        F["hand_swing_" + side] = np.std(hb[:, 2])
        F["hand_height_" + side] = np.mean(hb[:, 1])
        F["hand_out_" + side] = np.mean(np.abs(hb[:, 0]))
        F["hand_fwd_" + side] = np.mean(hb[:, 2])
        F["elbow_" + side] = np.mean(angle(P("UpperArm_"+side) - P("LowerArm_"+side), P("Hand_"+side) - P("LowerArm_"+side))[keep])
        kn = angle(P("UpperLeg_"+side) - P("LowerLeg_"+side), P("Foot_"+side) - P("LowerLeg_"+side))[keep]
        F["knee_min_" + side] = np.percentile(kn, 5); F["knee_mean_" + side] = np.mean(kn)
        ft_ = P("Foot_"+side)[keep, 1]; F["foot_lift_" + side] = np.percentile(ft_, 95) - np.percentile(ft_, 5)
        toe = P("Toes_"+side) - P("Foot_"+side); toe[:,1] = 0
        F["toe_out_" + side] = np.degrees(np.mean(np.arcsin(np.clip(np.sum(unit(toe)*lat,-1),-1,1))[keep])) * (1 if side=="R" else -1)
    sh = P("UpperArm_R") - P("UpperArm_L"); sh[:,1]=0
    yaw_sh = np.degrees(np.arcsin(np.clip(np.sum(unit(sh)*fwd,-1),-1,1)))[keep]
    F["shoulder_yaw_amp"] = np.std(yaw_sh)
    pel = P("UpperLeg_R") - P("UpperLeg_L")
    F["pelvis_roll_amp"] = np.degrees(np.std(np.arctan2(pel[:,1], np.linalg.norm(pel[:,[0,2]],axis=1))[keep]))
    sh3 = P("UpperArm_R") - P("UpperArm_L")
    F["shoulder_roll_amp"] = np.degrees(np.std(np.arctan2(sh3[:,1], np.linalg.norm(sh3[:,[0,2]],axis=1))[keep]))
    # average L/R
    for key in ["hand_swing","hand_height","hand_out","hand_fwd","elbow","knee_min","knee_mean","foot_lift","toe_out"]:
        F[key] = (F.pop(key+"_L") + F.pop(key+"_R")) / 2
    return F


def clip(path):
    name = os.path.basename(path)[: -len(".bvh.gz")]
    ds, action, style, _ = re.match(r"dataset-(\d)_([^_]+)_([^_]+)_(\d+)", name).groups()
    mocap = load(path)
    joints, pos, _, _ = forward_kinematics(mocap)
    F = descriptors(pos, [j[0] for j in joints], float(mocap.frame_time))
    return dict(ds=ds, raw_action=action, action="walk" if action == "walk" else "run",
                style=STYLE_MAP.get(style), F=F)


def classifiers():
    scaled = lambda m: make_pipeline(StandardScaler(), m)
    return {"centroid": scaled(NearestCentroid()),
            "lda": scaled(LDA(solver="lsqr", shrinkage="auto")),
            "logreg": scaled(LogisticRegression(C=0.3, max_iter=2000)),
            "nb": scaled(GaussianNB()), "svm": scaled(SVC(C=1)),
            "forest": RandomForestClassifier(300, random_state=0)}


def run(train, test, name, keys):
    correct = 0
    X = lambda cs: np.array([[c["F"][k] for k in keys] for c in cs])
    for a in ["walk", "run"]:
        tr = [c for c in train if c["action"] == a]
        te = [c for c in test if c["action"] == a]
        y = [c["style"] for c in tr]
        try:
            m = classifiers()[name].fit(X(tr), y)
        except ValueError:  # LDA needs more samples than classes (d1 walk has 7 for 7)
            m = classifiers()["centroid"].fit(X(tr), y)
        correct += int(np.sum(m.predict(X(te)) == np.array([c["style"] for c in te])))
    return correct, len(test)


def walk_run_files():
    """Dataset-2's walk and run takes, then dataset-1's walk, run and dash takes."""
    return sorted(glob.glob(f"{B}/Bandai-Namco-Research-Motiondataset-2/data/dataset-2_walk_*.bvh.gz")
                  + glob.glob(f"{B}/Bandai-Namco-Research-Motiondataset-2/data/dataset-2_run_*.bvh.gz")
                  + [f for a in ["walk", "run", "dash"]
                     for f in glob.glob(f"{B}/Bandai-Namco-Research-Motiondataset-1/data/dataset-1_{a}_*.bvh.gz")])


def main():
    files = walk_run_files()
    with Pool(2) as pool:
        clips = [c for c in pool.map(clip, files) if c["style"]]
    keys = list(clips[0]["F"])
    d2 = [c for c in clips if c["ds"] == "2"]
    d1 = [c for c in clips if c["ds"] == "1"]
    for a in ["walk", "run"]:
        print(f"== per-style means, {a}")
        print("%-16s" % "", " ".join("%9s" % k[:9] for k in keys))
        for ds, cs in [("d2", d2), ("d1", d1)]:
            for s in STYLES:
                sel = [c for c in cs if c["style"] == s and c["raw_action"] == a]
                if sel:
                    m = np.mean([[c["F"][k] for k in keys] for c in sel], 0)
                    print("%-16s" % f"{ds} {s} ({len(sel)})", " ".join("%9.2f" % v for v in m))
    for name in classifiers():
        f, b = run(d2, d1, name, keys), run(d1, d2, name, keys)
        print("%-9s d2->d1 %2d/%d   d1->d2 %3d/%d" % (name, *f, *b))


if __name__ == "__main__":
    main()
