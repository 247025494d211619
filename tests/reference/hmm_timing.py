#!/usr/bin/env python3
"""Times hmmlearn's score per frame, for benches/hmm.rs to print beside its own figures.

Reads {"kind", "startprob", "transmat", "means"/"covars" or "emissionprob"/"n_features",
"sequence"} on stdin (the same model and sequence the bench uses) and prints one JSON line:
{"ns_per_frame": median over repeats of score(sequence) time / frames}.
"""
import json
import sys
import time

import numpy as np
from hmmlearn.hmm import CategoricalHMM, GaussianHMM

case = json.load(sys.stdin)
n = len(case["startprob"])
if case["kind"] == "gaussian":
    m = GaussianHMM(n_components=n, covariance_type="diag", init_params="")
    m.means_ = np.asarray(case["means"])
    m.covars_ = np.asarray(case["covars"])
    x = np.asarray(case["sequence"], dtype=float)
else:
    m = CategoricalHMM(n_components=n, n_features=case["n_features"], init_params="")
    m.emissionprob_ = np.asarray(case["emissionprob"])
    x = np.asarray(case["sequence"], dtype=int).reshape(-1, 1)
m.startprob_ = np.asarray(case["startprob"])
m.transmat_ = np.asarray(case["transmat"])
times = []
for _ in range(30):
    t = time.perf_counter()
    m.score(x)
    times.append(time.perf_counter() - t)
print(json.dumps({"ns_per_frame": float(np.median(times)) / len(x) * 1e9}))
