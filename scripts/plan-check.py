#!/usr/bin/env python3
"""A plan's predicted std against the spread of calibrations from the same poses
(docs/plan-and-verify.md).

For a preset (paper: detection noise and the paper's robot; detection-only): lpcal simulate
gives the paper plan's poses; lpcal plan predicts every free parameter's std at the true cell
(the configuration with the truth's values); lpcal montecarlo --mode noise calibrates RUNS
re-simulations of the same poses and reports the spread of each parameter. Prints
predicted / spread per parameter (1: the prediction is right; the spread of RUNS runs is itself
uncertain by ~1/sqrt(2 RUNS), 11 % at 40).
Usage: scripts/plan-check.py [preset] [profiles] [runs] [more Monte Carlo reports...]
(default paper 53 40: ~5 min; reports of the same experiment with other seeds, e.g.
lpcal montecarlo ... --seed 41, are merged into the spread)
"""
import math
import json
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
lpcal = os.path.join(root, os.environ.get("BUILD_DIR", "build"), "tools", "lpcal")
preset = sys.argv[1] if len(sys.argv) > 1 else "paper"
profiles = sys.argv[2] if len(sys.argv) > 2 else "53"
runs = sys.argv[3] if len(sys.argv) > 3 else "40"
more = sys.argv[4:]
out = os.path.join(root, "out", "plan-check", "%s-p%s" % (preset, profiles))
os.makedirs(out, exist_ok=True)


def run(args):
    subprocess.run([lpcal] + args, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


run(["simulate", "--preset", preset, "--seed", "1", "--profiles", profiles, "--out-dir", out])
config = json.load(open(out + "/config.json"))
truth = json.load(open(out + "/truth.json"))["parameters"]
for name, p in config["parameters"].items():
    if isinstance(p, dict):
        p["value"] = truth[name]["value"]
json.dump(config, open(out + "/config-truth.json", "w"), indent=1)
run(["plan", "--scans", out + "/scans.json", "--config", out + "/config-truth.json", "--out",
     out + "/plan.json"])
mc_path = out + "/montecarlo.json"
if not os.path.exists(mc_path):
    run(["montecarlo", "--mode", "noise", "--preset", preset, "--profiles", profiles, "--runs",
         runs, "--seed", "1", "--out", mc_path])
plan = json.load(open(out + "/plan.json"))["predicted_std"]
ok = []
for path in [mc_path] + more:
    ok += [r for r in json.load(open(path))["run_list"] if r["converged"]]
spread = {}
for name in plan:
    errors = [r["values"][name] - r["truth"][name] for r in ok if name in r["values"]]
    if len(errors) < 2:
        continue
    mean = sum(errors) / len(errors)
    spread[name] = math.sqrt(sum((e - mean) ** 2 for e in errors) / (len(errors) - 1))
print("%s, %s profiles, %d converged runs: predicted std / Monte Carlo spread"
      % (preset, profiles, len(ok)))
ratios = []
for name, s in plan.items():
    if s is None or name not in spread:
        continue
    ratios.append(s / spread[name])
    print("%-7s predicted %10.4g  spread %10.4g  ratio %.2f" % (name, s, spread[name], ratios[-1]))
print("ratios %.2f .. %.2f" % (min(ratios), max(ratios)))
