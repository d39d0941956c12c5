#!/usr/bin/env python3
"""Tracking on the shipped rapier scenarios, f64 engine against f32 engine.

Runs every controller of every shipped scenario whose engine is rapier with two builds of the
`singular` command line and prints a markdown table of RMS and max position error, mean contact
force and the largest difference:

    cargo build -p singular                                                      # f64 (default)
    CARGO_TARGET_DIR=target/f32 cargo build -p singular --no-default-features --features f32
    python3 bench/f32_vs_f64.py target/debug/singular target/f32/debug/singular [--package-path DIR]

The published-arm scenarios need example-robot-data's share directory as --package-path (see
the README, "Your own robot"); without it they are left out.
"""
import argparse, glob, json, subprocess, sys, tomllib


def run(exe, scenario, label, package_path):
    cmd = [exe, "run", scenario, "--controller", label, "--json", "--no-record"]
    if package_path:
        cmd += ["--package-path", package_path]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode not in (0, 2):
        raise SystemExit(f"{' '.join(cmd)}: exit {out.returncode}: {out.stderr.strip()}")
    return json.loads(out.stdout)["controllers"][0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("f64_exe")
    ap.add_argument("f32_exe")
    ap.add_argument("--package-path")
    a = ap.parse_args()
    rows = []
    for path in sorted(glob.glob("scenarios/*.toml") + glob.glob("scenarios/published/*.toml")):
        with open(path, "rb") as f:
            s = tomllib.load(f)
        if s.get("sim", {}).get("engine") != "rapier":
            continue
        if "published" in path and not a.package_path:
            continue
        for label in s.get("controllers", {}):
            r64 = run(a.f64_exe, path, label, a.package_path)
            r32 = run(a.f32_exe, path, label, a.package_path)
            rows.append((path, label, r64, r32))
    print("| scenario | controller | RMS pos. f64 (mm) | RMS pos. f32 (mm) | max pos. f64 (mm) | max pos. f32 (mm) | mean contact force f64 / f32 (N) |")
    print("|---|---|---|---|---|---|---|")
    worst = 0.0
    for path, label, r64, r32 in rows:
        d = abs(r64["rms_position_error"] - r32["rms_position_error"]) * 1e3
        worst = max(worst, d)
        print(f"| {path.removeprefix('scenarios/')} | {label} | {r64['rms_position_error']*1e3:.3f} | "
              f"{r32['rms_position_error']*1e3:.3f} | {r64['max_position_error']*1e3:.3f} | "
              f"{r32['max_position_error']*1e3:.3f} | {r64['mean_contact_force']:.2f} / {r32['mean_contact_force']:.2f} |")
    print(f"\nlargest |Δ RMS position error|: {worst:.3f} mm over {len(rows)} runs")


if __name__ == "__main__":
    sys.exit(main())
