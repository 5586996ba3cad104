#!/usr/bin/env python3
"""Prints the tables of docs/paper-comparison.md from the files scripts/paper-comparison.sh
writes (its OUT_DIR as the argument). Standard library only."""
import json
import math
import os
import sys

out = sys.argv[1]


def load(name):
    path = os.path.join(out, name)
    return json.load(open(path)) if os.path.exists(path) else None


def num(v, fmt="%.4f"):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt % v


print("### Figure 9 (paper robot, full density)\n")
print("| set | DEV mm | skewness | kurtosis | converged | paper DEV / skew / kurt |")
print("|---|---|---|---|---|---|")
paper9 = {"fig9-A-extrinsics": "≈4.5 mm peaks / – / –", "fig9-B-f-L-alpha": "0.128 / 0.136 / 3.20",
          "fig9-C-all": "0.108 / −0.011 / 3.09"}
for s, p in paper9.items():
    r = load(s + ".result.json")
    if not r:
        continue
    d = r["deviations"]
    print("| %s | %s | %s | %s | %s | %s |" % (s, num(r["dev_mm"]), num(d["skewness"], "%.3f"),
                                              num(d["kurtosis"], "%.3f"), r["status"]["converged"], p))

print("\n### Table 1: 8 starts (±5°, ±7.5 mm) on the same scans, spread (sample std)\n")
names = ["X_BR", "Y_BR", "Z_BR", "RX_BR", "RY_BR", "RZ_BR", "f", "cU", "cV", "alpha", "theta", "L",
         "k1", "k2", "p2", "p1", "RX_SZ", "RY_SZ", "RZ_SZ", "X_SZ", "Y_SZ", "Z_SZ"]
runs = [("table1-1-all", "all"), ("table1-2-without-cU-cV-theta", "without cU, cV, θ"),
        ("table1-3-without-cU-cV-theta-k2-p1", "without cU, cV, θ, k2, p1")]
reports = [(label, load(s + ".starts.json")) for s, label in runs]
print("| parameter | " + " | ".join("%s: mean | spread | reported std" % l for l, _ in reports) + " |")
print("|---" * (1 + 3 * len(reports)) + "|")
for n in names:
    row = [n]
    for _, m in reports:
        p = m["parameters"].get(n) if m else None
        if p:
            row += [num(p["mean"], "%.4f"), num(p["spread"], "%.3g"), num(p["std_robot"], "%.3g")]
        else:
            row += ["FIXED", "", ""]
    print("| " + " | ".join(row) + " |")
print("\n(converged runs: " + ", ".join("%s %s/8" % (l, m["converged"] if m else "–")
                                        for l, m in reports) + ")")

for name, title in [("noise-paper.json", "Noise realizations (paper robot, 20 re-simulations)"),
                    ("hand-eye-paper.json", "Hand-eye changed (Table 2; paper robot, 5 set-ups)")]:
    m = load(name)
    if not m:
        continue
    print("\n### %s\n" % title)
    print("| parameter | unit | spread | std robot (median) | ratio | std independent | ratio | within 3 std |")
    print("|---|---|---|---|---|---|---|---|")
    for n, p in m["parameters"].items():
        print("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
            n, p["unit"], num(p["spread"], "%.3g"), num(p["std_robot"], "%.3g"),
            num(p["ratio_robot"], "%.2f"), num(p["std_independent"], "%.3g"),
            num(p["ratio_independent"], "%.2f"), num(100 * p["within_3_std"], "%.0f %%")))
    print("\n(%d of %d converged)" % (m["converged"], m["runs"]))

print("\n### GUM budget of a point (Table 4), default set\n")
print("| contribution | paper robot: X | Y | Z | Euclidean | CNC: Euclidean | paper (Table 4) |")
print("|---|---|---|---|---|---|---|")
paper4 = {"detection": "0.085", "robot": "0.173", "transformation": "0.012", "combined": "0.193"}
rp, rc = load("paper.result.json"), load("cnc.result.json")
for row, p in paper4.items():
    b = rp["gum_budget"]["budget_mm"][row] if rp else None
    c = rc["gum_budget"]["budget_mm"][row] if rc else None
    print("| %s | %s | %s | %s | %s | %s | %s |" % (
        row, num(b and b["X"]), num(b and b["Y"]), num(b and b["Z"]), num(b and b["euclidean"]),
        num(c and c["euclidean"]), p))
for label, r in [("paper robot", rp), ("CNC", rc)]:
    if r:
        g = r["gum_budget"]
        print("\n%s: DEV %s mm, skewness %s, kurtosis %s; u_V from the data %s px (%d second differences), u_U %s px"
              % (label, num(r["dev_mm"]), num(r["deviations"]["skewness"], "%.3f"),
                 num(r["deviations"]["kurtosis"], "%.3f"), num(g["u_v_px"], "%.3f"), g["u_v_points"],
                 num(g["u_u_px"], "%.2f")))

loc = load("second.located.json")
if loc:
    print("\n### Second plate (Table 3), located with the paper-robot calibration\n")
    print("| parameter | located | std fit | std calibration | std |")
    print("|---|---|---|---|---|")
    for n in ["X_BR", "Y_BR", "Z_BR", "RX_BR", "RY_BR", "RZ_BR"]:
        print("| %s | %s | %s | %s | %s |" % (n, num(loc["parameters"][n]["value"], "%.4f"),
                                             num(loc["locate"]["std_fit"][n], "%.3g"),
                                             num(loc["locate"]["std_calibration"][n], "%.3g"),
                                             num(loc["locate"]["std"][n], "%.3g")))
    print("\nDEV on the second plate %s mm" % num(loc["dev_mm"]))
