"""The SAM with massive pulleys (sam.core.pulleys) and its SymPy derivation."""

import dataclasses
import math
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import sam  # noqa: E402
from sam.analysis import symbolic_extensions as se  # noqa: E402
from sam.cli import main  # noqa: E402
from sam.core.pulleys import (  # noqa: E402
    PulleyParams,
    find_fixed_points,
    pulley_energy,
    reduced_energy,
    return_map,
    section_crossings,
    section_state,
    simulate_pulleys,
    simulate_pulleys_reference,
)

# The apparatus of Pujol et al. (2010).
APP = dict(m=0.118, M=0.35, I_p=6.85e-6, g=9.81)


# --- parameters -------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(m=0, M=1), "m"),
        (dict(m=1, M=-1), "M"),
        (dict(m=1, M=1, R=-0.1), "R"),
        (dict(m=1, M=1, R=0.1, I_p=-1), "I_p"),
        (dict(m=1, M=1, R=0.0, I_p=1e-6), "I_p"),
        (dict(m=1, M=1, g=0), "g"),
        (dict(m=float("nan"), M=1), "m"),
        (dict(m="heavy", M=1), "m"),
        (dict(m=1e-300, M=1e300), "m"),  # not "mu", which nobody gave
        (dict(m=1, M=1e300), "M"),
        (dict(m=1, M=1, R=1e300, I_p=1e-6), "R"),  # R**2 would overflow
        (dict(m=1, M=1, R=1e-300, I_p=1), "R"),  # R**2 would underflow to 0: 2 I_p / R**2 a division by zero
        (dict(m=1, M=1, R=0.1, I_p=1e300), "I_p"),
    ],
)
def test_bad_parameters_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        PulleyParams(**kwargs)


def test_params_frozen_and_derived():
    p = PulleyParams(m=0.118, M=0.35, R=0.025, I_p=6.85e-6)
    assert p.M_t == 0.35 + 0.118 + 2 * 6.85e-6 / 0.025**2
    assert p.mu == 0.35 / 0.118 and p.mu_t == p.M_t / 0.118
    assert PulleyParams(m=2.0, M=3.0).M_t == 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.R = 0.0


def test_simulate_rejects_bad_run_parameters():
    with pytest.raises(ValueError, match="^dt must"):
        simulate_pulleys(0.1, 0.3, R=0.01, theta0=1.0, dt=-1)
    with pytest.raises(ValueError, match="^kernel must"):
        simulate_pulleys(0.1, 0.3, theta0=1.0, kernel="fast")


# --- the R = 0 limit --------------------------------------------------------


@pytest.mark.parametrize("M, theta0, t_max", [(0.35, math.pi / 2, 20.0), (0.106, -math.pi / 2, 20.0), (2.5, 1.0, 5.0)])
def test_R0_is_bit_identical_to_sam_simulate(M, theta0, t_max):
    a = simulate_pulleys(0.118, M, R=0.0, theta0=theta0, g=9.81, t_max=t_max)
    b = sam.simulate(M / 0.118, theta0=theta0, g=9.81, t_max=t_max)
    assert a.method == "rk4-paper"
    assert a.status == b.status and a.t_end == b.t_end
    for k in ("t", "r", "rdot", "theta", "thetadot"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    # energy in J is m times the energy per unit mass of the pulley-less model
    np.testing.assert_allclose(a.energy(), 0.118 * b.energy(), rtol=1e-13)


def test_pulley_formula_at_R0_matches_the_pulleyless_equations():
    a = simulate_pulleys(0.118, 0.35, R=0.0, theta0=math.pi / 2, g=9.81, t_max=2.0, kernel="pulley")
    b = sam.simulate(0.35 / 0.118, theta0=math.pi / 2, g=9.81, t_max=2.0)
    assert a.method == "rk4-pulleys"
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-12)


def test_pulley_formula_converges_to_sam_as_R_goes_to_0():
    b = sam.simulate(0.35 / 0.118, theta0=math.pi / 2, g=9.81, t_max=2.0)
    errs = []
    for R in (1e-2, 1e-3, 1e-4, 1e-5):
        a = simulate_pulleys(0.118, 0.35, R=R, I_p=0.0, theta0=math.pi / 2, g=9.81, t_max=2.0)
        errs.append(np.max(np.abs(a.r - b.r)))
    errs = np.array(errs)
    assert np.all(np.diff(errs) < 0)
    # first order in R: each factor 10 in R gives a factor ~10 in the difference
    assert np.all((errs[:-1] / errs[1:] > 7) & (errs[:-1] / errs[1:] < 13))
    assert errs[-1] < 1e-3  # 1.4e-4 m at R = 1e-5 m over 2 s


