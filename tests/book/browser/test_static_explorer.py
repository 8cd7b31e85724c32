"""The static book's explorer (``book/_static/sam-explorer.js``) in a real headless chromium.

No book build and no kernel: the page is :func:`sam.book.pages.staticexplorer.standalone_page`, the
markup the book page shows (:func:`sam.book.pages.staticexplorer.static_explorer_html`) with the
book's ``sam-explorer.css`` and ``sam-explorer.js``, opened from disk. The test moves
every slider with the keyboard, types values into the number boxes, and after each
change compares what the page computed and drew (``window.samExplorer.last``: the
arrays the orbit is drawn from, the outcome, the readout) with :func:`sam.simulate`
run here on the same values:

* same outcome, same t_end, same number of points;
* r and theta within :data:`TOL` (1e-9 m, 1e-9 rad) up to the predictability horizon
  (:func:`sam.book.gate.horizon.horizon_between`: the first time the runs at dt and dt/2
  differ by 1e-6); beyond it the orbit is chaotic and round-off decides;
* the readout, field for field, equal to the Python explorer's readout
  (:func:`sam.book.chapters.explorer.readout_fields`) of the same arrays, and equal to the
  readout of ``sam.simulate`` itself in outcome, t_end, message and points;
* the canvas pixels changed.

At 420 and 1280 px the canvas and every slider and number box are visible inside the
viewport, nothing is wider than the viewport, and no request fails or leaves the machine.

Needs Debian's ``chromium`` and ``chromium-driver``; skipped without them (failed
under ``CI`` or ``SAM_REQUIRE_BUILD=1``).
"""

from __future__ import annotations

import base64
import math
import random
import warnings

import numpy as np
import pytest

import browserkit as bk
import sam
from sam.book.chapters import explorer as ex
from sam.book.gate.horizon import HORIZON_TOL, horizon_between
from sam.book.pages import numberformat as NF
from sam.book.pages import staticexplorer as SE
from sam.core import runspec
from sam.core.integrate import EquilibriumWarning, build_run
from sam.core.trajectory import Trajectory

pytestmark = [pytest.mark.browser]

#: Largest |r| (m) and |theta| (rad) difference allowed up to the horizon.
TOL = 1e-9


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """One headless chromium for the module's pages (each test loads its own page, :func:`page`)."""
    mp = pytest.MonkeyPatch()
    driver = bk.start_chromium(tmp_path_factory.mktemp("chromium-profile"), mp)
    try:
        yield driver
    finally:
        driver.quit()
        mp.undo()


#: What the test measured, for its summary line (printed with ``pytest -s``).
WORST = {"r": 0.0, "theta": 0.0, "cases": 0}

_LAST = """
const L = window.samExplorer && window.samExplorer.last;
if (!L) return null;
function b64(a) {
  if (!a) return null;
  const u = new Uint8Array(a.buffer, a.byteOffset, a.byteLength); let s = '';
  for (let i = 0; i < u.length; i += 0x8000) s += String.fromCharCode.apply(null, u.subarray(i, i + 0x8000));
  return btoa(s);
}
return {updates: window.samExplorer.updates, values: L.values, status: L.status || null, t_end: L.t_end,
        m: L.m || 0, readout: L.readout, error: L.error || null,
        r: b64(L.r), rdot: b64(L.rdot), theta: b64(L.theta), thetadot: b64(L.thetadot)};
"""

_PIXELS = "return document.querySelector('canvas.sam-js-figure').toDataURL('image/png');"


def _arr(s):
    return np.frombuffer(base64.b64decode(s), dtype="<f8")


@pytest.fixture
def page(browser, tmp_path):
    """The standalone explorer page, loaded; ``(driver, network log)``."""
    from selenium.webdriver.common.by import By

    path = tmp_path / "explorer.html"
    path.write_text(SE.standalone_page(caption="Starting values: the figure wiki-mu2.394"), encoding="utf-8")
    driver = browser
    log = bk.NetworkLog(driver)
    bk.set_viewport(driver, 1280)
    driver.get(path.as_uri())
    bk.poll(
        lambda: driver.execute_script("return window.samExplorer && window.samExplorer.updates"),
        what="the explorer's first drawing",
    )
    assert driver.find_element(By.CSS_SELECTOR, ".sam-static-explorer").is_displayed()
    yield driver, log
    assert log.failed() == []
    assert log.external("file:///") == []


