"""singular: robot arms in and through kinematic singularities, from Python.

Thin bindings over the Rust workspace: the same model, kinematics, singularity analysis,
controllers, engines, reports and error messages as the ``singular`` command line. Arrays are
float64 numpy arrays; a state ``q`` has shape ``(n,)``, or ``(N, n)`` for N states at once.

    >>> import singular
    >>> robot = singular.Robot.from_urdf("robots/ntu_6dof.urdf")
    >>> J = robot.jacobian(np.zeros(robot.dof))        # (6, n), linear rows first
    >>> a = singular.analyze(robot, np.zeros(robot.dof))
    >>> a.region, a.sigma_min_scaled

Errors: ``ModelError`` (a robot file or option), ``ScenarioError`` (a scenario, controller,
goal or run), both subclasses of ``ValueError``, carry the command line's one-line message; an
array of the wrong shape or dtype is a ``ValueError`` naming the argument.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _singular
from ._singular import (  # noqa: F401  (re-exported)
    ControlStack,
    IdealEnv,
    ModelError,
    Robot,
    Scenario,
    ScenarioError,
    __version__,
)

__all__ = [
    "Analysis",
    "CompareResult",
    "ControlStack",
    "IdealEnv",
    "ModelError",
    "Robot",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Trace",
    "analyze",
    "compare",
    "run",
    "suite",
]


@dataclass(frozen=True)
class Analysis:
    """One state's kinematics, dynamics and singularity analysis (``singular analyze --json``).

    ``as_dict()`` is the command line's JSON object field for field; the attributes below name
    its parts (``sigma`` is ``singular_values``, ``region`` is ``classification["kind"]``), and
    ``U`` (m, m), ``V`` (n, n) are the full SVD of the raw Jacobian's task rows (columns,
    ``J = U diag(sigma) V^T``; the columns of ``V`` past the rank span the null space).
    """

    json: Dict[str, Any] = field(repr=False)
    U: np.ndarray = field(repr=False)
    V: np.ndarray = field(repr=False)

    def as_dict(self) -> Dict[str, Any]:
        """The ``analyze --json`` object."""
        return self.json

    def __getattr__(self, name: str) -> Any:
        # every JSON key is an attribute (jacobian, mass_matrix, condition_number, ...)
        try:
            return self.__dict__["json"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def sigma(self) -> np.ndarray:
        """Singular values of the raw task Jacobian, descending."""
        return np.asarray(self.json["singular_values"], dtype=np.float64)

    @property
    def sigma_scaled(self) -> np.ndarray:
        """Singular values of the scaled Jacobian ``W J`` (``W = diag(1/L,1/L,1/L,1,1,1)``)."""
        return np.asarray(self.json["scaled_singular_values"], dtype=np.float64)

    @property
    def rank(self) -> int:
        """Numerical rank."""
        return int(self.json["rank"])

    @property
    def region(self) -> str:
        """``"regular"``, ``"near_singular"`` or ``"singular"``."""
        return self.json["classification"]["kind"]

    @property
    def classification(self) -> Dict[str, Any]:
        """``kind``, ``singularity`` (``"boundary"``/``"internal"``/None), ``factors``,
        ``det_factors``, ``boundary_indicator``."""
        return self.json["classification"]

    @property
    def controllability(self) -> Optional[str]:
        """``"type1"``, ``"type2"``, ``"degenerate"``, or None in a regular region."""
        return self.json["controllability"]

    def __repr__(self) -> str:
        return (
            f"Analysis(robot={self.json['robot']!r}, rank={self.rank}, region={self.region!r}, "
            f"sigma_min_scaled={self.json['sigma_min_scaled']:.6g}, "
            f"controllability={self.controllability!r})"
        )


def analyze(
    robot: Robot,
    q: np.ndarray,
    task: str = "full",
    qd: Optional[np.ndarray] = None,
) -> Analysis:
    """Analyzes state ``q (n,)`` (with velocities ``qd (n,)``, default zeros) of ``robot`` for
    the task rows ``task`` (``"full"`` or ``"planar"``), as ``singular analyze --json``."""
    report, U, V = _singular.analyze_json(robot, q, qd, task)
    return Analysis(report, U, V)


@dataclass(frozen=True)
class Trace:
    """The per-step trace of one run, numpy arrays over the S control steps.

    ``t (S,)``; ``q, qd (S, n)`` the state the controller saw; ``tau (S, n)`` the command (joint
    torques, or joint velocities for velocity controllers); ``tip_position (S, 3)``,
    ``tip_rotation (S, 3, 3)`` (world); ``position_error (S, 3)`` (m), ``orientation_error
    (S, 3)`` (rad), world frame; ``sigma_min (S,)`` the scaled σ_min; ``status (S,)`` uint8
    status codes (``ControlStack.status_code``); ``in_singular_region``, ``handling`` (S,) bool.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    tip_position: np.ndarray
    tip_rotation: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    sigma_min: np.ndarray
    status: np.ndarray
    in_singular_region: np.ndarray
    handling: np.ndarray

    def __repr__(self) -> str:
        return f"Trace(steps={len(self.t)}, dof={self.q.shape[1] if self.q.ndim == 2 else 0})"


