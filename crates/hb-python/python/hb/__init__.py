"""Harmonic balance from Python: the ``hb`` command's results as dictionaries.

Each function takes a spec, as a path to a TOML file or as the TOML text itself, plus
``harmonics=`` (``--harmonics``: an integer or ``"auto"``) and ``set={name: value}`` (``--set``), runs the same code as
the ``hb`` command and returns the object ``hb COMMAND SPEC --json`` prints, as a dict. Sampled
quantities are added as numpy arrays: ``"orbit"`` (one period of every state, from the
coefficients) for ``solve`` and ``target``, ``"branch"`` (one array per column of the branch)
for ``continuation`` and ``"grid"`` for ``sweep``.

Bad input raises :class:`SpecError` (the command's exit 2: the message names the file, line
and column, also in ``.file``, ``.line``, ``.column``); a numerical failure raises
:class:`NumericalError` (exit 1) whose ``.result`` holds what was computed. Ctrl-C interrupts
a long call between points (KeyboardInterrupt).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from typing import Any, Mapping, Optional

import numpy as np

from . import _hb

__all__ = [
    "solve",
    "continuation",
    "target",
    "simulate",
    "sweep",
    "modes",
    "SpecError",
    "NumericalError",
]

ORBIT_SAMPLES = 256


class HbError(Exception):
    """A failed hb call: ``.message`` as the command prints it."""

    def __init__(self, message: str, result: Optional[dict] = None):
        super().__init__(message)
        self.message = message
        self.result = result


class SpecError(HbError, ValueError):
    """Bad input (the command's exit 2): ``.file``, ``.line``, ``.column`` where known."""

    def __init__(self, message: str, location=None):
        super().__init__(message)
        self.file, self.line, self.column = location if location else (None, None, None)


class NumericalError(HbError, RuntimeError):
    """A numerical failure on acceptable input (exit 1): ``.result`` is what was computed."""


def _run(command: str, spec: str, harmonics, set, extra=()) -> dict:
    with tempfile.TemporaryDirectory(prefix="hb-") as tmp:
        path = spec
        if not os.path.exists(spec):
            if "\n" not in spec and "=" not in spec:
                raise SpecError(f"cannot read `{spec}`: no such file (nor is it TOML text)")
            path = os.path.join(tmp, "spec.toml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(spec)
        out = os.path.join(tmp, "result.json")
        args = [command, path, "--out", out]
        if harmonics is not None:
            # An integer H, or "auto" (raised until the orbit is resolved).
            count = "auto" if harmonics == "auto" else str(int(harmonics))
            args += ["--harmonics", count]
        for name, value in (set or {}).items():
            args += ["--set", f"{name}={float(value)!r}"]
        args += list(extra)
        code, message, location = _hb.run(args)
        result = None
        if os.path.exists(out):
            with open(out, encoding="utf-8") as f:
                result = json.load(f)
    if code == 0:
        return result
    if code == 130:
        raise KeyboardInterrupt(message)
    if code == 2:
        raise SpecError(message, location)
    raise NumericalError(message, result)


def _orbit(result: dict) -> dict:
    """One period of every state, sampled from the coefficients (the convention
    x(t) = mean + sum_k cos_k cos(k w t) + sin_k sin(k w t))."""
    omega = result["frequency"]
    t = np.linspace(0.0, 2.0 * math.pi / omega, ORBIT_SAMPLES, endpoint=False)
    orbit = {"t": t}
    for name, s in result["states"].items():
        x = np.full_like(t, s["mean"])
        for h in s["harmonics"]:
            x += h["cos"] * np.cos(h["k"] * omega * t) + h["sin"] * np.sin(h["k"] * omega * t)
        orbit[name] = x
    return orbit


def _with_orbit(result: dict) -> dict:
    result["orbit"] = _orbit(result)
    return result


def solve(spec: str, harmonics: Optional[int] = None, set: Optional[Mapping[str, float]] = None) -> dict:
    """``hb solve``: one periodic solution, with ``"orbit"`` sampled over one period."""
    return _with_orbit(_run("solve", spec, harmonics, set))


def target(
    spec: str,
    harmonics: Optional[int] = None,
    set: Optional[Mapping[str, float]] = None,
    free=None,
    output=None,
    value=None,
) -> dict:
    """``hb target``: free parameters for wanted outputs (``free``/``output``/``value`` as
    the flags, one item or lists), with ``"orbit"``."""
    extra = []
    for flag, items in (("--free", free), ("--output", output), ("--value", value)):
        if items is None:
            continue
        for item in items if isinstance(items, (list, tuple)) else [items]:
            extra += [flag, str(item)]
    return _with_orbit(_run("target", spec, harmonics, set, extra))


def continuation(spec: str, harmonics: Optional[int] = None, set: Optional[Mapping[str, float]] = None) -> dict:
    """``hb continue``: a branch in the ``[continuation]`` parameter. ``"branch"`` holds one
    numpy array per column: ``parameter``, ``frequency``, ``stable``, and per state
    ``NAME_mean``, ``NAME_min``, ``NAME_max``, ``NAME_amplitude``, then the outputs."""
    result = _run("continue", spec, harmonics, set)
    points = result["points"]
    branch: dict[str, Any] = {
        "parameter": np.array([p["parameter"] for p in points]),
        "frequency": np.array([p["frequency"] for p in points]),
        "stable": np.array([bool(p["stable"]) for p in points]),
    }
    if points:
        for name in points[0]["states"]:
            for key in ("mean", "min", "max", "amplitude"):
                branch[f"{name}_{key}"] = np.array([p["states"][name][key] for p in points])
        for name in points[0]["outputs"]:
            branch[name] = np.array([p["outputs"][name] for p in points])
    result["branch"] = branch
    return result


def simulate(spec: str, harmonics: Optional[int] = None, set: Optional[Mapping[str, float]] = None, periods: Optional[int] = None) -> dict:
    """``hb simulate``: time integration and the measures of the last period."""
    extra = ["--periods", str(int(periods))] if periods is not None else []
    return _run("simulate", spec, harmonics, set, extra)


def sweep(spec: str, harmonics: Optional[int] = None, set: Optional[Mapping[str, float]] = None) -> dict:
    """``hb sweep``: a control map. ``"grid"`` holds the row and column parameter values and,
    per output, a (rows, columns) numpy array (NaN where Newton did not converge)."""
    result = _run("sweep", spec, harmonics, set)
    rows = np.array(result["rows"]["values"])
    cols = result.get("columns")
    cols = np.array(cols["values"]) if cols else np.array([0.0])
    grid: dict[str, Any] = {"rows": rows, "columns": cols}
    for name in result["outputs"]:
        values = np.full((len(rows), len(cols)), np.nan)
        for p in result["points"]:
            v = (p["outputs"] or {}).get(name)
            if v is not None:
                values[p["row"], p["col"]] = v
        grid[name] = values
    result["grid"] = grid
    return result


def modes(spec: str, harmonics: Optional[int] = None, set: Optional[Mapping[str, float]] = None) -> dict:
    """``hb modes``: a nonlinear mode of a structure (the spec's ``[modes]``). ``"backbone"``
    holds numpy arrays ``frequency``, ``damping`` and ``energy`` over the points."""
    result = _run("modes", spec, harmonics, set)
    points = result["points"]
    result["backbone"] = {
        key: np.array([np.nan if p[key] is None else p[key] for p in points])
        for key in ("frequency", "damping", "energy")
    }
    return result
