#!/usr/bin/env python3
"""Scaling of the kinematic stages with the number of joints, from the criterion results of
`cargo bench -p singular-kinematics --bench kinematics -- scaling` (target/criterion/scaling/<stage>/<n>).

Prints a markdown table of the medians, the growth exponent of each stage (least-squares slope
of log(median) against log(n), and the local slope between the two largest chains), and writes
an SVG line plot with log-log axes (bench/scaling.svg by default). Standard library only.

Usage: python3 bench/plot_scaling.py [--criterion target/criterion] [--out bench/scaling.svg]
       python3 bench/plot_scaling.py --summaries run1.json run2.json ...
With --summaries (files written by bench/summary.py --out), each point is the smallest median
over the runs: on a shared machine the least-disturbed run is the best estimate.
"""
import argparse
import json
import math
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
STAGES = [  # (criterion id, label, expected exponent, colour)
    ("fk_jacobian", "FK + J", 1.0, "#1f77b4"),
    ("rnea", "RNEA", 1.0, "#2ca02c"),
    ("mass_matrix", "M (CRBA)", 2.0, "#d62728"),
]


def load(criterion_dir):
    data = {}
    base = os.path.join(criterion_dir, "scaling")
    for stage, *_ in STAGES:
        d = os.path.join(base, stage)
        if not os.path.isdir(d):
            continue
        for n in sorted(os.listdir(d), key=lambda s: int(s) if s.isdigit() else 1 << 30):
            est = os.path.join(d, n, "new", "estimates.json")
            if n.isdigit() and os.path.exists(est):
                with open(est) as f:
                    data.setdefault(stage, {})[int(n)] = json.load(f)["median"]["point_estimate"]
    return data


def load_summaries(paths):
    data = {}
    for path in paths:
        with open(path) as f:
            bench = json.load(f)["benchmarks"]
        for key, v in bench.items():
            parts = key.split("/")
            if len(parts) == 3 and parts[0] == "scaling" and parts[2].isdigit():
                stage, n = parts[1], int(parts[2])
                old = data.setdefault(stage, {}).get(n)
                data[stage][n] = v["median_ns"] if old is None else min(old, v["median_ns"])
    return data


def slope(points):
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def quad_fit(points):
    """Least squares t = a + b n + c n² (normal equations, Gaussian elimination)."""
    rows = [[1.0, n, n * n] for n, _ in points]
    ys = [t for _, t in points]
    A = [[sum(r[i] * r[j] for r in rows) for j in range(3)] for i in range(3)]
    y = [sum(r[i] * t for r, t in zip(rows, ys)) for i in range(3)]
    for i in range(3):
        p = max(range(i, 3), key=lambda k: abs(A[k][i]))
        A[i], A[p], y[i], y[p] = A[p], A[i], y[p], y[i]
        for k in range(i + 1, 3):
            f = A[k][i] / A[i][i]
            A[k] = [a - f * b for a, b in zip(A[k], A[i])]
            y[k] -= f * y[i]
    x = [0.0] * 3
    for i in (2, 1, 0):
        x[i] = (y[i] - sum(A[i][j] * x[j] for j in range(i + 1, 3))) / A[i][i]
    return x


