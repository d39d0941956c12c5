#!/usr/bin/env python3
"""The suite's targets on several seeds: `osc_type2` against the default baselines.

Runs `singular suite` once per seed (no sweeps: the targets are against the default `osc_svf`
and `osc_dls`) and prints a markdown table per seed and group (NTU ideal, NTU rapier, the
published arms on both engines): geometric-mean RMS position error ratio to `osc_svf` and to
`osc_dls`, the best-or-tied rate against the better of the two (within 2 % or 0.1 mm), the
worst ratio to it, NaN cases, and rapier ÷ ideal on the twin families without contact:

    cargo build -p singular
    python3 bench/suite_targets.py target/debug/singular --seeds 101,202,303 --cases 230 \\
        --package-path "$ERD" --out target/suite-targets

Targets: ratio to SVF ≤ 0.7, to DLS ≤ 0.9, best or tied ≥ 80 %, worst ≤ 1.5, 0 NaN, rapier
÷ ideal ≤ 1.3 (geometric mean). Each cell that misses is marked with ✗.
"""
import argparse, json, math, subprocess, sys

GROUPS = [("NTU ideal", "all_ntu_ideal"), ("NTU rapier", "all_ntu_rapier"),
          ("published", "all_published")]


def mark(ok):
    return "" if ok else " ✗"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("--seeds", default="101,202,303")
    ap.add_argument("--cases", type=int, default=230)
    ap.add_argument("--package-path")
    ap.add_argument("--out", default="target/suite-targets")
    ap.add_argument("--row", default="osc_type2")
    a = ap.parse_args()
    print(f"| seed | group | cases | ÷ osc_svf | ÷ osc_dls | best or tied | worst ÷ better | NaN |")
    print("|---|---|---|---|---|---|---|---|")
    twins = []
    for seed in a.seeds.split(","):
        out = f"{a.out}/{seed}"
        cmd = [a.exe, "suite", "--seed", seed, "--cases", str(a.cases), "--no-default-sweeps",
               "--out", out]
        if a.package_path:
            cmd += ["--package-path", a.package_path]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
        with open(f"{out}/report/summary.json") as f:
            rep = json.load(f)
        fams = {f["family"]: f for f in rep["families"]}
        for name, key in GROUPS:
            if key not in fams:
                continue
            f = fams[key]
            row = next(x for x in f["rows"] if x["row"] == a.row)
            svf, dls = row["position_ratio"]["osc_svf"], row["position_ratio"]["osc_dls"]
            tied, worst = row["best_or_tied_rate"], row["worst_ratio_vs_default_baselines"]
            print(f"| {seed} | {name} | {f['cases']} | {svf:.3f}{mark(svf <= 0.7)} | "
                  f"{dls:.3f}{mark(dls <= 0.9)} | {tied * 100:.0f} %{mark(tied >= 0.8)} | "
                  f"{worst:.2f}{mark(worst <= 1.5)} | "
                  f"{row['nan_cases']}{mark(row['nan_cases'] == 0)} |")
        logs = [math.log(t["rapier_over_ideal"][a.row]) * t["cases"] for t in rep["twins"]]
        n = sum(t["cases"] for t in rep["twins"])
        if n:
            twins.append((seed, n, math.exp(sum(logs) / n)))
    print()
    print(f"| seed | twin cases | {a.row} rapier ÷ ideal (geomean) |")
    print("|---|---|---|")
    for seed, n, g in twins:
        print(f"| {seed} | {n} | {g:.3f}{mark(g <= 1.3)} |")


if __name__ == "__main__":
    main()
