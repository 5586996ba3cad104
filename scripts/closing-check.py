#!/usr/bin/env python3
"""The final stage's closing Gauss-Newton step against the full convergence (solver/closing_step.h).

For each preset and seed (lpcal simulate --preset P --seed S [--profiles N]), calibrate twice
from the simulation's configuration: with the default (the closing step, tolerance 0.1
noise-only std) and as the reference, converged as far as Ceres goes: "final_step_tolerance_std":
0 and "function_tolerance": 1e-13 (the default 1e-9 stops, with Ceres' last candidate
discarded, about where the closing step lands: a few hundredths of a std from the optimum).
Prints per case: the final stage's iterations both ways, the step left before the closing
step and the error it expected after it, the step left at the solution as measured by the
uncertainty's pass (noise-only std, Mahalanobis), whether the final stage was solved again,
and the largest |closing - full| over the free parameters in units of each one's
noise-only std and of its reported std. At the end: the largest of each.
Usage: scripts/closing-check.py [profiles|full] [first-seed last-seed]
  (default full density, seeds 1-3 of detection-only and paper: ~2 min on 2 cores)
"""
import json
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
lpcal = os.path.join(root, os.environ.get("BUILD_DIR", "build"), "tools", "lpcal")
profiles = sys.argv[1] if len(sys.argv) > 1 else "full"
first, last = (int(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) > 3 else (1, 3)
out = os.path.join(root, "out", "closing-check", profiles)


def run(args):
    subprocess.run([lpcal] + args, check=False, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def calibrate(d, config, result):
    if not os.path.exists(os.path.join(d, result)):
        run(["calibrate", "--scans", d + "/scans.json", "--config", os.path.join(d, config),
             "--out", os.path.join(d, result)])
    with open(os.path.join(d, result)) as f:
        return json.load(f)


worst_noise = worst_reported = worst_left = 0.0
redone = 0
for preset in ("detection-only", "paper"):
    for seed in range(first, last + 1):
        d = os.path.join(out, "%s-%d" % (preset, seed))
        if not os.path.exists(d + "/scans.json"):
            args = ["simulate", "--preset", preset, "--seed", str(seed), "--out-dir", d]
            if profiles != "full":
                args += ["--profiles", profiles]
            run(args)
        with open(d + "/config.json") as f:
            config = json.load(f)
        config.setdefault("solver", {})["final_step_tolerance_std"] = 0.0
        config["solver"]["function_tolerance"] = 1e-13
        with open(d + "/config-full.json", "w") as f:
            json.dump(config, f, indent=1)
        a = calibrate(d, "config.json", "closing.json")
        b = calibrate(d, "config-full.json", "full.json")
        fa, fb = a["solver"]["stages"][-1], b["solver"]["stages"][-1]
        ua = a["uncertainty"]
        diff_noise = diff_reported = 0.0
        for name, p in a["parameters"].items():
            if not p.get("optimized") or not p.get("std"):
                continue
            delta = abs(p["value"] - b["parameters"][name]["value"])
            diff_reported = max(diff_reported, delta / p["std"])
            diff_noise = max(diff_noise, delta / ua["std_independent"][name])
        left = a["solver"]["final_step"]["std"]
        worst_noise = max(worst_noise, diff_noise)
        worst_reported = max(worst_reported, diff_reported)
        worst_left = max(worst_left, left if left is not None else float("inf"))
        redone += a["solver"]["final_step"]["redone"]
        print("%-15s seed %2d: converged %s/%s, final iterations %d against %d, step before "
              "%.3g, expected after %.3g, left %.3g (noise-only std), redone %s; "
              "|closing - full| <= %.3g noise-only std, %.3g reported std"
              % (preset, seed, a["status"]["converged"], b["status"]["converged"],
                 fa["iterations"], fb["iterations"], fa["closing_step_std"] or float("nan"),
                 fa["closing_step_expected_after_std"] or float("nan"), left,
                 a["solver"]["final_step"]["redone"], diff_noise, diff_reported))
print("largest: step left %.3g noise-only std; |closing - full| %.3g noise-only std, "
      "%.3g reported std; final stage solved again %d times"
      % (worst_left, worst_noise, worst_reported, redone))
