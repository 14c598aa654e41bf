"""recruit from Python: models, motion tables, inverse dynamics, muscle paths, solving setups
and batches of trials.

The science is done by the Rust library (the ``recruit`` crate) through the extension module
``recruit._recruit``; this package turns its results into NumPy arrays and pandas DataFrames.
The interpreter lock is released while Rust works, so threads (and Dask or Ray workers) run
side by side. Errors are :class:`RecruitError` with the message ``recruit`` prints on the
command line.

>>> import recruit
>>> result = recruit.solve("problems/setup5.toml", criterion="linear")
>>> result.muscle_forces.max().round(1)      # doctest: +SKIP
>>> result.summary["frames_solved"]         # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np
import pandas as pd

from . import _recruit
from ._recruit import RecruitError

__all__ = [
    "Model",
    "RecruitError",
    "SolveResult",
    "batch",
    "batch_merge",
    "read_batch_summary",
    "read_motion",
    "solve",
    "__version__",
]

__version__: str = _recruit.version()

PathLike = Union[str, "os.PathLike[str]"]

#: The tables of a solved setup, as ``recruit solve`` writes them (``<name>.csv``).
TABLES = (
    "muscle_forces",
    "activities",
    "actuators",
    "generalized_forces",
    "reactions",
    "recruitment",
)


def _floats(b: bytes, rows: int) -> np.ndarray:
    """Row-major native float64 bytes from the extension as a (rows, -1) array."""
    a = np.frombuffer(b, dtype=np.float64)
    return a.reshape(rows, -1) if rows else a.reshape(0, 0)


def _frame(names: Sequence[str], time: bytes, values: bytes) -> pd.DataFrame:
    t = np.frombuffer(time, dtype=np.float64)
    data = _floats(values, len(t)).reshape(len(t), len(names))
    return pd.DataFrame(
        data.copy(), index=pd.Index(t.copy(), name="time"), columns=list(names)
    )


def _states(a: Any, n: int, what: str) -> tuple[np.ndarray, bool]:
    """``a`` as a C-contiguous float64 (frames, n) array, and whether it was one state (1-D)."""
    x = np.ascontiguousarray(a, dtype=np.float64)
    single = x.ndim == 1
    if single:
        x = x.reshape(1, -1)
    if x.ndim != 2 or x.shape[1] != n:
        raise ValueError(
            f"{what}: shape {np.shape(a)}, expected (frames, {n}) or ({n},) (one value per coordinate)"
        )
    return x, single


class Model:
    """A musculoskeletal model (immutable), read from a recruit ``.toml`` or OpenSim ``.osim``.

    Coordinates are SI with angles in radians; moment arms are ``r = -dL/dq``.
    """

    __slots__ = ("_m",)

    def __init__(self, inner: _recruit.Model) -> None:
        self._m = inner

    @classmethod
    def from_file(cls, path: PathLike) -> "Model":
        """Reads a model file (``.toml`` or ``.osim``)."""
        return cls(_recruit.Model.from_file(os.fspath(path)))

    @property
    def name(self) -> str:
        return self._m.name

    @property
    def coordinates(self) -> list[str]:
        """Generalized coordinate names, in the model's order (the columns of q, u, udot)."""
        return self._m.coordinates

    @property
    def muscles(self) -> list[str]:
        return self._m.muscles

    @property
    def bodies(self) -> list[str]:
        """Body names, ground first."""
        return self._m.bodies

    @property
    def actuators(self) -> list[str]:
        return self._m.actuators

    @property
    def warnings(self) -> list[str]:
        """What the reader left out or changed (for ``.osim`` files)."""
        return self._m.warnings

    def __repr__(self) -> str:
        return (
            f"<recruit.Model {self.name!r}: {len(self.coordinates)} coordinates, "
            f"{len(self.muscles)} muscles>"
        )

    def inverse_dynamics(
        self,
        q: Any,
        u: Any,
        udot: Any,
        loads: Optional[Mapping[str, Any]] = None,
    ) -> np.ndarray:
        """Generalized forces ``tau = M(q) udot + b(q, u) - sum J^T f_ext`` (N m or N, OpenSim
        signs) by recursive Newton-Euler with gravity.

        ``q``, ``u``, ``udot``: arrays (frames, coordinates) or one state (coordinates,).
        ``loads``: per loaded body name, an array (frames, 9) or (9,): force (N), application
        point (m) and free torque (N m), all in ground axes.
        Returns an array of the same shape as ``q``.
        """
        n = len(self.coordinates)
        qq, single = _states(q, n, "q")
        uu, _ = _states(u, n, "u")
        aa, _ = _states(udot, n, "udot")
        frames = qq.shape[0]
        if uu.shape != qq.shape or aa.shape != qq.shape:
            raise ValueError(
                f"q, u, udot: shapes {qq.shape}, {uu.shape}, {aa.shape} differ"
            )
        given = []
        for body, value in (loads or {}).items():
            v = np.ascontiguousarray(value, dtype=np.float64)
            if v.ndim == 1:
                v = np.broadcast_to(v, (frames, v.shape[0]))
            if v.shape != (frames, 9):
                raise ValueError(
                    f"loads[{body!r}]: shape {np.shape(value)}, expected ({frames}, 9): force, point, torque in ground"
                )
            given.append((body, np.ascontiguousarray(v).tobytes()))
        tau = self._m.inverse_dynamics(
            frames, qq.tobytes(), uu.tobytes(), aa.tobytes(), given
        )
        out = _floats(tau, frames).reshape(frames, n).copy()
        return out[0] if single else out

    def paths(self, q: Any) -> tuple[np.ndarray, np.ndarray]:
        """Musculotendon lengths (frames, muscles) in m and moment arms ``r = -dL/dq``
        (frames, coordinates, muscles) at positions ``q`` (frames, coordinates) or one
        position (coordinates,), for which the frame axis is left out."""
        n, nm = len(self.coordinates), len(self.muscles)
        qq, single = _states(q, n, "q")
        frames = qq.shape[0]
        lengths, arms = self._m.paths(frames, qq.tobytes())
        lengths = np.frombuffer(lengths, dtype=np.float64).reshape(frames, nm).copy()
        arms = np.frombuffer(arms, dtype=np.float64).reshape(frames, n, nm).copy()
        return (lengths[0], arms[0]) if single else (lengths, arms)


