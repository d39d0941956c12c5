#!/usr/bin/env python3
"""Peers in C++, side by side with our stages, in one invocation.

Builds bench/peers_cpp.cpp with g++ against the pip packages (Pinocchio's C++ API from `pin`,
Eigen from `cmeel-eigen`, urdfdom from `cmeel-urdfdom(-headers)`, MuJoCo from `mujoco`), writes
the NTU arm as MJCF (free, and with a table under it), then alternates `singular bench --json`
(ours) and the C++ peers for `--rounds` rounds and keeps the smallest median of each stage.
Everything runs on the same machine in the same sitting; the ratios are the result, the absolute
figures move with the machine's load.

Usage:
  target/pyvenv/bin/pip install -r bench/requirements.txt      # once
  target/pyvenv/bin/python bench/peers.py [--rounds 3] [--seconds 0.3]
Writes bench/peers.json. Needs g++ and cargo on PATH.
"""
import argparse
import datetime
import hashlib
import json
import os
import platform
import site
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
URDF = os.path.join(ROOT, "robots", "ntu_arm", "ntu_arm.urdf")
SRC = os.path.join(ROOT, "bench", "peers_cpp.cpp")
OUT = os.path.join(ROOT, "target", "peers")

# (our stage in `singular bench --json`, the peer's keys (the fastest variant counts), what is
# compared, target ratio or None)
PAIRS = [
    ("fk_jacobian", "fk_jacobian|fk_jacobian_one_call", "FK + tool Jacobian (Pinocchio C++)", 0.4),
    ("mass_matrix", "mass_matrix|mass_matrix_local", "M, CRBA (Pinocchio C++)", 0.5),
    ("rnea", "rnea", "RNEA (Pinocchio C++)", 0.5),
    ("svd_damped_step", "svd_damped_step", "FK + J + SVD-damped step (Pinocchio + JacobiSVD)", None),
    ("rapier_step_free", "mj_step_free", "physics step, free (MuJoCo mj_step)", 3.6),
    ("rapier_step_contact", "mj_step_contact", "physics step, resting contact (MuJoCo mj_step)", 3.0),
    ("ideal_step (RK4)", "mj_step_rk4", "ideal engine RK4 step (MuJoCo RK4, constraints off)", 1.5),
]


def site_packages():
    for p in site.getsitepackages():
        if os.path.isdir(os.path.join(p, "cmeel.prefix")):
            return p
    sys.exit("peers.py: no cmeel.prefix in this interpreter's site-packages (pip install -r bench/requirements.txt)")


def build_cpp(sp):
    import mujoco

    prefix = os.path.join(sp, "cmeel.prefix")
    mj = os.path.dirname(mujoco.__file__)
    mjlib = [f for f in os.listdir(mj) if f.startswith("libmujoco.so")][0]
    inc = lambda *p: "-I" + os.path.join(prefix, "include", *p)
    cmd = [
        "g++", "-std=c++17", "-O3", "-DNDEBUG",
        # what pinocchio's exported CMake targets define
        "-DPINOCCHIO_WITH_URDFDOM",
        "-DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3",
        "-DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0",
        "-DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0",
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
        inc(), inc("eigen3"), inc("urdfdom"), inc("urdfdom_headers"), "-I" + os.path.join(mj, "include"),
        SRC, "-o", os.path.join(OUT, "peers_cpp"),
        "-L" + os.path.join(prefix, "lib"),
        "-lpinocchio_parsers", "-lpinocchio_default", "-lurdfdom_model", "-lconsole_bridge", "-ltinyxml2",
        os.path.join(mj, mjlib),
        "-Wl,-rpath," + os.path.join(prefix, "lib"), "-Wl,-rpath," + mj,
    ]
    with open(SRC, "rb") as f:
        stamp = hashlib.sha256(f.read() + " ".join(cmd).encode()).hexdigest()
    stamp_file = os.path.join(OUT, "peers_cpp.stamp")
    exe = os.path.join(OUT, "peers_cpp")
    if os.path.exists(exe) and os.path.exists(stamp_file) and open(stamp_file).read() == stamp:
        return exe
    print("building the C++ peers (g++, ~1-3 min) ...", file=sys.stderr)
    subprocess.run(cmd, check=True)
    with open(stamp_file, "w") as f:
        f.write(stamp)
    return exe