def _last(driver, after=0):
    """The page's last run once more than ``after`` updates were made."""
    return bk.poll(
        lambda: (lambda d: d if d and d["updates"] > after else None)(driver.execute_script(_LAST)),
        timeout=30,
        what=f"update number {after + 1}",
    )


def _python_readout_of(got) -> dict:
    """The Python explorer's readout of the page's own arrays (its number formats, its sums)."""
    v = got["values"]
    params, initial, config = build_run(v["mu"], **runspec.si_kwargs(v))
    traj = Trajectory(
        t=np.arange(got["m"]) * config.dt,
        r=_arr(got["r"]),
        rdot=_arr(got["rdot"]),
        theta=_arr(got["theta"]),
        thetadot=_arr(got["thetadot"]),
        status=got["status"],
        t_end=got["t_end"],
        params=params,
        initial=initial,
        config=config,
    )
    out = ex.compute(v)  # for its warnings (the run's own, from sam.simulate)
    outcome = ex.Outcome(values=out.values, trajectory=traj, warnings=out.warnings)
    return {k: t for k, (_, t) in ex.readout_fields(outcome).items()}


def check_against_simulate(got) -> dict:
    """Assert that the page's run ``got`` is ``sam.simulate``'s; return the differences."""
    v = got["values"]
    out = ex.compute(v)
    assert out.error == "", out.error
    traj = out.trajectory
    assert (got["status"], got["t_end"], got["m"]) == (traj.status, traj.t_end, len(traj)), v
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EquilibriumWarning)  # compute() recorded it already
        half = sam.simulate(v["mu"], **{**runspec.si_kwargs(v), "dt": v["dt"] / 2})
    h = horizon_between(traj, half, HORIZON_TOL)
    k = h.index + 1
    dr = np.abs(_arr(got["r"]) - traj.r)
    dth = np.abs(_arr(got["theta"]) - traj.theta)
    worst = {
        "r": float(dr[:k].max()),
        "theta": float(dth[:k].max()),
        "horizon": h.time,
        "r_all": float(dr.max()),
        "theta_all": float(dth.max()),
    }
    assert worst["r"] <= TOL and worst["theta"] <= TOL, (v, worst)
    WORST["r"] = max(WORST["r"], worst["r"])
    WORST["theta"] = max(WORST["theta"], worst["theta"])
    WORST["cases"] += 1
    # the readout: computed the Python explorer's way, field for field
    assert got["readout"] == _python_readout_of(got)
    want = {k2: t for k2, (_, t) in ex.readout_fields(out).items()}
    for field in ("status", "t_end", "message", "points", "warnings"):
        assert got["readout"].get(field) == want.get(field), field
    if h.full:  # the whole run is predictable: every number of the readout is the same
        assert got["readout"] == want
    return worst


def _box(driver, name):
    from selenium.webdriver.common.by import By

    return driver.find_element(By.CSS_SELECTOR, f"input[type=number][data-name='{name}']")


def _range(driver, name):
    from selenium.webdriver.common.by import By

    return driver.find_element(By.CSS_SELECTOR, f"input[type=range][data-name='{name}']")


def _type(driver, name, text):
    from selenium.webdriver.common.keys import Keys

    box = _box(driver, name)
    before = driver.execute_script(_LAST)["updates"]
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(text + Keys.ENTER)
    return _last(driver, before)


def test_starting_figure_is_sam_simulate_of_the_catalogue_values(page):
    driver, _ = page
    got = _last(driver)
    start = ex.Explorer.from_figure(SE.DEFAULT_FIGURE).values()
    assert got["values"] == start
    check_against_simulate(got)
    # the readout table shows what window.samExplorer.last holds
    from selenium.webdriver.common.by import By

    rows = driver.find_elements(By.CSS_SELECTOR, "table.sam-js-readout tr[data-field]")
    # textContent, not .text: WebDriver writes a no-break space as a space
    cells = {
        r.get_attribute("data-field"): r.find_element(By.CSS_SELECTOR, "td").get_attribute("textContent") for r in rows
    }
    assert cells == got["readout"]


