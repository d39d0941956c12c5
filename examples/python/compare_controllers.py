"""Runs a scenario under all its controllers with the `singular` Python package and saves a
figure of the position error, the orientation error and the scaled σ_min of each.

    pip install ./python matplotlib
    python examples/python/compare_controllers.py [SCENARIO] [OUT.png]

Defaults: scenarios/type2_boundary.toml and out/compare_controllers.png.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import singular  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    scenario = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "scenarios/type2_boundary.toml"
    out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("out/compare_controllers.png")
    sc = singular.Scenario.load(scenario)
    result = singular.compare(sc)
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    for label, tr in result.traces.items():
        axes[0].plot(tr.t, 1e3 * np.linalg.norm(tr.position_error, axis=1), label=label)
        axes[1].plot(tr.t, np.linalg.norm(tr.orientation_error, axis=1), label=label)
        axes[2].plot(tr.t, tr.sigma_min, label=label)
    axes[0].set_ylabel("position error (mm)")
    axes[1].set_ylabel("orientation error (rad)")
    axes[2].set_ylabel("scaled σ_min")
    axes[2].set_xlabel("t (s)")
    axes[0].set_title(f"{sc.name} ({sc.engine} engine)")
    axes[0].legend()
    for c in result.summary["controllers"]:
        print(f"{c['controller']:<18} rms position error {1e3 * c['rms_position_error']:8.3f} mm"
              f"   min σ̃ {c['min_sigma']:.4f}   final {c['final_status']}")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
