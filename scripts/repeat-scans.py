#!/usr/bin/env python3
"""Writes a scans file (lpcal-scans/1) holding every scan of another N times over, each copy
under its own id (ID~k): the same data at N times the points, for the scale benchmark of
docs/benchmarks.md ("Ten times the points"). Usage: repeat-scans.py IN.json N OUT.json"""
import json
import sys

if len(sys.argv) != 4:
    sys.exit(__doc__)
src, n, dst = sys.argv[1], int(sys.argv[2]), sys.argv[3]
with open(src) as f:
    data = json.load(f)
scans = data["scans"]
data["scans"] = [dict(s, id=f"{s['id']}~{k}") for k in range(n) for s in scans]
with open(dst + ".part", "w") as f:
    json.dump(data, f, separators=(",", ":"))
import os
os.replace(dst + ".part", dst)
print(f"{len(scans)} scans x {n} -> {dst}")