@pytest.mark.slow
def test_each_slider_moves_the_orbit_and_the_readout_as_sam_simulate(page):
    from selenium.webdriver.common.keys import Keys

    driver, _ = page
    got = _last(driver)
    for spec in SE.SLIDERS:
        before_px = driver.execute_script(_PIXELS)
        before = got
        rng = _range(driver, spec.name)
        at_max = rng.get_attribute("value") == rng.get_attribute("max")
        rng.send_keys(Keys.ARROW_LEFT if at_max else Keys.ARROW_RIGHT)
        got = _last(driver, before["updates"])
        old, new = before["values"][spec.name], got["values"][spec.name]
        if spec.options:
            i = spec.options.index(old)
            assert new == spec.options[i - 1 if at_max else i + 1]
        else:
            # one step of the slider (from the snapped position: mu 2.394 -> 2.40)
            assert 0 < abs(new - old) <= spec.step * (1 + 1e-9) and (new < old) == at_max, (spec.name, old, new)
        assert {k: x for k, x in got["values"].items() if k != spec.name} == {
            k: x for k, x in before["values"].items() if k != spec.name
        }
        assert float(_box(driver, spec.name).get_attribute("value")) == new  # the typed value follows
        check_against_simulate(got)
        same_orbit = got["r"] == before["r"] and got["theta"] == before["theta"]
        titled = spec.name in ("mu", "r0", "theta0", "t_max")  # the figure's title shows these
        if same_orbit and not titled:
            # e.g. a threshold of 0.011 r0 that the orbit never reaches: the very same picture
            assert driver.execute_script(_PIXELS) == before_px, f"{spec.name}: same orbit, other pixels"
        else:
            assert driver.execute_script(_PIXELS) != before_px, f"moving {spec.name} did not change the canvas"
    print(
        f"\nstatic explorer vs sam.simulate up to the horizon, {WORST['cases']} runs so far: "
        f"max |dr| = {WORST['r']:.3g} m, max |dtheta| = {WORST['theta']:.3g} rad"
    )


def _type_new_outcome(driver, name, value, status):
    """Type ``value`` for ``name``: the run must end ``status``, agree with :func:`sam.simulate`, and redraw the
    canvas (another outcome, another picture)."""
    px = driver.execute_script(_PIXELS)
    got = _type(driver, name, value)
    assert got["status"] == status
    check_against_simulate(got)
    assert driver.execute_script(_PIXELS) != px
    return got


@pytest.mark.slow
def test_typed_values_and_every_outcome(page):
    driver, _ = page
    got = _type(driver, "mu", "3.3")
    assert got["values"]["mu"] == 3.3
    check_against_simulate(got)
    assert float(_range(driver, "mu").get_attribute("value")) == pytest.approx(3.3)

    # a larger threshold ends the run earlier: another outcome, another picture
    _type_new_outcome(driver, "threshold", "0.5", "singular")
    _type(driver, "threshold", "0.01")

    # singular: mu = 1.5 from 45 degrees reaches the threshold
    _type(driver, "mu", "1.5")
    _type(driver, "theta0", "45")
    got = _type(driver, "t_max", "40")
    assert got["status"] == "singular"
    check_against_simulate(got)

    # overflow: no threshold, mu = 6 from 30 degrees; the paper's message and no curve
    _type(driver, "mu", "6")
    _type(driver, "theta0", "30")
    _type(driver, "t_max", "80")
    _type_new_outcome(driver, "threshold", "0", "overflow")

    # the paper's equilibrium warning
    _type(driver, "threshold", "0.01")
    got = _type(driver, "theta0", "0")
    assert "equilibrium" in got["readout"]["warnings"]
    check_against_simulate(got)

    # the grid has int(t_max / dt) points: 5.01 / 0.0001 is 50099.99999999999
    _type(driver, "theta0", "90")
    _type(driver, "dt", "0.0001")
    got = _type(driver, "t_max", "5.01")
    assert got["m"] == int(5.01 / 0.0001) == 50099
    check_against_simulate(got)
    got = _type(driver, "dt", "0.00025")  # a rung of the robustness ladder (0.25 ms)
    assert got["m"] == int(5.01 / 0.00025)
    check_against_simulate(got)

    # a value outside the slider's range: one line naming the parameter and the range
    got = _type(driver, "mu", "40")
    assert got["error"] == "mu must be in [0.05, 30] for the explorer (got 40)"
    assert got["readout"] == {"status": "invalid parameters", "error": got["error"]}
    _type(driver, "mu", "3")  # the first bad value is the one named
    got = _type(driver, "dt", "0.003")
    assert (
        got["error"] == f"dt must be one of {', '.join(f'{o:g}' for o in SE.DT_OPTIONS)} for the explorer (got 0.003)"
    )
    assert "0.00025" in got["error"]  # the robustness ladder's 0.25 ms rung can be typed
    print(
        f"\nstatic explorer vs sam.simulate up to the horizon, {WORST['cases']} runs so far: "
        f"max |dr| = {WORST['r']:.3g} m, max |dtheta| = {WORST['theta']:.3g} rad"
    )