# --- integration ------------------------------------------------------------


def test_energy_conserved_by_rk4_and_fourth_order():
    run = dict(R=0.025, theta0=math.pi / 2, t_max=20.0, **APP)
    a = simulate_pulleys(run.pop("m"), run.pop("M"), **run)
    assert a.status == "completed"
    assert a.energy_drift() < 1e-7  # measured 9e-10 at dt = 1e-3
    d1 = simulate_pulleys(0.118, 0.35, R=0.025, I_p=6.85e-6, g=9.81, theta0=math.pi / 2, t_max=5.0, dt=2e-3)
    d2 = simulate_pulleys(0.118, 0.35, R=0.025, I_p=6.85e-6, g=9.81, theta0=math.pi / 2, t_max=5.0, dt=1e-3)
    ratio = d1.energy_drift() / d2.energy_drift()
    assert 8 < ratio < 40  # 2^4 = 16 for a fourth-order method


def test_rk4_agrees_with_dop853_reference():
    kw = dict(R=0.05, I_p=6.85e-6, g=9.81, theta0=math.pi / 2, t_max=5.0)
    a = simulate_pulleys(0.118, 0.35, **kw)
    b = simulate_pulleys_reference(0.118, 0.35, **kw)
    assert a.status == b.status == "completed"
    assert b.energy_drift() < 1e-10
    np.testing.assert_allclose(a.state, b.state, atol=1e-7)


def test_singular_run_stops_at_threshold_and_keeps_points():
    p = PulleyParams(**APP, R=0.025)
    E = float(pulley_energy(np.array([1.0, 0.0, math.pi / 2, 0.0]), p))
    y = section_state(p, E, 1.0, 0.0)
    a = simulate_pulleys(
        0.118, 0.35, R=0.025, I_p=6.85e-6, g=9.81, r0=y[0], rdot0=y[1], theta0=y[2], thetadot0=y[3], t_max=5.0
    )
    assert a.status == "singular"
    assert a.r[-1] <= 0.01 * a.initial.r0 < a.r[-2]
    assert a.t_end == (len(a) - 1) * 0.001


def test_R_breaks_the_mirror_symmetry():
    for R, I_p, broken in ((0.0, 0.0, False), (0.025, 6.85e-6, True)):
        kw = dict(R=R, I_p=I_p, g=9.81, t_max=3.0)
        a = simulate_pulleys(0.118, 0.35, theta0=math.pi / 2, **kw)
        b = simulate_pulleys(0.118, 0.35, theta0=-math.pi / 2, **kw)
        diff = np.max(np.abs(a.r - b.r))
        assert (diff > 1e-2) if broken else (diff == 0.0)


def test_paper_figure_draws_a_pulley_trajectory():
    a = simulate_pulleys(0.118, 0.35, R=0.025, I_p=6.85e-6, theta0=math.pi / 2, t_max=2.0)
    fig = sam.paper_figure(a)
    try:
        x, y = fig.axes[0].get_lines()[0].get_data()
        assert np.array_equal(y, a.r)
    finally:
        plt.close(fig)


# --- symbolic versus numeric ------------------------------------------------


def test_symbolic_derivation_agrees_with_the_notes():
    assert all(se.is_zero(e) for e in se.pulley_notes_residuals())


def test_symbolic_rhs_equals_numeric_rhs_at_random_states():
    # |numeric - symbolic| <= 1e-10 max(1, |symbolic|) for r'' and theta'' at 200 random states
    assert se.pulley_rhs_max_error(200, seed=8) <= 1e-10


def test_symbolic_energy_equals_numeric_energy_at_random_states():
    rng = np.random.default_rng(8)
    n = 5  # states: r, m, M in (0.01, 3); rates normal (sd 3); theta in (-20, 20); R, I_p, g as the RHS check's
    draws = dict(
        r=rng.uniform(0.01, 3.0, n),
        rd=rng.normal(0, 3, n),
        th=rng.uniform(-20, 20, n),
        thd=rng.normal(0, 3, n),
        m=rng.uniform(0.01, 3.0, n),
        M=rng.uniform(0.01, 3.0, n),
        R=rng.uniform(0.001, 0.2, n),
        I_p=rng.uniform(0, 1e-3, n),
        g=rng.uniform(1, 20, n),
    )
    e = se.pulley_energy_function()
    for i in range(n):
        v = {k: float(a[i]) for k, a in draws.items()}
        e_sym = float(e.subs({se.state_symbols()[k]: x for k, x in v.items()}))
        params = PulleyParams(m=v["m"], M=v["M"], R=v["R"], I_p=v["I_p"], g=v["g"])
        e_num = float(pulley_energy(np.array([v["r"], v["rd"], v["th"], v["thd"]]), params))
        assert e_num == pytest.approx(e_sym, rel=1e-10, abs=1e-10)


