#!/usr/bin/env python3
"""Seed corpus of fuzz_export: fragments of the bundled real exports.

For each of COUNT centres (vertices of the Duplex and the FZK-Haus, drawn
with a fixed seed) the faces with a vertex within a cube of side
SIDE around it, at most 120, written in fuzz_export's byte format: a flags
byte, then per face a byte n - 3 and n x 3 little-endian doubles. The
Duplex crash's reduction (tests/data/duplex-crash/minimal.obj) is a seed of
its own. Usage: make_export_seeds.py OUT_DIR [COUNT]
"""
import os
import random
import struct
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
MODELS = ["data/duplex/duplex-a.obj", "data/fzk-haus/fzk-haus.obj"]


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                idx = [int(x.split("/")[0]) for x in t[1:]]
                faces.append([verts[i - 1] if i > 0 else verts[i] for i in idx])
    return faces


def encode(flags, faces):
    out = bytearray([flags])
    for f in faces:
        f = f[:8]
        out.append(len(f) - 3)
        for v in f:
            out += struct.pack("<3d", *v)
    return bytes(out)


def main():
    out_dir = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 48
    os.makedirs(out_dir, exist_ok=True)
    rng = random.Random(17)
    models = [read_obj(os.path.join(ROOT, m)) for m in MODELS]
    for k in range(count):
        faces = models[k % len(models)]
        side = rng.choice([0.5, 1.0, 2.0])
        c = rng.choice(rng.choice(faces))
        near = [f for f in faces if len(f) >= 3 and
                any(all(abs(v[a] - c[a]) <= side / 2 for a in range(3)) for v in f)]
        rng.shuffle(near)
        flags = rng.randrange(16)
        with open(os.path.join(out_dir, "export-%02d" % k), "wb") as f:
            f.write(encode(flags, near[:120]))
    crash = read_obj(os.path.join(ROOT, "tests/data/duplex-crash/minimal.obj"))
    for flags in (0, 1, 4, 5):
        with open(os.path.join(out_dir, "duplex-crash-%d" % flags), "wb") as f:
            f.write(encode(flags, crash))


if __name__ == "__main__":
    main()
