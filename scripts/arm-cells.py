#!/usr/bin/env python3
"""The robot estimate of the std against a 6-axis arm (docs/uncertainty.md, "A 6-axis arm").

For each simulated cell k = 1..N (lpcal simulate --preset arm --seed k --cell-seed k: the
arm's joint offsets, link lengths and twists drawn once per cell, joint noise per pose,
model/arm.h), calibrate with the default configuration and compare each free parameter's
error with its reported std, against two references:
  truth     the true geometry (truth.json);
  apparent  the cell as the robot sees it: the same cell calibrated from noise-free
            detections without joint noise (--sigma-v 0, --arm-errors ...,0), i.e. what the
            arm's kinematic bias alone makes of the hand-eye, the plate and the intrinsics.
Prints per parameter the RMS of error/std over the cells (1 when the std is right): with the
result's std (the robot estimate at the default stated accuracy, u_robot 0.1 mm, 0.01 deg,
jitter 0.02 mm) against both references, with the independent estimate's std (no robot
term) against the apparent cell, and with the std of a calibration that states the arm's
repeatability instead (u_robot_mm = u_robot_deg = 0, u_jitter_mm = 0.01: the joint noise's
RMS motion of the sensor's origin per axis, 0.008-0.012 mm on the paper's plan) against the
apparent cell; and with the std of a calibration that states the arm itself
(uncertainty.robot_model "arm": the generic arm's DH table and the simulated errors' std,
the rigid terms 0; solver/covariance.h) against the true geometry, with the default Huber
final stage and with the gated one (solver.final_stage_gated). A cell's files already in
out/arm-cells are reused.
Usage: scripts/arm-cells.py [cells] [profiles]   (default 20 cells, 53 profiles: ~6 min on 2 cores)
"""
import json
import math
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
lpcal = os.path.join(root, os.environ.get("BUILD_DIR", "build"), "tools", "lpcal")
cells = int(sys.argv[1]) if len(sys.argv) > 1 else 20
profiles = sys.argv[2] if len(sys.argv) > 2 else "53"
out = os.path.join(root, "out", "arm-cells")


def run(args):
    subprocess.run([lpcal] + args, check=False, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def calibrate(d, config="config.json", result="result.json"):
    if os.path.exists(d + "/" + result):
        return json.load(open(d + "/" + result))
    run(["calibrate", "--scans", d + "/scans.json", "--config", d + "/" + config, "--out",
         d + "/" + result, "--quiet"])
    return json.load(open(d + "/" + result))


def arm_config(d):
    c = json.load(open(d + "/config.json"))
    c.setdefault("uncertainty", {}).update(
        {"robot_model": "arm", "u_robot_mm": 0.0, "u_robot_deg": 0.0, "u_jitter_mm": 0.0})
    json.dump(c, open(d + "/config-arm.json", "w"), indent=1)
    c.setdefault("solver", {})["final_stage_gated"] = True
    json.dump(c, open(d + "/config-arm-gated.json", "w"), indent=1)


def repeatability_config(d):
    c = json.load(open(d + "/config.json"))
    c.setdefault("uncertainty", {}).update(
        {"u_robot_mm": 0.0, "u_robot_deg": 0.0, "u_jitter_mm": 0.01})
    json.dump(c, open(d + "/config-repeatability.json", "w"), indent=1)


ratios = {"truth": {}, "apparent": {}, "apparent, independent std": {},
          "apparent, repeatability stated": {}, "truth, arm stated": {},
          "truth, arm stated, gated": {}}
converged = 0
for k in range(1, cells + 1):
    d = "%s/p%s/cell%d" % (out, profiles, k)
    a = d + "-apparent"
    common = ["simulate", "--preset", "arm", "--seed", str(k), "--cell-seed", str(k),
              "--profiles", profiles]
    if not os.path.exists(d + "/result.json"):
        run(common + ["--out-dir", d])
    if not os.path.exists(a + "/result.json"):
        run(common + ["--out-dir", a, "--sigma-v", "0", "--arm-errors", "0.01,0.1,0.01,0"])
    r = calibrate(d)
    ap = calibrate(a)
    repeatability_config(d)
    rep = calibrate(d, "config-repeatability.json", "result-repeatability.json")
    arm_config(d)
    arm = calibrate(d, "config-arm.json", "result-arm.json")
    arm_gated = calibrate(d, "config-arm-gated.json", "result-arm-gated.json")
    truth = json.load(open(d + "/truth.json"))["parameters"]
    converged += r["status"]["converged"]
    for name, p in r["parameters"].items():
        if not p["optimized"] or p["std"] is None:
            continue
        for ref, values in (("truth", truth), ("apparent", ap["parameters"])):
            z = (p["value"] - values[name]["value"]) / p["std"]
            ratios[ref].setdefault(name, []).append(z)
        s_ind = r["uncertainty"]["std_independent"][name]
        z = (p["value"] - ap["parameters"][name]["value"]) / s_ind
        ratios["apparent, independent std"].setdefault(name, []).append(z)
        z = (p["value"] - ap["parameters"][name]["value"]) / rep["parameters"][name]["std"]
        ratios["apparent, repeatability stated"].setdefault(name, []).append(z)
        pa = arm["parameters"][name]
        z = (pa["value"] - truth[name]["value"]) / pa["std"]
        ratios["truth, arm stated"].setdefault(name, []).append(z)
        pg = arm_gated["parameters"][name]
        z = (pg["value"] - truth[name]["value"]) / pg["std"]
        ratios["truth, arm stated, gated"].setdefault(name, []).append(z)
    print("cell %d: converged %s, DEV %.4f mm (apparent fit %.4f mm)" %
          (k, r["status"]["converged"], r["dev_mm"], ap["dev_mm"]), flush=True)

print("\n%d cells, %d converged; RMS of error/std (1: the std is right)" % (cells, converged))
print("%-7s %9s %9s %13s %14s %10s %12s" % ("param", "truth", "apparent", "apparent/ind",
                                            "apparent/rep", "truth/arm", "truth/arm,g"))
for name in ratios["truth"]:
    rms = [math.sqrt(sum(z * z for z in ratios[ref][name]) / len(ratios[ref][name]))
           for ref in ratios]
    print("%-7s %9.2f %9.2f %13.2f %14.2f %10.2f %12.2f" % (name, rms[0], rms[1], rms[2],
                                                         rms[3], rms[4], rms[5]))