def svg(data, path):
    w, h, ml, mr, mt, mb = 640, 420, 70, 150, 30, 50
    ns = sorted({n for s in data.values() for n in s})
    ts = [t for s in data.values() for t in s.values()]
    x0, x1 = math.log10(min(ns)) - 0.05, math.log10(max(ns)) + 0.05
    y0, y1 = math.floor(math.log10(min(ts)) * 2) / 2, math.ceil(math.log10(max(ts)) * 2) / 2
    px = lambda n: ml + (math.log10(n) - x0) / (x1 - x0) * (w - ml - mr)
    py = lambda t: h - mb - (math.log10(t) - y0) / (y1 - y0) * (h - mt - mb)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{ml}" y="18" font-size="14">Kinematic stages vs DOF (median, log-log)</text>']
    # grid: decades and half-decades on y, the measured n on x
    e = y0
    while e <= y1 + 1e-9:
        t = 10 ** e
        y = py(t)
        out.append(f'<line x1="{ml}" y1="{y:.1f}" x2="{w - mr}" y2="{y:.1f}" stroke="#ddd"/>')
        label = f"{t / 1000:.3g} µs" if t >= 1000 else f"{t:.3g} ns"
        out.append(f'<text x="{ml - 6}" y="{y + 4:.1f}" text-anchor="end">{label}</text>')
        e += 0.5
    for n in ns:
        x = px(n)
        out.append(f'<line x1="{x:.1f}" y1="{mt}" x2="{x:.1f}" y2="{h - mb}" stroke="#ddd"/>')
        out.append(f'<text x="{x:.1f}" y="{h - mb + 16}" text-anchor="middle">{n}</text>')
    out.append(f'<text x="{(ml + w - mr) / 2:.1f}" y="{h - 12}" text-anchor="middle">degrees of freedom n</text>')
    out.append(f'<rect x="{ml}" y="{mt}" width="{w - ml - mr}" height="{h - mt - mb}" fill="none" stroke="#444"/>')
    ly = mt + 10
    for stage, label, expected, colour in STAGES:
        pts = sorted(data.get(stage, {}).items())
        if not pts:
            continue
        poly = " ".join(f"{px(n):.1f},{py(t):.1f}" for n, t in pts)
        out.append(f'<polyline points="{poly}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for n, t in pts:
            out.append(f'<circle cx="{px(n):.1f}" cy="{py(t):.1f}" r="3" fill="{colour}"/>')
        # dashed reference line of the expected exponent through the smallest chain's point
        n_a, t_a = pts[0]
        n_b = pts[-1][0]
        t_b = t_a * (n_b / n_a) ** expected
        out.append(f'<line x1="{px(n_a):.1f}" y1="{py(t_a):.1f}" x2="{px(n_b):.1f}" y2="{py(t_b):.1f}" '
                   f'stroke="{colour}" stroke-dasharray="4 3" stroke-width="1"/>')
        k = slope(pts) if len(pts) > 1 else float("nan")
        out.append(f'<line x1="{w - mr + 10}" y1="{ly}" x2="{w - mr + 30}" y2="{ly}" stroke="{colour}" stroke-width="2"/>')
        out.append(f'<text x="{w - mr + 35}" y="{ly + 4}">{label}: n^{k:.2f}</text>')
        ly += 18
    out.append(f'<text x="{w - mr + 10}" y="{ly + 8}" fill="#666">dashed: n^1 (FK+J, RNEA),</text>')
    out.append(f'<text x="{w - mr + 10}" y="{ly + 22}" fill="#666">n^2 (M) from n = {ns[0]}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--criterion", default=os.path.join(ROOT, "target", "criterion"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "scaling.svg"))
    ap.add_argument("--summaries", nargs="+", metavar="JSON")
    a = ap.parse_args()
    data = load_summaries(a.summaries) if a.summaries else load(a.criterion)
    if not data:
        print("no scaling results under", a.criterion, "- run: cargo bench -p singular-kinematics --bench kinematics -- scaling",
              file=sys.stderr)
        return 1
    ns = sorted({n for s in data.values() for n in s})
    print("| stage | " + " | ".join(f"n = {n}" for n in ns)
          + " | exponent (fit) | exponent (largest two) | expected | fit a + b·n + c·n² (ns) | n² share at largest n |")
    print("|---|" + "---:|" * len(ns) + "---:|---:|---:|---|---:|")
    for stage, label, expected, _ in STAGES:
        pts = sorted(data.get(stage, {}).items())
        if not pts:
            continue
        cells = []
        for n in ns:
            t = data[stage].get(n)
            cells.append("" if t is None else (f"{t / 1000:.2f} µs" if t >= 1000 else f"{t:.0f} ns"))
        k = slope(pts)
        (na, ta), (nb, tb) = pts[-2], pts[-1]
        k2 = math.log(tb / ta) / math.log(nb / na)
        fit = ""
        share = ""
        if len(pts) >= 3:
            a0, b1, c2 = quad_fit(pts)
            fit = f"{a0:.0f} {b1:+.1f}·n {c2 + 0.0:+.2f}·n²".replace("-0.00", "+0.00")
            pct = c2 * nb * nb / (a0 + b1 * nb + c2 * nb * nb) * 100
            share = f"{abs(pct) if abs(pct) < 0.5 else pct:.0f} %"
        print(f"| {label} | " + " | ".join(cells) + f" | {k:.2f} | {k2:.2f} | {expected:.0f} | {fit} | {share} |")
    svg(data, a.out)
    print(f"\nwrote {os.path.relpath(a.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
