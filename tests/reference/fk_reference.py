#!/usr/bin/env python3
"""Reference forward kinematics for BVH files, independent of motif's Rust code.

Parsing: the PyPI `bvh` package (its own tokenizer and tree). Rotations: SciPy's
`Rotation.from_euler` with upper-case (intrinsic) axis sequences in each joint's channel
order. Composition: vectorised numpy over all frames.

Conventions (the same contract motif documents in src/skeleton/kinematics.rs):
- local rotation = the rotation channels applied intrinsically in listed order;
- local translation = OFFSET, with each position channel replacing its component;
- global(j) = global(parent) . T(translation) . R; end site = p(j) + R(j) . end_offset.

Usage: fk_reference.py OUT_DIR FILE...
For file number i it writes OUT_DIR/i.f64 (little-endian float64: positions F*J*3, then
rotations F*J*3*3 row-major, then end sites F*E*3, end sites in joint order) and prints one
JSON line {"file", "frames", "joints", "end_sites", "names"}.
"""

import gzip
import json
import sys

import numpy as np
from bvh import Bvh
from scipy.spatial.transform import Rotation


def load(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return Bvh(f.read())


def joints_of(mocap):
    """Joints in pre-order: name, parent index, offset, channel names, end-site offset."""
    joints = []

    def walk(node, parent):
        index = len(joints)
        offset = np.array([float(v) for v in node["OFFSET"]])
        channels = node["CHANNELS"][1:]
        end = None
        for child in node.children:
            if child.value and child.value[0].lower() == "end":
                end = np.array([float(v) for v in child["OFFSET"]])
        joints.append((node.name, parent, offset, channels, end))
        for child in node.filter("JOINT"):
            walk(child, index)

    walk(next(mocap.root.filter("ROOT")), -1)
    return joints


def forward_kinematics(mocap):
    joints = joints_of(mocap)
    frames = np.array(mocap.frames, dtype=np.float64)
    n_frames = frames.shape[0]
    positions = np.zeros((n_frames, len(joints), 3))
    rotations = np.zeros((n_frames, len(joints), 3, 3))
    ends = []
    column = 0
    for j, (_, parent, offset, channels, end) in enumerate(joints):
        translation = np.tile(offset, (n_frames, 1))
        axes, angle_columns = "", []
        for k, channel in enumerate(channels):
            axis = "xyz".index(channel[0].lower())
            if channel[1:].lower() == "position":
                translation[:, axis] = frames[:, column + k]
            else:
                axes += channel[0].upper()
                angle_columns.append(column + k)
        column += len(channels)
        if axes:
            local = Rotation.from_euler(axes, frames[:, angle_columns], degrees=True).as_matrix()
        else:
            local = np.tile(np.eye(3), (n_frames, 1, 1))
        if parent < 0:
            rotations[:, j] = local
            positions[:, j] = translation
        else:
            rotations[:, j] = rotations[:, parent] @ local
            positions[:, j] = positions[:, parent] + np.einsum(
                "fij,fj->fi", rotations[:, parent], translation
            )
        if end is not None:
            ends.append(positions[:, j] + rotations[:, j] @ end)
    end_sites = np.stack(ends, axis=1) if ends else np.zeros((n_frames, 0, 3))
    return joints, positions, rotations, end_sites


def main():
    out_dir, files = sys.argv[1], sys.argv[2:]
    for i, path in enumerate(files):
        joints, positions, rotations, end_sites = forward_kinematics(load(path))
        flat = np.concatenate([positions.ravel(), rotations.ravel(), end_sites.ravel()])
        flat.astype("<f8").tofile(f"{out_dir}/{i}.f64")
        print(
            json.dumps(
                {
                    "file": path,
                    "frames": positions.shape[0],
                    "joints": positions.shape[1],
                    "end_sites": end_sites.shape[1],
                    "names": [j[0] for j in joints],
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    main()
