"""Forward kinematics of Acclaim ASF/AMC, written from the format's documentation (the Acclaim
ASF 1.10 definition and CMU's notes on it), independently of motif's reader.

Usage: acclaim_fk.py OUT_DIR ASF AMC [ASF AMC ...]

For each pair, prints one JSON line {"file", "frames", "bones"} and writes OUT_DIR/<i>.f64:
per frame, per bone in :bonedata order, the global rotation (9 values, row-major) then the
position of the bone's end (3 values, centimetres: file units * 2.54 / length unit); then per
frame the root's position (3 values).

Conventions, from the documentation: angles about fixed axes, applied in the listed order
(scipy's lower-case, extrinsic orders); a bone's global rotation is
parent_global * C * M * C^-1 with C from `axis` and M from the AMC values in `dof` order; a bone
ends `length * direction` (in the bone's global rotation) past its parent's end; the root's
AMC translation is its position; `axis` and `orientation` angles are written x, y, z whatever
their order token says.
"""

import gzip
import json
import sys

import numpy as np
from scipy.spatial.transform import Rotation


def text(path):
    raw = open(path, "rb").read()
    if raw[:2] == b"\x1f\x8b":
        raw = gzip.decompress(raw)
    return raw.decode("latin-1")


def tokens(line):
    line = line.split("#", 1)[0]
    for ch in ",()":
        line = line.replace(ch, " ")
    return line.split()


def parse_asf(path):
    unit, radians = 1.0, False
    root = {"order": [], "axis": "xyz", "orientation": [0.0, 0.0, 0.0]}
    bones, children, section, bone = {}, {}, None, None
    order = []
    for line in text(path).splitlines():
        words = tokens(line)
        if not words:
            continue
        if words[0].startswith(":"):
            section = words[0][1:].lower()
            continue
        key = words[0].lower()
        if section == "units":
            if key == "length":
                unit = float(words[1])
            elif key == "angle":
                radians = words[1].lower().startswith("rad")
        elif section == "root":
            if key == "order":
                root["order"] = [w.lower() for w in words[1:]]
            elif key == "axis":
                root["axis"] = words[1].lower()
            elif key == "orientation":
                root["orientation"] = [float(w) for w in words[1:4]]
        elif section == "bonedata":
            if key == "begin":
                bone = {"axis": [0.0, 0.0, 0.0], "axis_order": "xyz", "dof": []}
            elif key == "end":
                bones[bone["name"]] = bone
                order.append(bone["name"])
            elif key == "name":
                bone["name"] = words[1]
            elif key == "direction":
                d = np.array([float(w) for w in words[1:4]])
                bone["direction"] = d / np.linalg.norm(d)
            elif key == "length":
                bone["length"] = float(words[1])
            elif key == "axis":
                bone["axis"] = [float(w) for w in words[1:4]]
                bone["axis_order"] = words[4].lower()
            elif key == "dof":
                bone["dof"] = [w.lower() for w in words[1:]]
        elif section == "hierarchy" and key not in ("begin", "end"):
            children.setdefault(words[0], []).extend(words[1:])
    return unit, radians, root, bones, order, children


def euler(order, angles, radians):
    """Rotation for angles about fixed axes applied in `order` (e.g. 'xyz': x first); the
    angles are listed in the same order."""
    return Rotation.from_euler(order, angles, degrees=not radians).as_matrix()


def frame_of(order, xyz, radians):
    """An `axis` or `orientation` rotation: angles written x, y, z, applied in `order`."""
    return euler(order, [xyz["xyz".index(a)] for a in order], radians)


def parse_amc(path):
    frames, current, radians = [], None, None
    for line in text(path).splitlines():
        words = tokens(line)
        if not words:
            continue
        if words[0].startswith(":"):
            if words[0].upper() == ":DEGREES":
                radians = False
            elif words[0].upper() == ":RADIANS":
                radians = True
            continue
        if len(words) == 1 and words[0].isdigit():
            current = {}
            frames.append(current)
            continue
        current[words[0].lower()] = [float(w) for w in words[1:]]
    return frames, radians


def solve(asf_path, amc_path):
    unit, asf_radians, root, bones, order, children = parse_asf(asf_path)
    frames, amc_radians = parse_amc(amc_path)
    radians = asf_radians if amc_radians is None else amc_radians
    cm = 2.54 / unit
    root_c = frame_of(root["axis"], root["orientation"], asf_radians)
    rows, roots = [], []
    for frame in frames:
        values = frame["root"]
        t = {w[1]: v for w, v in zip(root["order"], values) if w[0] == "t"}
        r = [(w[1], v) for w, v in zip(root["order"], values) if w[0] == "r"]
        position = np.array([t.get(a, 0.0) for a in "xyz"]) * cm
        m = euler("".join(a for a, _ in r), [v for _, v in r], radians) if r else np.eye(3)
        globals_ = {"root": (root_c @ m @ root_c.T, position)}
        stack = ["root"]
        while stack:
            parent = stack.pop()
            g, end = globals_[parent]
            for child in children.get(parent, []):
                bone = bones[child]
                c = frame_of(bone["axis_order"], bone["axis"], asf_radians)
                dof = bone["dof"]
                m = euler("".join(d[1] for d in dof), frame[child.lower()], radians) if dof else np.eye(3)
                gc = g @ c @ m @ c.T
                globals_[child] = (gc, end + gc @ bone["direction"] * bone["length"] * cm)
                stack.append(child)
        for name in order:
            g, end = globals_[name]
            rows.append(np.concatenate([g.reshape(-1), end]))
        roots.append(position)
    return order, len(frames), np.concatenate(rows + roots)


def main():
    out = sys.argv[1]
    pairs = sys.argv[2:]
    for i in range(0, len(pairs), 2):
        order, frames, values = solve(pairs[i], pairs[i + 1])
        values.astype("<f8").tofile(f"{out}/{i // 2}.f64")
        print(json.dumps({"file": pairs[i + 1], "frames": frames, "bones": order}))


if __name__ == "__main__":
    main()