@pytest.mark.parametrize("width", [420, 1280])
def test_canvas_and_every_slider_are_visible_and_nothing_is_wider_than_the_viewport(page, width):
    from selenium.webdriver.common.by import By

    driver, _ = page
    bk.set_viewport(driver, width)
    problems = []
    bk.poll(
        lambda: driver.execute_script(
            "const c = document.querySelector('canvas.sam-js-figure'); return c.width === "
            "Math.round(c.clientWidth * (window.devicePixelRatio || 1))"
        ),
        timeout=10,
        what="the canvas to be redrawn at its new size",
    )
    canvas = driver.find_element(By.CSS_SELECTOR, "canvas.sam-js-figure")
    v = bk.visibility(driver, canvas)
    if (
        v["why"]
        or v["left"] < 0
        or v["right"] > width
        or v["width"] < min(300, width - 40)
        or v["top"] < 0
        or v["bottom"] > v["vh"]
    ):
        problems.append(
            f"canvas: {v['why'] or 'not whole'} ({v['left']:.0f}..{v['right']:.0f} x {v['top']:.0f}..{v['bottom']:.0f})"
        )
    for spec in SE.SLIDERS:
        for part, el in (("slider", _range(driver, spec.name)), ("box", _box(driver, spec.name))):
            v = bk.visibility(driver, el)
            if v["why"] or v["left"] < 0 or v["right"] > width:
                problems.append(f"{spec.name} {part}: {v['why'] or 'cut'} ({v['left']:.0f}..{v['right']:.0f})")
        if _range(driver, spec.name).rect["width"] < 120:
            problems.append(f"{spec.name}: slider only {_range(driver, spec.name).rect['width']:.0f} px long")
    wide = driver.execute_script("return document.documentElement.scrollWidth")
    if wide > width:
        problems.append(f"page is {wide} px wide")
    size = driver.execute_script("return parseFloat(getComputedStyle(document.querySelector('.sam-js-note')).fontSize)")
    if size < 14:
        problems.append(f"the note is {size} px text")
    assert not problems, f"at {width} px:\n" + "\n".join(problems)


def test_number_formats_are_pythons(page):
    """The readout's formats ({:g}, {:.6g}, {:.3e}, {:.3f}, repr, and e-notation as powers of ten) on
    awkward numbers."""
    driver, _ = page
    rnd = random.Random(1)
    xs = [
        0.0,
        1.0,
        0.001,
        1e-4,
        1e-5,
        123456.0,
        1234567.0,
        2.394,
        80.0,
        79.999,
        1e16,
        1.5e-7,
        2.5e15,
        math.pi,
        -2.5,
        0.5,
        1e20,
        5e-324,
    ]
    xs += [rnd.uniform(-1, 1) * 10 ** rnd.randint(-9, 9) for _ in range(300)]
    got = driver.execute_script(
        "const f = window.samExplorer.format; return arguments[0].map(x => "
        "[f.g(x), f.g(x, 6), f.g(x, 3), f.e(x, 3), f.f(x, 3), f.repr(x), f.powers(f.e(x, 3) + ' ' + f.g(x))])",
        xs,
    )
    for x, g in zip(xs, got, strict=True):
        want = [f"{x:g}", f"{x:.6g}", f"{x:.3g}", f"{x:.3e}", f"{x:.3f}", repr(x), ex.powers(f"{x:.3e} {x:g}")]
        assert g == want, x


def test_the_angle_ticks_read_theta_as_the_figure_pages_do(page):
    """The canvas's spokes are labelled with the physical angle, as the figure pages' ticks
    (:func:`sam.core.figures.theta_ticks`): with the paper's flip the left spoke is +90°, not 270°."""
    from sam.core.figures import theta_ticks

    driver, _ = page
    shown, labels = theta_ticks()
    got = driver.execute_script("return arguments[0].map(d => window.samExplorer.format.thetaLabel(d))", shown)
    assert got == labels


