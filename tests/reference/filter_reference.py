#!/usr/bin/env python3
"""Reference low-pass filtering for motif's filter tests.

Reads a JSON request on stdin:
  {"cases": [{"fs": 120.0, "filter": "butter", "order": 4, "cutoff": 6.0, "signal": [...]},
             {"fs": 30.0, "filter": "oneeuro", "min_cutoff": 1.0, "beta": 0.007,
              "d_cutoff": 1.0, "signal": [...]}]}
and writes {"results": [{"causal": [...], "zero_phase": [...]}, ...]} on stdout.

Butterworth: scipy.signal.butter(order, cutoff, fs=fs, output="sos"); causal is
sosfilt(sos, x, zi=sosfilt_zi(sos) * x[0]) (started in the steady state of the first
sample); zero phase is sosfiltfilt(sos, x) with SciPy's defaults.
One Euro: the PyPI OneEuroFilter package, called once per sample without timestamps; its
zero phase is the same filter run forward, then (fresh) backward over the result.
"""

import json
import sys

import numpy as np
from OneEuroFilter import OneEuroFilter
from scipy.signal import butter, sosfilt, sosfilt_zi, sosfiltfilt


def one_euro(case, x):
    f = OneEuroFilter(case["fs"], case["min_cutoff"], case["beta"], case["d_cutoff"])
    return [float(f(float(v))) for v in x]


def main():
    request = json.load(sys.stdin)
    results = []
    for case in request["cases"]:
        x = np.asarray(case["signal"], dtype=np.float64)
        if case["filter"] == "butter":
            sos = butter(case["order"], case["cutoff"], fs=case["fs"], output="sos")
            causal, _ = sosfilt(sos, x, zi=sosfilt_zi(sos) * x[0])
            zero_phase = sosfiltfilt(sos, x)
        else:
            causal = one_euro(case, x)
            zero_phase = one_euro(case, one_euro(case, x)[::-1])[::-1]
        results.append({"causal": list(map(float, causal)), "zero_phase": list(map(float, zero_phase))})
    json.dump({"results": results}, sys.stdout)


if __name__ == "__main__":
    main()