# --- Poincare section -------------------------------------------------------


def _energy(p):
    return float(pulley_energy(np.array([1.0, 0.0, math.pi / 2, 0.0]), p))


def test_section_crossings_lie_on_their_energy_level():
    p = PulleyParams(**APP, R=0.025)
    E = _energy(p)
    s = section_crossings(p, [1.0, 0.0, math.pi / 2, 0.0], n_cross=40, t_max=500, winding="any")
    assert s["code"] == "done" and set(s["k"]) - {0} and 0 in set(s["k"])
    # crossings of theta = 2 pi k lie on the reduced-energy level E + 2 pi k g R M
    expect = E + 2 * math.pi * s["k"] * p.g * p.R * p.M
    np.testing.assert_allclose(reduced_energy(p, s["r"], s["p_r"], s["thetadot"]), expect, atol=1e-7)
    s0 = section_crossings(p, [1.0, 0.0, math.pi / 2, 0.0], n_cross=10, t_max=500)
    assert np.all(s0["k"] == 0)


def test_fixed_points_are_fixed_and_mirror_symmetric_at_R0():
    p = PulleyParams(m=0.118, M=0.35, g=9.81)
    E = _energy(p)
    fp = find_fixed_points(p, E, [(0.75, 0.88), (0.75, -0.88)])
    assert len(fp) == 2
    assert fp[0]["r"] == pytest.approx(fp[1]["r"], abs=1e-8)
    assert fp[0]["p_r"] == pytest.approx(-fp[1]["p_r"], abs=1e-8)
    for f in fp:
        r, pr, _ = return_map(p, E, f["r"], f["p_r"])
        assert abs(r - f["r"]) < 1e-9 and abs(pr - f["p_r"]) < 1e-9


def test_fixed_points_lose_the_mirror_symmetry_for_R_positive():
    p = PulleyParams(**APP, R=0.025)
    fp = find_fixed_points(p, _energy(p), [(0.67, 0.79), (0.72, -0.84)])
    assert len(fp) == 2
    assert abs(fp[0]["r"] - fp[1]["r"]) > 1e-2 and abs(fp[0]["p_r"] + fp[1]["p_r"]) > 1e-2


def test_section_state_rejects_points_off_the_energy_surface():
    p = PulleyParams(**APP, R=0.025)
    with pytest.raises(ValueError, match="not on the section"):
        section_state(p, _energy(p), 5.0, 0.0)


# --- command line -------------------------------------------------------------


def test_cli_runs_and_writes(tmp_path, capsys):
    out = tmp_path / "p.png"
    csv = tmp_path / "p.csv"
    machine = "--m 0.118 --M 0.35 --R 0.025 --I-p 6.85e-6 --theta0 90 --g 9.81 --t-max 2"
    rc = main(["pulleys", *machine.split(), "-o", str(out), "--csv", str(csv)])
    assert rc == 0 and out.stat().st_size > 0
    import pandas as pd  # the reader users read the CSV with (pinned in requirements.txt)

    df = pd.read_csv(csv, comment="#")
    assert list(df.columns) == ["t [s]", "r [m]", "rdot [m/s]", "theta [rad]", "thetadot [rad/s]"]
    assert df.shape == (2000, 5)
    ref = simulate_pulleys(0.118, 0.35, R=0.025, I_p=6.85e-6, theta0=math.radians(90), g=9.81, t_max=2.0)
    assert np.array_equal(df["r [m]"].to_numpy(), ref.r)  # 17 digits: exact round trip
    assert "Calculation was successful." in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, name",
    [
        (["--m", "0", "--M", "0.35", "--theta0", "90"], "--m"),
        (["--m", "0.1", "--M", "0.35", "--R", "-0.01", "--theta0", "90"], "--R"),
        (["--m", "0.1", "--M", "0.35", "--R", "0", "--I-p", "1e-6", "--theta0", "90"], "--I-p"),
        (["--m", "0.1", "--M", "0.35", "--theta0", "90", "--g", "-1"], "--g"),
        (["--m", "0.1", "--M", "0.35", "--theta0", "90", "--dt", "0"], "--dt: dt"),
    ],
)
def test_cli_bad_input_exits_2_naming_the_parameter(argv, name, cli_error):
    assert f"error: {name} must" in cli_error(main, ["pulleys", *argv])


