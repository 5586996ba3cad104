#!/usr/bin/env python3
"""A proposed scan plan against the paper's, confirmed by simulating both
(docs/plan-and-verify.md).

lpcal plan --propose 15 for the paper's cell (the configuration with the true values: the
nominal cell a plan is made for), and lpcal plan of the paper's own plan; then RUNS
simulations of each plan (lpcal simulate --preset PRESET --plan, new noise and robot errors
per seed) calibrated from Table A1's start. Prints, per criterion parameter, each plan's
predicted std and the spread of its calibrations, and the two ratios proposed / paper (the
spread of RUNS runs is itself uncertain by ~1/sqrt(2 RUNS): 16 % at 20).
ROBOT_MODEL "arm" predicts and proposes both plans with the arm model of the robot's error
(uncertainty.robot_model "arm", the rigid terms 0; solver/covariance.h) — with the preset
arm, whose every seed is a new cell (joint offsets, links, twists), the spread is that of the
true geometry over cells, what that model's std is of.
SCANS: the plans' scans (the paper's first SCANS against --propose SCANS).
Usage: scripts/propose-check.py [preset] [runs] [profiles] [robot_model] [scans]
  (default paper 20 53 rigid_per_scan 15: 11 min measured, with other work running)
"""
import json
import math
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
lpcal = os.path.join(root, os.environ.get("BUILD_DIR", "build"), "tools", "lpcal")
preset = sys.argv[1] if len(sys.argv) > 1 else "paper"
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 20
profiles = sys.argv[3] if len(sys.argv) > 3 else "53"
robot_model = sys.argv[4] if len(sys.argv) > 4 else "rigid_per_scan"
scans = sys.argv[5] if len(sys.argv) > 5 else "15"
out = os.path.join(root, "out", "propose-check",
                   "%s-p%s-%s-s%s" % (preset, profiles, robot_model, scans))
os.makedirs(out, exist_ok=True)


def run(args, stdout=subprocess.DEVNULL):
    r = subprocess.run([lpcal] + args, stdout=stdout, stderr=subprocess.DEVNULL, text=True)
    if r.returncode not in (0, 1):
        sys.exit("lpcal %s: exit %d" % (" ".join(args), r.returncode))
    return r


run(["simulate", "--preset", preset, "--seed", "1", "--profiles", profiles, "--out-dir",
     out + "/paper"])
config = json.load(open(out + "/paper/config.json"))
truth = json.load(open(out + "/paper/truth.json"))["parameters"]
for name, p in config["parameters"].items():
    if isinstance(p, dict) and name in truth:
        p["value"] = truth[name]["value"]
if robot_model == "arm":
    config.setdefault("uncertainty", {}).update(
        {"robot_model": "arm", "u_robot_mm": 0.0, "u_robot_deg": 0.0, "u_jitter_mm": 0.0})
json.dump(config, open(out + "/nominal.json", "w"), indent=1)
paper_scans = json.load(open(out + "/paper/scans.json"))
paper_scans["scans"] = paper_scans["scans"][:int(scans)]
json.dump(paper_scans, open(out + "/paper/scans-first.json", "w"))
run(["plan", "--scans", out + "/paper/scans-first.json", "--config", out + "/nominal.json",
     "--out", out + "/paper-plan.json"])
run(["plan", "--config", out + "/nominal.json", "--propose", scans, "--profiles", profiles,
     "--out", out + "/proposed-plan.json"])
criterion = ["f", "L", "alpha", "X_SZ", "Y_SZ", "Z_SZ", "RX_SZ", "RY_SZ", "RZ_SZ"]
spread, predicted = {}, {}
for plan in ["paper", "proposed"]:
    predicted[plan] = json.load(open("%s/%s-plan.json" % (out, plan)))["predicted_std"]
    values = {k: [] for k in criterion}
    for seed in range(1, runs + 1):
        d = "%s/%s-%d" % (out, plan, seed)
        run(["simulate", "--preset", preset, "--plan", "%s/%s-plan.json" % (out, plan), "--seed",
             str(100 + seed), "--out-dir", d])
        run(["calibrate", "--scans", d + "/scans.json", "--config", d + "/config.json", "--out",
             d + "/result.json", "--quiet"])
        r = json.load(open(d + "/result.json"))
        if not r["status"]["converged"]:
            print("%s seed %d: not converged" % (plan, seed))
            continue
        for k in criterion:
            values[k].append(r["parameters"][k]["value"] - truth[k]["value"])
    spread[plan] = {}
    for k in criterion:
        v = values[k]
        m = sum(v) / len(v)
        spread[plan][k] = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
print("preset %s, %s scans of %s profiles, %d calibrations of each plan, robot model %s" % (
    preset, scans, profiles, runs, robot_model))
print("%-6s %12s %12s %12s %12s %10s %10s" % ("param", "paper pred", "paper spread",
                                             "prop. pred", "prop. spread", "pred ratio",
                                             "spread ratio"))
lp = ls = 0.0
for k in criterion:
    pr = predicted["proposed"][k] / predicted["paper"][k]
    sr = spread["proposed"][k] / spread["paper"][k]
    lp += math.log(pr)
    ls += math.log(sr)
    print("%-6s %12.4g %12.4g %12.4g %12.4g %10.3f %10.3f" % (
        k, predicted["paper"][k], spread["paper"][k], predicted["proposed"][k],
        spread["proposed"][k], pr, sr))
print("geometric mean ratio: predicted %.3f, simulated %.3f" % (
    math.exp(lp / len(criterion)), math.exp(ls / len(criterion))))
