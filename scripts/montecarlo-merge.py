#!/usr/bin/env python3
"""Merges lpcal-montecarlo/1 reports of the same mode, preset and density (for example runs
made with different --seed on several machines) and prints the table `lpcal montecarlo`
prints, over all their converged runs, with the same definitions (solver/monte_carlo.cc):
spread = sample std of the errors, std = median of the reported stds, |e| < 3 std per run.
Adds each mean error in standard errors (mean / (spread / sqrt(n))): a bias shows there.
  python3 scripts/montecarlo-merge.py a.json b.json ...
  python3 scripts/montecarlo-merge.py --std-from c.json a.json b.json
With --std-from, the reported stds (their medians, and the 3-std count) come from the runs of
that report only, the spreads from all: for a change of the covariance code alone, which
leaves every estimate as it was (the script checks that the runs it shares with the others
have the same values), so that a few re-run calibrations give the new std beside the spread
of many. Standard library only."""
import json
import math
import sys


def median(xs):
    xs = sorted(x for x in xs if x is not None and math.isfinite(x))
    if not xs:
        return float("nan")
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def load(path):
    try:
        with open(path) as f:
            r = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit("%s: cannot be read: %s" % (path, e))
    if r.get("format") != "lpcal-montecarlo/1":
        sys.exit("%s: not an lpcal-montecarlo/1 report" % path)
    return r


def main(args):
    std_from = None
    if len(args) >= 2 and args[0] == "--std-from":
        std_from = (args[1], load(args[1]))
        args = args[2:]
    if not args:
        sys.exit("usage: montecarlo-merge.py [--std-from REPORT.json] REPORT.json [...]")
    reports = [(path, load(path)) for path in args]
    key = ("mode", "preset", "profiles_per_scan")
    first_path, first = reports[0]
    for path, r in reports[1:]:
        for k in key:
            if r.get(k) != first.get(k):
                sys.exit("%s: %s is %r, %s has %r: not the same experiment"
                         % (path, k, r.get(k), first_path, first.get(k)))
    runs, seeds = [], set()
    for path, r in reports:
        for run in r["run_list"]:
            if run["seed"] in seeds:
                sys.exit("%s: seed %d is in two reports" % (path, run["seed"]))
            seeds.add(run["seed"])
            runs.append(run)
    ok = [run for run in runs if run["converged"]]
    n = len(ok)
    std_runs = ok
    if std_from:
        path, r = std_from
        for k in key:
            if r.get(k) != first.get(k):
                sys.exit("%s: %s is %r, not %r" % (path, k, r.get(k), first.get(k)))
        by_seed = {run["seed"]: run for run in runs}
        std_runs = [run for run in r["run_list"] if run["converged"]]
        for run in std_runs:
            other = by_seed.get(run["seed"])
            if other is None or other["values"] != run["values"]:
                sys.exit("%s: seed %d is not among the merged runs with the same values"
                         % (path, run["seed"]))
        print("std from the %d converged runs of %s" % (len(std_runs), path))
    print("%d of %d runs converged (%s, %s, %s profiles per scan, seeds %d-%d)"
          % (n, len(runs), first["mode"], first["preset"], first["profiles_per_scan"],
             min(seeds), max(seeds)))
    if n < 2:
        sys.exit("fewer than two converged runs")
    print("param        mean error      spread   std robot   ratio   std indep   ratio  "
          "|e|<3std  mean/SE")
    for name in first["parameters"]:
        errors = [run["values"][name] - run["truth"][name] for run in ok]
        mean = sum(errors) / n
        spread = math.sqrt(sum((e - mean) ** 2 for e in errors) / (n - 1))
        s_rob = median(run["std_robot"].get(name) for run in std_runs)
        s_ind = median(run["std_independent"].get(name) for run in std_runs)
        within = sum(1 for run in std_runs
                     if run["std_robot"].get(name) is not None
                     and abs(run["values"][name] - run["truth"][name])
                     <= 3.0 * run["std_robot"][name]) / len(std_runs)
        se = spread / math.sqrt(n)
        print("%-8s %14.3g %11.3g %11.3g %7.2f %11.3g %7.2f %8.0f%% %+8.2f"
              % (name, mean, spread, s_rob, s_rob / spread, s_ind, s_ind / spread,
                 100.0 * within, mean / se if se > 0 else float("nan")))


if __name__ == "__main__":
    main(sys.argv[1:])
