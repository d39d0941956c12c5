#!/usr/bin/env python3
"""`singular bench` on every arm of the example-robot-data pip package.

For every URDF of the package, runs `singular bench --json --seconds 0.003` once without
`--tip` and once with each leaf link as the tip (links no joint has as its parent), with the
package's share directory as `--package-path`. Counts which (URDF, tip) pairs load, which
measure `rapier_step_contact` and `closed_loop_tick`, and the reasons of the rest. Fails (exit 1)
if a run exits with anything but 0 or 1, prints an error that is not one line, or prints JSON
without the keys `robot`, `dof`, `stages`, `skipped`.

Usage (after `cargo build --release -p singular` and the test venv):
  target/pyvenv/bin/python bench/bench_published.py [--limit N]
"""
import argparse
import collections
import glob
import json
import os
import re
import subprocess
import sys
import sysconfig

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
BIN = os.path.join(ROOT, "target", "release", "singular")


def leaves(text):
    links = re.findall(r'<link\s+name="([^"]+)"', text)
    parents = set(re.findall(r'<parent\s+link="([^"]+)"', text))
    return [l for l in links if l not in parents]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--limit", type=int, default=0, help="stop after N runs (0: all)")
    args = ap.parse_args()
    share = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share")
    urdfs = sorted(glob.glob(os.path.join(share, "example-robot-data", "robots", "**", "*.urdf"), recursive=True))
    if not urdfs:
        sys.exit("bench_published.py: example-robot-data is not installed in this interpreter")
    runs = loaded = contact = closed = 0
    refused = collections.Counter()
    skipped = collections.Counter()
    examples = collections.defaultdict(list)
    broken = []
    for urdf in urdfs:
        with open(urdf, errors="replace") as f:
            tips = [None] + leaves(f.read())
        for tip in tips:
            if args.limit and runs >= args.limit:
                break
            cmd = [BIN, "bench", "--json", "--seconds", "0.003", "--robot", urdf, "--package-path", share]
            if tip:
                cmd += ["--tip", tip]
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
            runs += 1
            name = f"{os.path.relpath(urdf, share)} tip={tip}"
            if p.returncode == 1 and len(p.stderr.strip().splitlines()) == 1:
                # the reason without the file name and position, to group them
                msg = p.stderr.strip().split(": ")[-1]
                refused[re.sub(r'"[^"]*"', '"…"', msg)[:90]] += 1
                continue
            if p.returncode != 0:
                broken.append(f"{name}: exit {p.returncode}: {p.stderr.strip()[-300:]}")
                continue
            try:
                d = json.loads(p.stdout)
                stages = {s["stage"] for s in d["stages"]}
                skips = d["skipped"]
                assert isinstance(d["robot"], str) and d["dof"] > 0
            except (ValueError, KeyError, TypeError, AssertionError) as e:
                broken.append(f"{name}: bad JSON ({e})")
                continue
            loaded += 1
            contact += "rapier_step_contact" in stages
            closed += "closed_loop_tick" in stages
            for s in skips:
                key = (s["stage"].split(" ")[0], re.sub(r"\d+×\d+", "m×n", s["reason"])[:90])
                skipped[key] += 1
                examples[key].append(name)
    print(f"{runs} runs: {loaded} loaded, {sum(refused.values())} refused with a one-line error, {len(broken)} broken")
    print(f"of the {loaded} loaded: rapier_step_contact measured on {contact}, closed_loop_tick on {closed}")
    print("skipped stages:")
    for (stage, reason), k in skipped.most_common():
        print(f"  {k:4}  {stage}: {reason}")
        print(f"        e.g. {'; '.join(examples[(stage, reason)][:3])}")
    print("refusals:")
    for reason, k in refused.most_common():
        print(f"  {k:4}  {reason}")
    for b in broken:
        print("BROKEN", b)
    sys.exit(1 if broken else 0)


if __name__ == "__main__":
    main()
