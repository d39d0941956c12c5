#!/usr/bin/env python3
"""Collects every criterion result under target/criterion into one machine-readable JSON
(bench/summary.json by default): {"benchmarks": {"group/name[/param]": {"median_ns": ..,
"mean_ns": .., "ci_low_ns": .., "ci_high_ns": ..}}}. Diff two of them with
`python3 bench/summary.py --diff old.json new.json`.

Usage: cargo bench --workspace && python3 bench/summary.py [--out bench/summary.json]
"""
import argparse
import json
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def collect(criterion_dir):
    out = {}
    for dirpath, _dirs, files in os.walk(criterion_dir):
        if "estimates.json" in files and os.path.basename(dirpath) == "new":
            bench_dir = os.path.dirname(dirpath)
            rel = os.path.relpath(bench_dir, criterion_dir)
            if rel.startswith("report") or "/report" in rel:
                continue
            with open(os.path.join(dirpath, "estimates.json")) as f:
                est = json.load(f)
            med = est["median"]
            out[rel.replace(os.sep, "/")] = {
                "median_ns": med["point_estimate"],
                "ci_low_ns": med["confidence_interval"]["lower_bound"],
                "ci_high_ns": med["confidence_interval"]["upper_bound"],
                "mean_ns": est["mean"]["point_estimate"],
            }
    return dict(sorted(out.items()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--criterion", default=os.path.join(ROOT, "target", "criterion"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "summary.json"))
    ap.add_argument("--diff", nargs=2, metavar=("OLD", "NEW"))
    a = ap.parse_args()
    if a.diff:
        old = json.load(open(a.diff[0]))["benchmarks"]
        new = json.load(open(a.diff[1]))["benchmarks"]
        for k in sorted(set(old) | set(new)):
            o, n = old.get(k, {}).get("median_ns"), new.get(k, {}).get("median_ns")
            if o and n:
                print(f"{k:60s} {o:12.1f} -> {n:12.1f} ns  ({(n / o - 1) * 100:+.1f} %)")
            else:
                print(f"{k:60s} {o} -> {n}")
        return 0
    res = collect(a.criterion)
    if not res:
        print("no criterion results under", a.criterion, file=sys.stderr)
        return 1
    with open(a.out, "w") as f:
        json.dump({"benchmarks": res}, f, indent=1)
    for k, v in res.items():
        print(f"{k:60s} {v['median_ns']:12.1f} ns")
    return 0


if __name__ == "__main__":
    sys.exit(main())