def read_motion(path: PathLike) -> pd.DataFrame:
    """Reads a motion table (OpenSim ``.mot``/``.sto`` or CSV) as a DataFrame indexed by time,
    with the values as they are in the file (``df.attrs["in_degrees"]`` says whether the header
    declared degrees: True, False, or None when it does not say)."""
    names, time, values, in_degrees = _recruit.read_motion(os.fspath(path))
    df = _frame(names, time, values)
    df.attrs["in_degrees"] = in_degrees
    df.attrs["source"] = os.fspath(path)
    return df


# Keyword shortcuts, as the command line's options (``--model F`` is ``--set model.file=F``).
_SHORTCUTS = {
    "model": "model.file",
    "motion": "motion.file",
    "grf": "loads.grf",
    "external_loads": "loads.external_loads",
    "phase": "window.phase",
    "side": "window.side",
}


_PATH_KEYS = ("model.file", "motion.file", "loads.grf", "loads.external_loads")


def _override_value(v: Any) -> str:
    """A Python value as the override text the library reads as TOML (bare words are
    strings; a path is always a string)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, os.PathLike):
        return json.dumps(os.fspath(v))
    if isinstance(v, (list, tuple)):
        return json.dumps([os.fspath(x) if isinstance(x, os.PathLike) else x for x in v])
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _overrides(overrides: Mapping[str, Any]) -> list[tuple[str, str]]:
    """Keyword overrides as (dotted setup key, text) pairs, in the order they apply:
    ``recruitment__criterion`` and ``**{"recruitment.criterion": ...}`` are the same key;
    ``window=(start, end)`` sets ``window.start`` and ``window.end``; ``criterion`` and
    ``samples`` are the command line's ``--criterion`` and ``--samples``."""
    out: list[tuple[str, str]] = []
    for k, v in overrides.items():
        if k == "window" and isinstance(v, (list, tuple)):
            if len(v) != 2:
                raise ValueError(f"window={v!r}: expected (start, end) in seconds")
            out += [("window.start", repr(float(v[0]))), ("window.end", repr(float(v[1])))]
            continue
        key = _SHORTCUTS.get(k, k.replace("__", "."))
        if key in _PATH_KEYS:
            # A path is a string whatever it looks like (a file named 2024 stays a name).
            out.append((key, json.dumps(os.fspath(v) if isinstance(v, os.PathLike) else str(v))))
        else:
            out.append((key, _override_value(v)))
    return out