@pytest.mark.parametrize(
    "argv, needles",
    [
        # R**2 overflowed (OverflowError) into a generic "too large" message that did not name --R
        (["--R", "1e300", "--I-p", "1e-6"], ["--R must be <= 1e+50 m", "allowed range: 0 or [1e-50, 1e+50] m"]),
        (["--R", "1e300"], ["--R must be <= 1e+50 m"]),
        # R**2 underflowed to 0: a ZeroDivisionError traceback
        (["--R", "1e-300", "--I-p", "1"], ["--R must be 0 or >= 1e-50 m"]),
        # blamed mu, which the user never gave
        (["--m", "1e-300", "--M", "1e300"], ["--m must be >= 1e-50 kg", "allowed range: [1e-50, 1e+50] kg"]),
        (["--M", "1e300"], ["--M must be <= 1e+50 kg"]),
        (["--R", "0.01", "--I-p", "1e300"], ["--I-p must be <= 1e+50 kg m^2"]),
    ],
)
def test_cli_huge_or_tiny_parameters_are_refused_at_the_door_naming_the_option(tmp_path, argv, needles):
    from doors_helpers import assert_refused, run_main, tree

    base = {"--m": "0.118", "--M": "0.35", "--theta0": "90", "--t-max": "20000"}  # a refusal comes before the run
    given = dict(zip(argv[::2], argv[1::2], strict=True))
    args = [x for k, v in {**base, **given}.items() for x in (k, v)]
    proc = run_main("-m", "sam", "pulleys", *args, "--csv", "d.csv", "-o", "f.png", cwd=tmp_path)  # in this process
    err = assert_refused(proc, *needles)
    assert not re.search(r"\bmu\b", err) and "too large for the computation" not in err
    assert proc.stdout == "" and tree(tmp_path) == set()


def test_symbolic_R0_limit_is_the_seed_papers_equations():
    s = se.state_symbols()
    lim = se.pulley_R0_limit()
    seed = se.seed_accelerations(s["M"] / s["m"])
    assert all(se.is_zero(a - b) for a, b in zip(lim, seed, strict=True))
    assert not se.is_zero(se.pulley_accelerations()["thdd"] - seed[1])  # R really enters


def test_rhs_max_error_helper_detects_a_wrong_rhs(monkeypatch):
    assert se.pulley_rhs_max_error(50) < 1e-10
    # the helper must be able to fail: perturb the symbolic side
    good = se.pulley_accel_numeric
    monkeypatch.setattr(se, "pulley_accel_numeric", lambda: lambda *a: tuple(1.001 * v for v in good()(*a)))
    assert se.pulley_rhs_max_error(50) > 1e-4


def test_overflow_or_singular_keeps_the_finite_points():
    # threshold 0: the orbit runs into the pulley; whatever ends it, the stored points are finite
    p = PulleyParams(**APP, R=0.025)
    y = section_state(p, _energy(p), 1.0, 0.0)
    a = simulate_pulleys(
        0.118,
        0.35,
        R=0.025,
        I_p=6.85e-6,
        g=9.81,
        r0=y[0],
        rdot0=y[1],
        theta0=y[2],
        thetadot0=y[3],
        t_max=5.0,
        threshold=0.0,
    )
    assert a.status in ("singular", "overflow") and a.t_end < 1.0
    assert np.all(np.isfinite(a.state))
    assert len(a) == round(a.t_end / 0.001) + 1


def test_command_line_exit_status_is_2_for_bad_input():
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "sam", "pulleys", "--m", "0.118", "--M", "0.35", "--R", "-1", "--theta0", "90"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert "--R must be >= 0" in proc.stderr and "Traceback" not in proc.stderr
    proc = subprocess.run(
        [sys.executable, "-m", "sam", "twoswing", "--m1", "0.118", "--m2", "0.35", "--theta1", "90", "--t-max", "0.5"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr


def test_return_map_reference_agrees_with_the_rk4_map():
    p = PulleyParams(R=0.025, **APP)
    E = float(pulley_energy(np.array([0.649, 0.0, math.radians(53.5), 0.0]), p))
    a = return_map(p, E, 0.3, 0.5, dt=2.5e-4)
    from sam.core.pulleys import return_map_reference

    b = return_map_reference(p, E, 0.3, 0.5)
    assert a is not None and b is not None
    np.testing.assert_allclose(a, b, atol=1e-9)
    # an orbit that reaches the pulley does not return
    assert return_map_reference(p, E, 0.332814, 0.13) is None
    with pytest.raises(ValueError, match="rtol"):
        return_map_reference(p, E, 0.3, 0.5, rtol=0)
    with pytest.raises(ValueError, match="not on the section"):
        return_map_reference(p, E, 0.3, 5.0)
