#!/usr/bin/env python3
"""Automatic starts (issue 13, item 4; solver/auto_start.h) on simulated cells: for each cell,
`lpcal simulate`, then `lpcal calibrate` twice, from the configuration simulate wrote (Table
A1's hand-eye, the plate's start offset as in Table A1) and with "value": "auto" on both
poses. Prints per cell how far the found start lies from the truth (rotation angle, distance),
the search's time, whether both calibrations converged, the largest difference between them
in reported std (the same minimum: far below 1) and the free parameter farthest from the truth
in reported std. Figures in docs/benchmarks.md ("Automatic starts").

usage: scripts/auto-start.py [--profiles 20] [--lpcal PATH] [--work DIR]
Deterministic: every simulation has seed 1."""
import argparse, json, math, os, subprocess, sys, tempfile

HAND_EYE = ["X_SZ", "Y_SZ", "Z_SZ", "RX_SZ", "RY_SZ", "RZ_SZ"]
PLATE = ["X_BR", "Y_BR", "Z_BR", "RX_BR", "RY_BR", "RZ_BR"]
# The second geometry: the sensor rolled 90 deg on the flange (the paper's hand-eye turned
# about Z_Z), the plate yawed 30 deg, every stand-off 15 mm longer.
SECOND = ["--hand-eye=-5.81,112.64,220.5,4.169,-14.879,-45.043",
          "--plate-pose=106.91,1152.88,-239.73,-1.124,0.477,30.5", "--standoff-shift=15"]
CELLS = [
    ("paper", []),
    ("paper, plate yawed 30 deg", ["--plate-pose=106.91,1152.88,-239.73,-1.124,0.477,30.5"]),
    ("second geometry", SECOND),
    ("paper, 5 % outliers, 2 % dropouts", ["--outliers=0.05", "--dropouts=0.02"]),
    ("paper, 10 % outliers, 2 % dropouts", ["--outliers=0.10", "--dropouts=0.02"]),
    ("second geometry, 10 % outliers", SECOND + ["--outliers=0.10", "--dropouts=0.02"]),
    ("paper, sensor_xz, KUKA poses", ["--points=sensor_xz", "--factory-scale-error=0.001,-0.002",
                                      "--pose-convention=kuka_abc"]),
]


def rotation(rx, ry, rz):  # R = Rz Ry Rx (xyz_fixed_deg, model/pose.h)
    a, b, c = (math.radians(v) for v in (rx, ry, rz))
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    return [[cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
            [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa], [-sb, cb * sa, cb * ca]]


def pose_error(p, q):  # (rotation angle deg, distance mm)
    A, B = rotation(*p[3:]), rotation(*q[3:])
    tr = sum(A[i][j] * B[i][j] for i in range(3) for j in range(3))
    return (math.degrees(math.acos(max(-1.0, min(1.0, 0.5 * (tr - 1.0))))),
            math.sqrt(sum((p[i] - q[i]) ** 2 for i in range(3))))


ap = argparse.ArgumentParser()
ap.add_argument("--profiles", type=int, default=20)
ap.add_argument("--lpcal", default=os.environ.get("LPCAL", "build/tools/lpcal"))
ap.add_argument("--work", default="")
a = ap.parse_args()
work = a.work or tempfile.mkdtemp(prefix="lpcal-auto-")
failures = 0
for name, flags in CELLS:
    d = os.path.join(work, name.replace(" ", "_").replace(",", "").replace("%", "pc"))
    subprocess.run([a.lpcal, "simulate", "--preset", "paper", "--profiles", str(a.profiles),
                    "--out-dir", d] + flags, check=True, capture_output=True)
    config = json.load(open(os.path.join(d, "config.json")))
    for k in HAND_EYE + PLATE:
        config["parameters"][k]["value"] = "auto"
    json.dump(config, open(os.path.join(d, "auto.json"), "w"), indent=1)
    truth = json.load(open(os.path.join(d, "truth.json")))["parameters"]
    results = {}
    for c in ("config", "auto"):
        out = os.path.join(d, f"result-{c}.json")
        run = subprocess.run([a.lpcal, "calibrate", "--scans", os.path.join(d, "scans.json"),
                              "--config", os.path.join(d, c + ".json"), "--out", out, "--quiet"],
                             capture_output=True, text=True)
        results[c] = (run.returncode, json.load(open(out)) if os.path.exists(out) else None)
    code, r = results["auto"]
    given_code, g = results["config"]
    if r is None or g is None:
        print(f"{name}: no result (exit {given_code} given, {code} auto)")
        failures += 1
        continue
    p = r["parameters"]
    found = [pose_error([p[k]["initial"] for k in names], [truth[k]["value"] for k in names])
             for names in (HAND_EYE, PLATE)]
    same = max(abs(p[k]["value"] - g["parameters"][k]["value"]) / p[k]["std"]
               for k in p if p[k].get("optimized") and p[k].get("std"))
    worst = max((abs(p[k]["value"] - truth[k]["value"]) / p[k]["std"], k)
                for k in p if p[k].get("optimized") and p[k].get("std"))
    seconds = r["timing"]["auto_start_s"]
    ok = code == 0 and given_code == 0 and same < 0.1 and worst[0] < 3.0
    failures += not ok
    print(f"{name}: found hand-eye {found[0][0]:.1f} deg {found[0][1]:.1f} mm, plate "
          f"{found[1][0]:.1f} deg {found[1][1]:.1f} mm, search {seconds:.1f} s; exit "
          f"{given_code} given, {code} auto; auto - given {same:.1e} std; worst auto - truth "
          f"{worst[0]:.2f} std ({worst[1]})", flush=True)
print(f"{len(CELLS) - failures} of {len(CELLS)} cells: both converged, the same minimum, "
      f"every free parameter within 3 std of the truth")
sys.exit(1 if failures else 0)