class SolveResult:
    """A solved setup: the tables ``recruit solve`` writes, as DataFrames indexed by time (the
    same numbers, bit for bit), and the summary as a dict."""

    def __init__(self, inner: _recruit.SolveResult) -> None:
        self._r = inner
        self._cache: dict[str, pd.DataFrame] = {}
        self._summary: Optional[dict[str, Any]] = None

    def table(self, name: str) -> pd.DataFrame:
        """One of :data:`TABLES`, or the kinematics at the samples: ``q``, ``u``, ``udot``."""
        if name not in self._cache:
            self._cache[name] = _frame(*self._r.table(name))
        return self._cache[name].copy()

    @property
    def name(self) -> str:
        return self._r.name

    @property
    def muscle_forces(self) -> pd.DataFrame:
        """Muscle tensions along their paths, N (frames × muscles)."""
        return self.table("muscle_forces")

    @property
    def activities(self) -> pd.DataFrame:
        """Muscle activities (dimensionless; > 1 only in overloaded frames)."""
        return self.table("activities")

    @property
    def actuators(self) -> pd.DataFrame:
        """Reserve and residual actuator outputs (N m or N), OpenSim signs."""
        return self.table("actuators")

    @property
    def generalized_forces(self) -> pd.DataFrame:
        """Inverse-dynamics generalized forces at the samples (N m or N)."""
        return self.table("generalized_forces")

    @property
    def reactions(self) -> pd.DataFrame:
        """Joint reactions: ``<joint>_<fx|fy|fz|mx|my|mz>``, parent on child, child axes."""
        return self.table("reactions")

    @property
    def recruitment(self) -> pd.DataFrame:
        """Per-frame solver diagnostics (``recruitment.csv``)."""
        return self.table("recruitment")

    @property
    def q(self) -> pd.DataFrame:
        """Positions at the samples (rad or m), as the solve used them."""
        return self.table("q")

    @property
    def u(self) -> pd.DataFrame:
        return self.table("u")

    @property
    def udot(self) -> pd.DataFrame:
        return self.table("udot")

    @property
    def summary(self) -> dict[str, Any]:
        """``summary.json`` as a dict (criterion, peaks, frame counts, residuals, timing)."""
        if self._summary is None:
            self._summary = json.loads(self._r.summary_json())
        return json.loads(json.dumps(self._summary))

    @property
    def warnings(self) -> list[str]:
        return self._r.warnings

    def write(
        self, out: PathLike, plots: Optional[bool] = None, sto: Optional[bool] = None
    ) -> list[str]:
        """Writes the run into the folder ``out`` as ``recruit solve --out`` does (the folder
        must be new, empty, or an earlier run's); returns the files written."""
        return [os.fspath(p) for p in self._r.write(os.fspath(out), plots, sto)]

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<recruit.SolveResult {self.name!r}: {s['samples']} samples, criterion "
            f"{s['criterion']}, {s['frames_solved']} solved / {s['frames_failed']} failed>"
        )


def solve(setup: PathLike, **overrides: Any) -> SolveResult:
    """Solves a setup file as ``recruit solve`` does, with ``overrides`` of its keys, read
    and validated as the same keys in the file (``recruit solve --set``):

    - any key in dotted form: ``**{"recruitment.criterion": "linear", "window.side": "left"}``,
      or with ``__`` for the dot: ``recruitment__criterion="linear"``;
    - the command line's options: ``model=``, ``motion=``, ``grf=``, ``external_loads=``
      (paths relative to the current folder), ``window=(start, end)``, ``phase=``, ``side=``,
      ``criterion=`` (spelt as ``--criterion``, e.g. ``"polynomial power=3"``), ``samples=``.

    Raises :class:`RecruitError` with the command line's message when the setup, an
    override or an input cannot be used (an override's message names ``recruit.solve`` where
    the command line names ``--set``)."""
    return SolveResult(_recruit.solve(os.fspath(setup), _overrides(overrides)))


from .batching import batch, merge as batch_merge, read_summary as read_batch_summary  # noqa: E402
