#!/usr/bin/env python3
"""Reference band-limited decimation for motif's resampler test.

Reads a JSON request on stdin:
  {"cases": [{"down": 4, "beta": 8.0, "half_width_periods": 32.0, "cutoff": 1.0,
              "signal": [...]}]}
and writes {"results": [[...], ...]} on stdout: each signal brought down by the integer factor
`down` through SciPy's scipy.signal.resample_poly(x, 1, down, window=h), where h is the FIR
motif's band-limited resampler uses, built here from NumPy's Kaiser window and sinc:
  M = 2 * half_width_periods * down + 1 taps, fc = cutoff / (2 * down) cycles per sample,
  h = kaiser(M, beta) * sinc(2 * fc * (n - (M - 1) / 2)), normalised to sum to 1.
Before filtering, the signal is extended at both ends by odd reflection about its end samples
(x[-k] = 2 x[0] - x[k], as scipy.signal.filtfilt pads), by a multiple of `down` samples at
least half the filter long, and the padded outputs are cut off again.
"""

import json
import sys

import numpy as np
from scipy.signal import resample_poly


def main():
    request = json.load(sys.stdin)
    results = []
    for case in request["cases"]:
        x = np.asarray(case["signal"], dtype=np.float64)
        down = int(case["down"])
        half = int(round(case["half_width_periods"] * down))
        taps = 2 * half + 1
        fc = case["cutoff"] / (2.0 * down)
        n = np.arange(taps) - half
        h = np.kaiser(taps, case["beta"]) * np.sinc(2.0 * fc * n)
        h /= h.sum()
        pad = -(-(half + 1) // down) * down
        if len(x) <= pad + 1:
            raise SystemExit(f"signal of {len(x)} samples is too short for a pad of {pad}")
        left = 2.0 * x[0] - x[pad:0:-1]
        right = 2.0 * x[-1] - x[-2 : -pad - 2 : -1]
        y = resample_poly(np.concatenate([left, x, right]), 1, down, window=h)
        count = (len(x) - 1) // down + 1
        first = pad // down
        results.append(list(map(float, y[first : first + count])))
    json.dump({"results": results}, sys.stdout)


if __name__ == "__main__":
    main()