@dataclass(frozen=True)
class RunResult:
    """``summary``: the ``singular run --json`` object (``summary["controllers"][0]`` holds the
    metrics); ``trace``: the run's :class:`Trace`."""

    summary: Dict[str, Any]
    trace: Trace

    @property
    def metrics(self) -> Dict[str, Any]:
        """The run's metrics (``summary["controllers"][0]``)."""
        return self.summary["controllers"][0]


@dataclass(frozen=True)
class CompareResult:
    """``summary``: the ``singular compare --json`` object; ``traces``: label -> :class:`Trace`."""

    summary: Dict[str, Any]
    traces: Dict[str, Trace]


PathArg = Union[str, "PathLike[str]"]


def run(
    scenario: Scenario,
    controller: Optional[str] = None,
    record: Optional[PathArg] = None,
    ignore_free_space: bool = False,
) -> RunResult:
    """Runs controller ``controller`` (default: the scenario's first) of ``scenario``, as
    ``singular run --json`` does, recording an MCAP to ``record`` if given (default: none).

    The GIL is released during the run. Ctrl-C stops it at the next step, finishes the
    recording (readable) and raises ``KeyboardInterrupt``.
    """
    summary, trace = _singular.run(scenario, controller, record, ignore_free_space)
    return RunResult(summary, Trace(**trace))


def compare(
    scenario: Scenario,
    controllers: Optional[Sequence[str]] = None,
    record: Optional[PathArg] = None,
    plots: Optional[PathArg] = None,
) -> CompareResult:
    """Runs ``controllers`` (default: all) of ``scenario`` in parallel, as ``singular compare
    --json``; ``record``: a directory for one MCAP each; ``plots``: a directory for the
    figures and report.md."""
    labels: Optional[List[str]] = None if controllers is None else list(controllers)
    summary, traces = _singular.compare(scenario, labels, record, plots)
    return CompareResult(summary, {k: Trace(**v) for k, v in traces.items()})


def suite(
    seed: int,
    cases: int,
    out: Optional[PathArg] = None,
    families: Optional[Sequence[str]] = None,
    robots: Optional[PathArg] = None,
) -> Dict[str, Any]:
    """``singular suite --seed SEED --cases CASES --out OUT --families ...``: generates and runs
    the randomized benchmark (resuming results already in ``out``, default ``out/suite``),
    writes ``out/report`` and returns the report (``report/summary.json``) as a dict.
    ``robots``: the robots directory (default ``robots``, relative to the working directory)."""
    fams: Optional[List[str]] = None if families is None else list(families)
    return _singular.suite(seed, cases, out, fams, robots)
