#!/usr/bin/env python3
"""Cross-session style on the three styles of one capture session (an experiment, not shipped).

Dataset-2 captured energetic (active), old (elderly) and tired (exhausted) in one session, and
dataset-1 captured the same three in one session of its own (the MANIFEST's groups). Told apart
inside one session, these styles cannot be told apart by the session, so training on dataset-2
and testing on dataset-1's walk, run and dash takes in these three styles (9 clips) measures
style transfer without the session leak. This script gives the baselines for the HMM figure of
config/train/one-session.toml: the same whole-clip gait descriptors and classifiers as
gait_descriptors.py, and a classifier that looks only at walking speed.

Run from the repository root after tests/reference/setup.sh (scikit-learn is in it):
    .venv-reference/bin/python docs/experiments/one_session_styles.py
"""
import os
import sys
from multiprocessing import Pool

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gait_descriptors import classifiers, clip, run, walk_run_files

THREE = ["energetic", "old", "tired"]


def main():
    with Pool(2) as pool:
        clips = [c for c in pool.map(clip, walk_run_files()) if c["style"] in THREE]
    d2 = [c for c in clips if c["ds"] == "2"]
    d1 = [c for c in clips if c["ds"] == "1"]
    keys = list(clips[0]["F"])
    print(f"{len(d2)} dataset-2 clips, {len(d1)} dataset-1 clips")
    for name in classifiers():
        for label, ks in [("speed only", ["speed"]), ("all descriptors", keys)]:
            if name in ("lda", "nb", "svm", "forest") and label == "speed only":
                continue
            f, b = run(d2, d1, name, ks), run(d1, d2, name, ks)
            print("%-9s %-16s d2->d1 %d/%d   d1->d2 %3d/%d" % (name, label, *f, *b))


if __name__ == "__main__":
    main()
