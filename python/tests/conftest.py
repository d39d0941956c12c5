"""Shared fixtures of the Python package's tests: the repository root, the command line (built
on first use) and the example-robot-data share directory of this interpreter's environment."""
import os
import subprocess
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "robots"
SHIPPED = [
    "ntu_arm/ntu_arm.urdf",
    "ntu_arm/ntu_arm_ideal.urdf",
    "planar_3r/planar_3r.urdf",
    "puma560/puma560.urdf",
]


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `singular` binary of this checkout (cargo builds it if needed)."""
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    subprocess.run(
        ["cargo", "build", "--quiet", "-p", "singular", "--bin", "singular"],
        cwd=ROOT,
        check=True,
    )
    return target / "debug" / "singular"


@pytest.fixture(scope="session")
def erd_share() -> Path:
    """`<site-packages>/cmeel.prefix/share` of the pip package example-robot-data."""
    share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"
    assert (share / "example-robot-data" / "robots").is_dir(), (
        f"example-robot-data is not installed in this environment ({share}): "
        "pip install -r tests/py/requirements.txt"
    )
    return share
