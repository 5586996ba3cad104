#!/usr/bin/env python3
"""Huber against the gate in the final stage under gross outliers (docs/model.md, "Loss").

For each preset and seed and each share F of gross outliers (lpcal simulate --profiles 40
--outliers F --dropouts 0.02: v moved by up to +-20 px, 2 % of the columns lost), calibrate
from Table A1 twice: with the default Huber final stage and with "final_stage_gated": true.
Prints per case the largest |error|/std over the free parameters of each fit (against the
truth), the largest |Huber - gate| in units of the gated std, Huber's std over the gate's
(range), the share of points beyond Huber's c, and whether both converged. At the end: how
many of all error/std values lie beyond 3, and their RMS, per loss.
Usage: scripts/outlier-check.py [profiles] [first-seed last-seed]
  (default 40 profiles, detection-only seeds 1-2 and paper seeds 1-3: ~5 min on 2 cores;
  with seeds, both presets over first-seed..last-seed: ~25 s per seed)
"""
import json
import math
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
lpcal = os.path.join(root, os.environ.get("BUILD_DIR", "build"), "tools", "lpcal")
profiles = sys.argv[1] if len(sys.argv) > 1 else "40"
out = os.path.join(root, "out", "outlier-check", "p" + profiles)
if len(sys.argv) > 3:
    seeds = range(int(sys.argv[2]), int(sys.argv[3]) + 1)
    cases = [(p, s) for p in ("detection-only", "paper") for s in seeds]
else:
    cases = [("detection-only", s) for s in (1, 2)] + [("paper", s) for s in (1, 2, 3)]
shares = ["0", "0.01", "0.05", "0.1"]


def run(args):
    subprocess.run([lpcal] + args, check=False, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def calibrate(d, config, result):
    if not os.path.exists(d + "/" + result):
        run(["calibrate", "--scans", d + "/scans.json", "--config", d + "/" + config, "--out",
             d + "/" + result, "--quiet"])
    return json.load(open(d + "/" + result))


all_z = {"huber": [], "gate": []}
beyond3 = []
print("%-15s %4s %5s %9s %9s %9s %11s %9s %5s" % ("preset", "seed", "F", "max|z|H", "max|z|G",
                                                 "|H-G|/std", "stdH/G", "beyond c", "conv"))
for preset, seed in cases:
    for f in shares:
        d = "%s/%s-s%d-f%s" % (out, preset, seed, f)
        if not os.path.exists(d + "/scans.json"):
            run(["simulate", "--preset", preset, "--seed", str(seed), "--profiles", profiles,
                 "--outliers", f, "--dropouts", "0.02", "--out-dir", d])
        c = json.load(open(d + "/config.json"))
        c.setdefault("solver", {})["final_stage_gated"] = True
        json.dump(c, open(d + "/config-gated.json", "w"), indent=1)
        h = calibrate(d, "config.json", "result.json")
        g = calibrate(d, "config-gated.json", "result-gated.json")
        truth = json.load(open(d + "/truth.json"))["parameters"]
        zh, zg, diff, ratio = [], [], [], []
        for name, p in h["parameters"].items():
            q = g["parameters"][name]
            if not p["optimized"] or p["std"] is None or q["std"] is None:
                continue
            zh.append((p["value"] - truth[name]["value"]) / p["std"])
            if abs(zh[-1]) > 3:
                beyond3.append("%s seed %d, %s outliers: %s at %.2f std (Huber)" %
                               (preset, seed, f, name, zh[-1]))
            zg.append((q["value"] - truth[name]["value"]) / q["std"])
            diff.append(abs(p["value"] - q["value"]) / q["std"])
            ratio.append(p["std"] / q["std"])
        all_z["huber"] += zh
        all_z["gate"] += zg
        u = h["uncertainty"]
        beyond = 100.0 * u["points_pulled"] / max(1, u["points"] + u["points_pulled"])
        conv = h["status"]["converged"] and g["status"]["converged"]
        print("%-15s %4d %5s %9.2f %9.2f %9.2f %5.2f-%4.2f %8.2f%% %5s" %
              (preset, seed, f, max(map(abs, zh)), max(map(abs, zg)), max(diff), min(ratio),
               max(ratio), beyond, conv), flush=True)
for line in beyond3:
    print(line)
# A right std puts a share 0.0027 of normal errors beyond 3 std: ~1 of 360.
for loss, z in all_z.items():
    print("%s: %d values, %d beyond 3 std, RMS %.2f" %
          (loss, len(z), sum(abs(x) > 3 for x in z), math.sqrt(sum(x * x for x in z) / len(z))))
