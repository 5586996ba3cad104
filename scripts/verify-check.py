#!/usr/bin/env python3
"""lpcal verify's false-alarm rate and power over seeds (docs/plan-and-verify.md).

For a preset (paper: detection noise and the paper's robot; detection-only): one calibration
of the paper plan (seed 1, PROFILES profiles a scan), then fresh simulations of the cell with
new noise and new robot errors (seeds 2..), each verified with and without --plate-unmoved:
  same       the same cell (H0: every failure is a false alarm), against the one calibration
  recal      the same cell, each run against its own calibration (new noise and robot errors
             for the calibration too): the false-alarm rate over calibrations (H0 for one
             calibration holds its realized error fixed across the runs above)
  plate      the plate moved by (10, -5, 2) mm and (1, 0, 3) deg (H0 without --plate-unmoved)
  X_SZ+1mm   the hand-eye moved 1 mm along the sensor's x
  RX_SZ+0.1  the hand-eye turned 0.1 deg about x; RY_SZ+0.1 about y
Prints, per case, how many of the runs failed (exit 1), T / E[T], and for the H0 cases the
share of the tests' p-values below 0.1 (0.1 expected) and their mean (0.5).
Usage: scripts/verify-check.py [preset] [profiles] [H0 runs] [power runs] [cases]
(default paper 53 20 5, every case; cases e.g. recal,same. A run is one simulation and two
verifies, ~7 s each at 53 profiles; recal adds a simulation and a calibration)
"""
import json
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
lpcal = os.path.join(root, os.environ.get("BUILD_DIR", "build"), "tools", "lpcal")
preset = sys.argv[1] if len(sys.argv) > 1 else "paper"
profiles = sys.argv[2] if len(sys.argv) > 2 else "53"
h0_runs = int(sys.argv[3]) if len(sys.argv) > 3 else 20
power_runs = int(sys.argv[4]) if len(sys.argv) > 4 else 5
only = sys.argv[5].split(",") if len(sys.argv) > 5 else None
out = os.path.join(root, "out", "verify-check", "%s-p%s" % (preset, profiles))
os.makedirs(out, exist_ok=True)


def run(args, check=True):
    r = subprocess.run([lpcal] + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if check and r.returncode != 0:
        sys.exit("lpcal %s: exit %d" % (" ".join(args), r.returncode))
    return r.returncode


def simulate(seed, d, extra=()):
    run(["simulate", "--preset", preset, "--seed", str(seed), "--profiles", profiles,
         "--out-dir", d] + list(extra))


simulate(1, out + "/cal")
truth = json.load(open(out + "/cal/truth.json"))["parameters"]
run(["calibrate", "--scans", out + "/cal/scans.json", "--config", out + "/cal/config.json",
     "--out", out + "/cal.json", "--quiet"])
he = [truth[k]["value"] for k in ["X_SZ", "Y_SZ", "Z_SZ", "RX_SZ", "RY_SZ", "RZ_SZ"]]
plate = [truth[k]["value"] for k in ["X_BR", "Y_BR", "Z_BR", "RX_BR", "RY_BR", "RZ_BR"]]


def moved(v, k, d):
    w = list(v)
    w[k] += d
    return ",".join("%.6f" % x for x in w)


moved_plate = ",".join("%.6f" % (x + d) for x, d in zip(plate, [10, -5, 2, 1, 0, 3]))
cases = [("same", [], h0_runs), ("recal", [], h0_runs),
         ("plate", ["--plate-pose", moved_plate], h0_runs),
         ("X_SZ+1mm", ["--hand-eye", moved(he, 0, 1.0)], power_runs),
         ("RX_SZ+0.1", ["--hand-eye", moved(he, 3, 0.1)], power_runs),
         ("RY_SZ+0.1", ["--hand-eye", moved(he, 4, 0.1)], power_runs)]
print("preset %s, %s profiles a scan, false-alarm rate 0.01 (lpcal verify's default)" %
      (preset, profiles))
print("%-10s %5s %7s %8s   %-13s %s" % ("case", "runs", "failed", "unmoved", "T/E[T]",
                                        "p < 0.1 (mean p): residuals, parameters, plate"))
seed = 100
for name, extra, n in cases:
    if only and name not in only:
        continue
    fails = [0, 0]
    ratios = []
    p = {"residuals": [], "parameters": [], "plate": []}
    for r in range(n):
        seed += 1
        d = "%s/%s-%d" % (out, name, r)
        simulate(seed, d, extra)
        cal = out + "/cal.json"
        if name == "recal":
            simulate(seed + 10000, d + "/cal")
            cal = d + "/cal.json"
            run(["calibrate", "--scans", d + "/cal/scans.json", "--config",
                 d + "/cal/config.json", "--out", cal, "--quiet"])
        for k, flag in enumerate([[], ["--plate-unmoved"]]):
            v = d + ("/verify-unmoved.json" if flag else "/verify.json")
            rc = run(["verify", "--scans", d + "/scans.json", "--calibration", cal, "--out", v] +
                     flag, check=False)
            if rc not in (0, 1):
                sys.exit("verify of %s: exit %d" % (d, rc))
            fails[k] += rc
            j = json.load(open(v))
            c = j["consistency"]
            if not flag:
                ratios.append(c["statistic_mm2"] / c["expected_mm2"])
                p["residuals"].append(c["p_value"])
                p["parameters"].append(j["parameters"]["all"]["p_value"])
            else:
                p["plate"].append(j["plate"]["p_value"])
    shares = []
    for key in ["residuals", "parameters", "plate"]:
        x = p[key]
        shares.append("%d/%d (%.2f)" % (sum(1 for q in x if q < 0.1), len(x), sum(x) / len(x)))
    print("%-10s %5d %7d %8d   %.3f-%.3f   %s" % (name, n, fails[0], fails[1], min(ratios),
                                                max(ratios), ", ".join(shares)), flush=True)
