#!/usr/bin/env python3
"""Reference HMM scoring and Baum-Welch for motif's HMM tests, with hmmlearn.

Reads {"cases": [...]} on stdin. Each case has "kind" ("categorical" or "gaussian"),
"startprob", "transmat", and "emissionprob" (categorical, with "n_features") or "means" and
"covars" (diagonal Gaussian), "sequences" (a list; each a list of symbols or of feature rows)
and "n_iter". Writes {"results": [{"scores": [...], "monitor": [...], "startprob": ...,
"transmat": ..., "emissionprob" | "means", "covars": ...}]}.

scores: model.score(sequence) per sequence with the given parameters. Then fit(all
sequences) for n_iter iterations with implementation="scaling", tol=-inf (never stops
early), init_params="" (start from the given parameters); GaussianHMM uses
covariance_type="diag", covars_prior=0 (no variance prior: motif's floor plays that role).
"""

import json
import sys

import numpy as np
from hmmlearn.hmm import CategoricalHMM, GaussianHMM


def build(case):
    n = len(case["startprob"])
    common = dict(n_components=n, n_iter=case["n_iter"], tol=-np.inf, implementation="scaling",
                  init_params="")
    if case["kind"] == "categorical":
        model = CategoricalHMM(n_features=case["n_features"], params="ste", **common)
        model.emissionprob_ = np.asarray(case["emissionprob"])
        xs = [np.asarray(s, dtype=int).reshape(-1, 1) for s in case["sequences"]]
    else:
        model = GaussianHMM(covariance_type="diag", covars_prior=0.0, params="stmc", **common)
        model.means_ = np.asarray(case["means"])
        model.covars_ = np.asarray(case["covars"])
        xs = [np.asarray(s, dtype=float) for s in case["sequences"]]
    model.startprob_ = np.asarray(case["startprob"])
    model.transmat_ = np.asarray(case["transmat"])
    return model, xs


def main():
    results = []
    for case in json.load(sys.stdin)["cases"]:
        model, xs = build(case)
        scores = [float(model.score(x)) for x in xs]
        model.fit(np.concatenate(xs), [len(x) for x in xs])
        out = {"scores": scores, "monitor": [float(v) for v in model.monitor_.history],
               "startprob": model.startprob_.tolist(), "transmat": model.transmat_.tolist()}
        if case["kind"] == "categorical":
            out["emissionprob"] = model.emissionprob_.tolist()
        else:
            out["means"] = model.means_.tolist()
            out["covars"] = [np.diag(c).tolist() for c in model.covars_]
        results.append(out)
    json.dump({"results": results}, sys.stdout)


if __name__ == "__main__":
    main()
