#!/usr/bin/env python3
"""The basin of convergence (issue 13, item 8): N seeded starts around the truth of one
simulation, each a full `lpcal calibrate`; prints per start the exit code, DEV, the free
parameter farthest from the truth in reported std, the attempt kept (solver.attempts), and the share that reached the truth
(exit 0 and every free parameter within 3 reported std). A start is counted "wrong-exit-0"
when lpcal said converged but some parameter is more than 3 std off: that must never happen.

usage: scripts/basin.py --scans S --config C --truth T [--starts 20] [--rotation 30]
                        [--translation 50] [--seed 1] [--poses hand-eye,plate] [--lpcal PATH]
The hand-eye and/or plate poses start at the truth plus U(-rotation, rotation) deg and
U(-translation, translation) mm per number; the intrinsics stay at the configuration's values.
Deterministic: one seed for every start. Figures in docs/benchmarks.md."""
import argparse, json, os, random, subprocess, sys, tempfile, time

HAND_EYE = ["X_SZ", "Y_SZ", "Z_SZ", "RX_SZ", "RY_SZ", "RZ_SZ"]
PLATE = ["X_BR", "Y_BR", "Z_BR", "RX_BR", "RY_BR", "RZ_BR"]

ap = argparse.ArgumentParser()
ap.add_argument("--scans", required=True)
ap.add_argument("--config", required=True)
ap.add_argument("--truth", required=True)
ap.add_argument("--starts", type=int, default=20)
ap.add_argument("--rotation", type=float, default=30.0)
ap.add_argument("--translation", type=float, default=50.0)
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--poses", default="hand-eye,plate")
ap.add_argument("--lpcal", default=os.environ.get("LPCAL", "build/tools/lpcal"))
a = ap.parse_args()

names = []
for p in a.poses.split(","):
    names += {"hand-eye": HAND_EYE, "plate": PLATE}[p]
config = json.load(open(a.config))
truth = json.load(open(a.truth))["parameters"]
rng = random.Random(a.seed)
work = tempfile.mkdtemp(prefix="lpcal-basin-")
reached = wrong = 0
seconds = []
for i in range(a.starts):
    c = json.loads(json.dumps(config))
    for n in names:
        s = a.rotation if n.startswith("R") else a.translation
        c["parameters"][n]["value"] = truth[n]["value"] + rng.uniform(-s, s)
    start, out = os.path.join(work, f"start{i}.json"), os.path.join(work, f"result{i}.json")
    json.dump(c, open(start, "w"))
    t0 = time.time()
    run = subprocess.run([a.lpcal, "calibrate", "--scans", a.scans, "--config", start,
                          "--out", out, "--quiet"], capture_output=True, text=True)
    seconds.append(time.time() - t0)
    worst, worst_z, dev, kept = "", 0.0, float("nan"), "plan"
    if os.path.exists(out):
        r = json.load(open(out))
        for att in r.get("solver", {}).get("attempts", []):
            if att.get("kept"):
                kept = att["plan"]
        dev = r["dev_mm"] if r.get("dev_mm") is not None else float("nan")
        for k, v in r["parameters"].items():
            if v.get("optimized") and v.get("std"):
                z = abs(v["value"] - truth[k]["value"]) / v["std"]
                if z > worst_z:
                    worst, worst_z = k, z
    ok = run.returncode == 0 and worst_z < 3.0
    bad = run.returncode == 0 and not ok
    reached += ok
    wrong += bad
    verdict = "reached" if ok else ("WRONG-EXIT-0" if bad else "not converged")
    print(f"start {i:2d}: exit {run.returncode}  DEV {dev:.5f} mm  worst {worst} "
          f"{worst_z:.1f} std  {seconds[-1]:.1f} s  {verdict}  (kept: {kept})", flush=True)
seconds.sort()
print(f"reached the truth: {reached} of {a.starts}; converged elsewhere: {wrong}; "
      f"median {seconds[len(seconds) // 2]:.1f} s per calibration")
sys.exit(1 if wrong else 0)
