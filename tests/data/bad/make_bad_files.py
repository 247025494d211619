#!/usr/bin/env python3
"""Writes the malformed BVH files in this folder. Run from anywhere: python3 make_bad_files.py.

Each file breaks one rule; tests/bvh_malformed.rs says which error and line each must give.
"""

import gzip
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))

GOOD_HEADER = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Leg
\t{
\t\tOFFSET 0 -10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -10 0
\t\t}
\t}
}
"""
ROW_A = "1 90 3 0.5 -0.5 10 20 30 40"
ROW_B = "2 91 4 0.6 -0.4 11 21 31 41"


def good(frames="Frames: 2", frame_time="Frame Time: 0.0333333", rows=(ROW_A, ROW_B)):
    return GOOD_HEADER + f"MOTION\n{frames}\n{frame_time}\n" + "\n".join(rows) + "\n"


def write(name, text):
    data = text if isinstance(text, bytes) else text.encode()
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def main():
    write("empty.bvh", "")
    write("binary_garbage.bvh", bytes(random.Random(7).randrange(256) for _ in range(512)))
    write("utf16.bvh", good().encode("utf-16"))
    write("truncated_header.bvh", GOOD_HEADER[: GOOD_HEADER.index("-10 0\n\t\tCHANNELS")])
    write("missing_motion.bvh", GOOD_HEADER)
    write("missing_brace.bvh", GOOD_HEADER.replace("ROOT Hips\n{\n", "ROOT Hips\n"))
    write("unclosed_joint.bvh", GOOD_HEADER.replace("\t}\n}\n", "\t}\n") + good()[len(GOOD_HEADER):])
    write("missing_offset.bvh", good().replace("\t\tOFFSET 0 -10 0\n\t\tCHANNELS", "\t\tCHANNELS"))
    write("unknown_channel.bvh", good().replace("Zrotation Xrotation Yrotation\n\t\tEnd", "Zrotation Wrotation Yrotation\n\t\tEnd"))
    write("channel_count_seven.bvh", good().replace("CHANNELS 3", "CHANNELS 7"))
    write("channel_names_short.bvh", good().replace("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 4 Zrotation Xrotation Yrotation"))
    write("duplicate_channel.bvh", good().replace("Zrotation Xrotation Yrotation\n\t\tEnd", "Zrotation Xrotation Zrotation\n\t\tEnd"))
    write("two_end_sites.bvh", good().replace("\t\t}\n\t}\n", "\t\t}\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 0 0\n\t\t}\n\t}\n"))
    write("nan_offset.bvh", good().replace("OFFSET 0 -10 0\n\t\tCHANNELS", "OFFSET 0 nan 0\n\t\tCHANNELS"))
    write("inf_value.bvh", good(rows=(ROW_A, ROW_B.replace("31", "1e999"))))
    write("nan_value.bvh", good(rows=(ROW_A.replace("20", "NaN"), ROW_B)))
    write("garbage_number.bvh", good(rows=(ROW_A, ROW_B.replace("0.6", "0.6.1"))))
    write("truncated_row.bvh", good(rows=(ROW_A, ROW_B.rsplit(" ", 3)[0])))
    write("short_row.bvh", good(frames="Frames: 3", rows=(ROW_A, ROW_A.rsplit(" ", 1)[0], ROW_B)))
    write("long_row.bvh", good(rows=(ROW_A + " 50", ROW_B)))
    write("missing_frames_line.bvh", good(frames=""))
    write("negative_frames.bvh", good(frames="Frames: -2"))
    write("huge_frame_count.bvh", good(frames="Frames: 99999999"))
    write("zero_frame_time.bvh", good(frame_time="Frame Time: 0"))
    write("negative_frame_time.bvh", good(frame_time="Frame Time: -0.0333"))
    write("missing_frame_time.bvh", good(frame_time=""))
    # Numbers, but no capture system's: they used to abort (1e-9, 1e6) or take 12 s and 1 GB (100).
    write("frame_time_1e-9.bvh", good(frame_time="Frame Time: 1e-9"))
    write("frame_time_1e6.bvh", good(frame_time="Frame Time: 1e6"))
    write("frame_time_100.bvh", good(frame_time="Frame Time: 100"))
    # 10,000 joints each nested in the last, closed properly: only the depth limit is wrong.
    depth = 10_000
    deep = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n"
    deep += "JOINT j\n{\nOFFSET 0 0 0\n" * depth + "}\n" * depth
    deep += "}\nMOTION\nFrames: 0\nFrame Time: 0.01\n"
    with open(os.path.join(HERE, "deep_nesting.bvh.gz"), "wb") as raw:
        with gzip.GzipFile(fileobj=raw, mode="wb", mtime=0) as f:
            f.write(deep.encode())


if __name__ == "__main__":
    main()
