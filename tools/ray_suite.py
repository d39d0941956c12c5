#!/usr/bin/env python3
"""Run a `singular suite` on Ray: one Ray task per chunk of work units, each calling the
`singular` binary; failed tasks are retried, results are collected into one directory, and
`singular suite merge` writes the report (byte-identical to a local run's).

    python tools/ray_suite.py --out out/ray_suite -- --seed 7 --cases 120
    python tools/ray_suite.py --address ray://head:10001 --out out/ray_suite -- --seed 7 --cases 120

Everything after `--` is passed to `singular suite` unchanged (seed, cases, families, sweeps).
Without --address, ray.init() starts a local cluster (--workers CPUs). On a cluster the
`singular` binary and the robots directory must exist at the same paths on every node.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

import ray


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--singular", default="target/release/singular", help="the singular binary")
    p.add_argument("--robots", default="robots", help="the robots directory")
    p.add_argument("--out", required=True, help="directory for suite.json, units/ and report/")
    p.add_argument("--address", default=None, help="Ray cluster address (default: start a local one)")
    p.add_argument("--workers", type=int, default=None, help="CPUs of the local cluster")
    p.add_argument("--chunk", type=int, default=1, help="units per Ray task")
    p.add_argument("--retries", type=int, default=3, help="retries of a failed task")
    p.add_argument(
        "--kill-one-worker",
        action="store_true",
        help="test hook: SIGKILL the worker process of one running task mid-run",
    )
    p.add_argument("suite_args", nargs=argparse.REMAINDER, help="-- then `singular suite` arguments")
    a = p.parse_args()
    if a.suite_args and a.suite_args[0] == "--":
        a.suite_args = a.suite_args[1:]
    a.singular = os.path.abspath(a.singular)
    a.robots = os.path.abspath(a.robots)
    a.out = os.path.abspath(a.out)
    return a


def list_units(a):
    """Writes <out>/suite.json and returns the unit ids."""
    cmd = [a.singular, "suite", *a.suite_args, "--robots", a.robots, "--out", a.out, "--list-units"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return [json.loads(line)["id"] for line in out.splitlines() if line.strip()]


@ray.remote
def run_chunk(singular, robots, suite_args, ids, pid_dir):
    """Runs `ids` in a private directory; returns {id: result JSON text}."""
    mark = os.path.join(pid_dir, f"{os.getpid()}-{ids[0]}")
    open(mark, "w").close()
    try:
        with tempfile.TemporaryDirectory() as d:
            cmd = [singular, "suite", *suite_args, "--robots", robots, "--out", d, "--only", ",".join(ids)]
            # the child dies with this worker (no orphan runs after a kill)
            subprocess.run(cmd, check=True, capture_output=True, preexec_fn=_die_with_parent)
            texts = {}
            for i in ids:
                with open(os.path.join(d, "units", f"{i}.json")) as f:
                    texts[i] = f.read()
            return texts
    finally:
        if os.path.exists(mark):
            os.remove(mark)


def _die_with_parent():
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def killer(pid_dir, done, stats):
    """Kills the worker of the first running task seen (after a little progress)."""
    while not done.is_set():
        marks = sorted(os.listdir(pid_dir))
        if stats["collected"] >= 2 and marks:
            pid = int(marks[0].split("-")[0])
            try:
                os.kill(pid, signal.SIGKILL)
                stats["killed_pid"] = pid
                print(f"ray_suite: killed worker process {pid} mid-run", flush=True)
                return
            except ProcessLookupError:
                pass
        time.sleep(0.05)


def main():
    a = parse_args()
    os.makedirs(os.path.join(a.out, "units"), exist_ok=True)
    ids = list_units(a)
    todo = [i for i in ids if not os.path.exists(os.path.join(a.out, "units", f"{i}.json"))]
    print(f"ray_suite: {len(ids)} units, {len(ids) - len(todo)} already done", flush=True)
    if a.address:
        ray.init(address=a.address)
    else:
        ray.init(num_cpus=a.workers, include_dashboard=False)
    pid_dir = tempfile.mkdtemp(prefix="ray_suite_pids_")
    stats = {"collected": 0, "killed_pid": None}
    done = threading.Event()
    if a.kill_one_worker:
        threading.Thread(target=killer, args=(pid_dir, done, stats), daemon=True).start()
    task = run_chunk.options(max_retries=a.retries, retry_exceptions=True)
    chunks = [todo[k : k + a.chunk] for k in range(0, len(todo), a.chunk)]
    started = time.time()
    pending = [task.remote(a.singular, a.robots, a.suite_args, c, pid_dir) for c in chunks]
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        for texts in ray.get(ready):
            for i, text in texts.items():
                path = os.path.join(a.out, "units", f"{i}.json")
                with open(path + ".tmp", "w") as f:
                    f.write(text)
                os.replace(path + ".tmp", path)
                stats["collected"] += 1
    done.set()
    wall = time.time() - started
    ray.shutdown()
    rate = len(todo) / wall if wall > 0 else float("nan")
    print(f"ray_suite: ran {len(todo)} units in {wall:.2f} s ({rate:.2f} units/s)", flush=True)
    if a.kill_one_worker and stats["killed_pid"] is None:
        print("ray_suite: --kill-one-worker found no running task to kill", file=sys.stderr)
        return 3
    merge = [a.singular, "suite", "merge", a.out]
    return subprocess.run(merge).returncode


if __name__ == "__main__":
    sys.exit(main())
