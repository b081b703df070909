"""The Python module against independent numbers (the paper, the literature) and the
command's own contract: the same objects as --json, SpecError / NumericalError with the
command's message and position, Ctrl-C between points."""

import math
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import hb

ROOT = Path(__file__).resolve().parents[3]
EX = ROOT / "examples"


def test_solve_reproduces_the_papers_sleigh():
    r = hb.solve(str(EX / "sleigh.toml"), harmonics=2)
    assert r["converged"] and r["system"] == "sleigh"
    u, w = r["states"]["u"], r["states"]["w"]
    # Fedonyuk, Tallapragada & Wang: (u_c, A_u, B_u, A_w, B_w) = (0.6341, 0.1103, 0.1071, 0.2069, -0.7689)
    (u2,) = u["harmonics"]
    (w1,) = w["harmonics"]
    assert u["mean"] == pytest.approx(0.6341, abs=6e-5)
    assert (u2["k"], w1["k"]) == (2, 1)
    assert u2["sin"] == pytest.approx(0.1103, abs=6e-5)
    assert u2["cos"] == pytest.approx(0.1071, abs=6e-5)
    assert w1["sin"] == pytest.approx(0.2069, abs=6e-5)
    assert w1["cos"] == pytest.approx(-0.7689, abs=6e-5)
    # The sampled orbit is a numpy array over one period; its extremes agree with the
    # command's refined min/max (computed in Rust between collocation samples).
    t, x = r["orbit"]["t"], r["orbit"]["u"]
    assert isinstance(x, np.ndarray) and x.shape == t.shape
    assert t[-1] < 2 * math.pi
    assert x.max() == pytest.approx(u["max"], abs=1e-4)
    assert x.min() == pytest.approx(u["min"], abs=1e-4)


def test_toml_text_and_overrides():
    text = (EX / "van-der-pol.toml").read_text()
    r = hb.solve(text, harmonics=25, set={"mu": 1.0})
    # Van der Pol at mu = 1: period 6.6632868593 (literature).
    assert r["period"] == pytest.approx(6.6632868593, rel=1e-8)
    assert r["parameters"]["mu"] == 1.0


def test_auto_harmonics_and_warnings():
    # At mu = 3 the cycle needs more than a few harmonics: auto raises H until the tail meets
    # 1e-8, and the period is the literature's 8.85909 (Van der Pol, mu = 3).
    r = hb.solve(str(EX / "van-der-pol.toml"), harmonics="auto", set={"mu": 3.0})
    assert r["tail"] <= 1e-8 and r["warnings"] == []
    assert r["period"] == pytest.approx(8.85909, rel=2e-6)
    # A fixed H = 5 leaves the tail large, and says so.
    r = hb.solve(str(EX / "van-der-pol.toml"), harmonics=5, set={"mu": 3.0})
    assert r["tail"] > 1e-8
    assert any("under-resolved" in w for w in r["warnings"])


def test_continuation_returns_the_branch_as_arrays():
    r = hb.continuation(str(EX / "duffing-frc.toml"))
    b = r["branch"]
    assert len(b["parameter"]) == len(r["points"]) > 10
    assert b["stable"].dtype == bool
    assert b["x_amplitude"][0] == r["points"][0]["states"]["x"]["amplitude"]
    kinds = {e["kind"] for e in r["events"]}
    assert "fold" in kinds
    # A fold is a turning point of the parameter along the branch.
    fold = next(e for e in r["events"] if e["kind"] == "fold")
    i = fold["point"]
    d = np.diff(b["parameter"])
    assert np.sign(d[max(i - 3, 0)]) != np.sign(d[min(i + 3, len(d) - 1)])


def test_target_simulate_and_sweep():
    r = hb.target(str(EX / "sleigh.toml"), harmonics=2, free="A", output="v_net", value=0.2)
    assert r["target"]["reached"] == pytest.approx(0.2, abs=1e-10)
    # The paper's torque for v_net = 0.2 is |A| = 1.1403.
    assert abs(r["target"]["value"]) == pytest.approx(1.1403, abs=1e-4)
    s = hb.simulate(str(EX / "sleigh.toml"), periods=100)
    # The simulated net speed agrees with HB at H = 2 to the paper's e_v (about 3e-4).
    assert s["outputs"]["v_net"] == pytest.approx(0.5403, abs=1e-3)
    m = hb.sweep(str(EX / "sleigh-map.toml"))
    v = m["grid"]["v_net"]
    assert v.shape == (len(m["grid"]["rows"]), len(m["grid"]["columns"]))
    assert np.isfinite(v).all()


def test_bad_input_raises_spec_error_with_the_position():
    text = '[system]\nbuiltin = "sleigh"\n[harmonics]\nmax = 0\n'
    with pytest.raises(hb.SpecError) as e:
        hb.solve(text)
    assert (e.value.line, e.value.column) == (4, 7)
    assert "must be between 1 and 100000, got 0" in str(e.value)
    assert isinstance(e.value, ValueError)
    with pytest.raises(hb.SpecError):
        hb.solve(str(EX / "sleigh.toml"), set={"Q": 1.0})
    with pytest.raises(hb.SpecError):
        hb.solve("no-such-file.toml")


def test_numerical_failure_raises_with_what_was_computed():
    with pytest.raises(hb.NumericalError) as e:
        hb.target(str(EX / "sleigh-target.toml"), value=5)
    assert "out of reach" in str(e.value)
    assert e.value.result is not None and e.value.result["converged"] is False


def test_ctrl_c_interrupts_a_long_continuation(tmp_path):
    # A branch that cannot finish before the signal on any machine: 4,000 points of steps
    # 1e-4 at H = 61 (each point a Newton solve of 124 unknowns and its stability), so
    # seconds at the least; the signal lands after 0.3 s, the polling every 50 ms sees it and
    # the run stops after the current point. What is asserted does not depend on the speed:
    # the run was interrupted (KeyboardInterrupt) well before it could have ended.
    text = (EX / "van-der-pol.toml").read_text()
    text = text.replace("to = 5.0", "to = 5.0\nstep = 1e-4\nmax_step = 1e-4\nmax_points = 4000")
    spec = tmp_path / "long.toml"
    spec.write_text(text)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        hb.continuation(str(spec), harmonics=61)
    interrupted_after = time.monotonic() - start
    # The module is usable afterwards (the flag was reset): the shipped branch runs whole.
    start = time.monotonic()
    full = hb.continuation(str(EX / "van-der-pol.toml"), harmonics=61)
    assert full["end"]["reason"] == "reached_end", full["end"]
    # 4,000 points cost far more than the 17 of the whole shipped branch.
    assert interrupted_after < 0.3 + 40 * (time.monotonic() - start) + 1.0


def test_modes_start_from_the_linear_mode():
    # The two-dof example's first linear mode: M = I, K = [[2, -1], [-1, 2]] (no cubic at
    # small amplitude) has omega = 1 exactly; its Rayleigh damping 0.02 K gives the modal
    # damping ratio 0.02 * omega^2 / (2 omega) = 0.01 there.
    r = hb.modes(str(EX / "two-dof-cubic.toml"))
    b = r["backbone"]
    assert r["mode"] == 1
    assert b["frequency"][0] == pytest.approx(1.0, abs=1e-4)
    assert b["damping"][0] == pytest.approx(0.01, abs=1e-4)
    # The cubic springs harden the mode: the frequency grows with the amplitude.
    assert b["frequency"][-1] > b["frequency"][0]