def test_the_number_rule_is_pythons(page):
    """The book's one rule for numbers (sam.book.pages.numberformat: when a power of ten is written, how many
    mantissa digits, exponent 0 never written, zero as 0), mirrored in the page's script: its decomposition
    written in Unicode, and e-notation text read back by it, equal Python's on awkward and random numbers."""
    driver, _ = page
    rnd = random.Random(2)
    xs = [0.0, -0.0, 1.0, -1.0, 1e-300, 1e20, -1e20, 5e-324, 1e-3, 9.9996e-4, 999999.6, 1e6, 123456.0, 1.8e-14]
    xs += [3.266666667, 2.966101695, 0.3328141035, 1.7976931348623157e308]
    xs += [rnd.uniform(-1, 1) * 10 ** rnd.randint(-12, 12) for _ in range(300)]
    specs = [(d, keep) for d in (1, 2, 4, 6, 8) for keep in (False, True)]
    got = driver.execute_script(
        "const f = window.samExplorer.format, specs = arguments[1]; return arguments[0].map(x => "
        "specs.map(s => f.number(x, s[0], s[1])).concat([f.powers(f.e(x, 1) + ' ' + f.e(x, 0) + ' ' + f.g(x, 8))]))",
        xs,
        specs,
    )
    for x, g in zip(xs, got, strict=True):
        want = [NF.unicode(x, d, keep_zeros=keep) for d, keep in specs]
        want.append(NF.unicode_text(f"{x:.1e} {x:.0e} {x:.8g}"))
        assert g == want, x
    words = driver.execute_script("return arguments[0].map(t => window.samExplorer.format.powers(t))", _RULE_TEXTS)
    assert words == [NF.unicode_text(t) for t in _RULE_TEXTS]


#: E-notation as the readout and the prose write it, with the cases of the rule.
_RULE_TEXTS = [
    "0.0e+00",
    "-0.0e+00",
    "+2.1e+03",
    "1.8e+00",
    "2.500e+00",
    "1e+20",
    "1.000e-05",
    "1.230e-02",
    "error 1.8e-14 and 6.723e-09 m",
    "commit 12e45ab",
    "x1e-09",
]


_RED = """
const c = document.querySelector('canvas.sam-js-figure'), ctx = c.getContext('2d');
const d = ctx.getImageData(0, 0, c.width, c.height).data, k = c.width / c.clientWidth;
let n = 0, sx = 0, sy = 0;
for (let y = 0; y < c.height; y++) for (let x = 0; x < c.width; x++) {
  const i = 4 * (y * c.width + x);
  if (d[i] > 200 && d[i + 1] < 90 && d[i + 2] < 90) { n++; sx += x / k; sy += y / k; }
}
return [n, sx / n, sy / n];
"""


@pytest.mark.parametrize("theta0", [45.0, -45.0])
def test_the_orbit_is_drawn_the_papers_way_round(page, theta0):
    """The paper plots -theta with zero at the bottom, counter-clockwise: a mass let go at
    theta0 = +45 degrees (to the right of the downward vertical, seen as the equations
    measure it) is drawn below and to the left of the pulley, at -45 degrees to the right."""
    driver, _ = page
    _type(driver, "t_max", "0.5")
    got = _type(driver, "theta0", repr(theta0))
    check_against_simulate(got)
    n, x, y = driver.execute_script(_RED)
    view = driver.execute_script("return window.samExplorer.last.view")
    assert n > 50, "no orbit drawn"
    assert y > view["cy"] + 0.3 * view["R"] / view["r_top"]  # below the pulley
    # the red pixels' mean lies on the side of the orbit's start, x = cx - r sin(theta) (scaled)
    r, th = _arr(got["r"]), _arr(got["theta"])
    start = view["cx"] - r[0] * np.sin(th[0]) * view["R"] / view["r_top"]
    assert (start < view["cx"]) == (theta0 > 0)
    assert (x < view["cx"]) == (theta0 > 0) and abs(x - view["cx"]) > 0.1 * view["R"], (x, start, view)
    # the title writes the angle's sign as the book does: a minus sign, not a hyphen (review 12)
    title = driver.execute_script("return window.samExplorer.last.title")
    assert "-" not in title, title
    sign = "+" if theta0 > 0 else "\u2212"
    assert f"= {sign}{abs(theta0):.3f}\u00b0" in title, title  # signed, as the figure pages write it
