#!/usr/bin/env python3
"""How much content above 10 Hz the shared captures hold (an experiment, not shipped).

For docs/RESULTS.md, "Capture jitter": a scale for the jitter that `model.jitter` in
config/train/default.toml makes the default model shrug off. Each clip's rotation channels are
unwrapped, brought to 30 fps with SciPy's `resample_poly` (when captured at another rate), and
everything below 10 Hz is removed by FFT; the script prints, per clip, the median and 90th
percentile over rotation channels of the RMS that is left (degrees, 10 frames cut at each end).
White jitter of standard deviation s at 30 fps leaves s / sqrt(3) there.

Run from the repository root after tests/reference/setup.sh, with ../shared beside it:
    .venv-reference/bin/python docs/experiments/high_band_rms.py
"""
import glob
import gzip
import os

import numpy as np
from scipy.signal import resample_poly

DATA = os.path.join(os.path.dirname(__file__), "../../../shared/data")
SETS = [
    "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data/*walk_normal*.bvh.gz",
    "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data/*run_active*.bvh.gz",
    "cmu-mocap-iclone-cc-skeleton/All_BVH/subjects/007/*.bvh.gz",
    "xia2015-style-cmu-skeleton/data/xia_test/*.bvh.gz",
]


def read(path):
    """(fps, frames × channels, channel names) of a BVH file."""
    with gzip.open(path, "rt") as f:
        lines = f.read().split("\n")
    motion = next(k for k, l in enumerate(lines) if l.strip().startswith("MOTION"))
    fps = 1.0 / float(lines[motion + 2].split(":")[1])
    rows = [list(map(float, l.split())) for l in lines[motion + 3 :] if l.strip()]
    channels = []
    for l in lines[:motion]:
        words = l.split()
        if words and words[0] == "CHANNELS":
            channels += words[2:]
    return fps, np.array(rows), channels


def high_band_rms(path):
    """(fps, median, 90th percentile) over rotation channels of the RMS above 10 Hz at 30 fps."""
    fps, x, channels = read(path)
    x = x[:, [k for k, c in enumerate(channels) if "rotation" in c]]
    x = np.degrees(np.unwrap(np.radians(x), axis=0))
    if round(fps) != 30:
        x = resample_poly(x, 30, round(fps), axis=0)
    if len(x) < 40:
        return round(fps), float("nan"), float("nan")
    spectrum = np.fft.rfft(x - x.mean(0), axis=0)
    spectrum[np.fft.rfftfreq(len(x), 1 / 30) < 10] = 0
    rest = np.fft.irfft(spectrum, n=len(x), axis=0)[10:-10]
    rms = np.sqrt((rest**2).mean(0))
    return round(fps), float(np.median(rms)), float(np.percentile(rms, 90))


def main():
    for pattern in SETS:
        for path in sorted(glob.glob(os.path.join(DATA, pattern)))[:6]:
            fps, median, p90 = high_band_rms(path)
            print(f"{os.path.basename(path):40s} {fps:4d} fps  median {median:.4f}  p90 {p90:.4f}")


if __name__ == "__main__":
    main()