def write_mjcf():
    """The NTU arm from the same URDF, as MuJoCo compiles it; plus the table of
    `rapier_step_contact` (a 2 x 2 x 0.1 m box centred 0.35 m under the root)."""
    import mujoco

    m = mujoco.MjModel.from_xml_path(URDF)
    free = os.path.join(OUT, "ntu_free.xml")
    mujoco.mj_saveLastXML(free, m)
    text = open(free).read()
    table = '<worldbody>\n    <geom name="table" type="box" size="1 1 0.05" pos="0 0 -0.35"/>'
    with_table = os.path.join(OUT, "ntu_table.xml")
    with open(with_table, "w") as f:
        f.write(text.replace("<worldbody>", table, 1))
    return free, with_table, mujoco.__version__


def ours(seconds):
    exe = os.path.join(ROOT, "target", "release", "singular")
    out = subprocess.run(
        [exe, "bench", "--json", "--seconds", str(seconds), "--robot", URDF],
        check=True, capture_output=True, text=True, cwd=ROOT,
    ).stdout
    return {l["stage"]: l["median_ns"] for l in json.loads(out)["stages"]}


def peers(exe, free, table, seconds):
    out = subprocess.run([exe, URDF, free, table, str(seconds)], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def machine():
    """The CPU model, as `lscpu` names it (`model name` of /proc/cpuinfo)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def keep_min(acc, new):
    for k, v in new.items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            acc[k] = min(acc.get(k, float("inf")), v)
        else:
            acc.setdefault(k, v)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=0.3, help="per stage and round")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "peers.json"))
    ap.add_argument("--no-build", action="store_true", help="use target/release/singular as it is")
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    sp = site_packages()
    exe = build_cpp(sp)
    free, table, mj_version = write_mjcf()
    if not a.no_build:
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "singular"], check=True, cwd=ROOT)
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    o, p = {}, {}
    for r in range(a.rounds):
        print(f"round {r + 1}/{a.rounds} ...", file=sys.stderr)
        keep_min(o, ours(a.seconds))
        keep_min(p, peers(exe, free, table, a.seconds))
    rows = []
    print(f"\n{'stage':52s} {'ours [ns]':>10s} {'peer [ns]':>10s} {'ours/peer':>10s} {'target':>7s}")
    for ok, pk, what, target in PAIRS:
        pv = min((p[k] for k in pk.split("|") if isinstance(p.get(k), (int, float))), default=None)
        ov = o.get(ok)
        ratio = ov / pv if ov and pv else None
        verdict = "" if target is None or ratio is None else ("met" if ratio <= target else "MISSED")
        rows.append({"stage": ok, "peer": pk, "what": what, "ours_ns": ov, "peer_ns": pv,
                     "ratio": ratio, "target": target, "verdict": verdict or None})
        fmt = lambda x: f"{x:10.1f}" if x else f"{'-':>10s}"
        rs = f"{ratio:10.2f}" if ratio else f"{'-':>10s}"
        ts = f"≤{target}" if target else ""
        print(f"{what:52s} {fmt(ov)} {fmt(pv)} {rs} {ts:>7s} {verdict}")
    print(f"\nPinocchio {p.get('pinocchio_version')}, Eigen {p.get('eigen_version')}, MuJoCo {mj_version}; "
          f"smallest median of {a.rounds} rounds; {machine()}, {when}")
    with open(a.out, "w") as f:
        json.dump({"rows": rows, "ours_ns": o, "peers_ns": p, "rounds": a.rounds,
                   "seconds_per_stage": a.seconds, "machine": machine(), "date": when,
                   "mujoco_version": mj_version}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
