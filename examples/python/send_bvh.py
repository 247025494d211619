#!/usr/bin/env python3
"""Send a BVH file to motif as a capture system on a rig of its own would: the file's hierarchy
as /motif/skeleton first (and again once a second, since UDP may lose it), then each frame as
/motif/frame at the file's rate. The engine needs no copy of the file and no joint map.

    pip install python-osc
    python examples/python/send_bvh.py walk.bvh --performer alice --port 9100 [--speed 4]

Plain or gzipped BVH. Prints the number of frames sent. See docs/PROTOCOL.md, /motif/skeleton.
"""
import argparse
import gzip
import time

from pythonosc.udp_client import SimpleUDPClient


def read(path):
    """The hierarchy's text, the frame time, and the frames (lists of floats)."""
    opener = gzip.open if open(path, "rb").read(2) == b"\x1f\x8b" else open
    with opener(path, "rt") as f:
        text = f.read()
    at = text.index("MOTION")
    hierarchy, motion = text[:at], text[at:].splitlines()
    frame_time = next(float(l.split(":")[1]) for l in motion if l.startswith("Frame Time"))
    start = next(i for i, l in enumerate(motion) if l.startswith("Frame Time")) + 1
    frames = [[float(v) for v in l.split()] for l in motion[start:] if l.strip()]
    return hierarchy, frame_time, frames


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("file")
    parser.add_argument("--performer", default="python")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=9100)
    parser.add_argument("--speed", type=float, default=1.0, help="times faster than real time")
    args = parser.parse_args()
    hierarchy, frame_time, frames = read(args.file)
    client = SimpleUDPClient(args.host, args.port)
    every = max(1, round(1.0 / frame_time))
    started = time.monotonic()
    for n, frame in enumerate(frames):
        if n % every == 0:
            client.send_message("/motif/skeleton", [args.performer, hierarchy])
        client.send_message("/motif/frame", [args.performer, n] + frame)
        due = started + (n + 1) * frame_time / args.speed
        time.sleep(max(0.0, due - time.monotonic()))
    print(len(frames))


if __name__ == "__main__":
    main()
