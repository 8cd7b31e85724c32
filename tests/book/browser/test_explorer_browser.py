"""The explorer as a Voila app, driven in a real (headless) chromium.

Starts ``python -m voila`` exactly as ``make explore`` does (through
``sam.book.chapters.explorer.start_voila``) on a free port of 127.0.0.1, opens the page,
moves the mu slider with the keyboard and checks that the kernel redrew the
figure and rewrote the readout, and that both agree with a fresh
``sam.simulate`` of the new values computed in this process. Also checks that
the page loaded nothing from outside 127.0.0.1 (no CDN) and that no request
failed, local ones included.

At 420, 768, 1280 and 1920 px wide, in Voila and in the static book page,
every slider must be usable, not merely present: its handle and its value are
each the top element at their own centre (``document.elementFromPoint``)
inside the viewport, its track is long enough to drag, and the figure is
whole inside the viewport and at least 300 px wide (``browserkit.visibility``).

Needs Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs
them). Without them the test is skipped, or fails when ``CI`` or
``SAM_REQUIRE_BUILD=1`` is set.
"""

from __future__ import annotations

import base64
import os
import subprocess
import time

import pytest

import browserkit as bk
from sam.book.chapters import explorer as ex
from sam.book.pages import staticexplorer as SE

pytestmark = [pytest.mark.browser, pytest.mark.slow]

WAIT = bk.WAIT
_poll = bk.poll


@pytest.fixture
def voila_server(tmp_path):
    """Voila on a free port of 127.0.0.1; stopped by process group at the end, pass or fail."""
    bk.require_browser()
    port = ex.free_port()
    log_path = tmp_path / "voila.log"
    with open(log_path, "w") as log:
        proc, url = ex.start_voila(port, stdout=log, stderr=subprocess.STDOUT)
        try:
            ex.wait_for_http(url, timeout=WAIT, proc=proc)
            yield url, proc
        finally:
            ex.stop_process(proc)
    assert proc.poll() is not None, "Voila is still running after stop_process"
    with pytest.raises(ProcessLookupError):
        os.killpg(proc.pid, 0)  # the whole process group (kernel included) is gone


browser = bk.browser  # the fixture: headless chromium


#: Shortest slider track (px) that still lets a reader drag the handle.
MIN_TRACK = 120
#: Narrowest acceptable figure (px).
MIN_FIGURE = 300


def assert_explorer_usable(driver, width, settle=8.0):
    """At ``width`` px: every slider's handle, value and label, the figure and the
    readout are visible (top element at their centre, inside the viewport).

    The page gets ``settle`` seconds after the resize (sidebars slide, widgets
    re-layout): the check is repeated until it passes or that time is over,
    and the problems of the last attempt are reported."""
    bk.set_viewport(driver, width)
    deadline = time.monotonic() + settle
    while True:
        time.sleep(0.5)
        problems = _usability_problems(driver, width)
        if not problems or time.monotonic() > deadline:
            break
    assert not problems, f"at {width} px:\n" + "\n".join(problems)


def _usability_problems(driver, width):
    from selenium.webdriver.common.by import By

    problems = []
    for spec in SE.SLIDERS:
        root = driver.find_element(By.CSS_SELECTOR, f".sam-slider-{spec.name}")
        for part, sel in (("handle", ".noUi-handle"), ("value", ".widget-readout"), ("label", ".widget-label")):
            v = bk.visibility(driver, root.find_element(By.CSS_SELECTOR, sel))
            if v["why"]:
                problems.append(f"{spec.name} {part}: {v['why']} (box {v['left']:.0f}..{v['right']:.0f} px)")
        track = root.find_element(By.CSS_SELECTOR, ".noUi-target").rect["width"]
        if track < MIN_TRACK:
            problems.append(f"{spec.name}: track only {track:.0f} px long")
    img = driver.find_element(By.CSS_SELECTOR, "img.sam-figure")
    v = bk.visibility(driver, img)
    if v["why"] or v["left"] < 0 or v["right"] > width or v["width"] < min(MIN_FIGURE, width - 40):
        problems.append(f"figure: {v['why'] or 'not whole'} (box {v['left']:.0f}..{v['right']:.0f} px of {width})")
    row = driver.find_element(By.CSS_SELECTOR, "table.sam-readout tr[data-field='status'] td")
    if bk.visibility(driver, row)["why"]:
        problems.append("readout: " + bk.visibility(driver, row)["why"])
    return problems


_FETCH_IMAGE = """
const done = arguments[arguments.length - 1];
const img = document.querySelector('img.sam-figure');
if (!img || !img.src) { done(null); return; }
fetch(img.src).then(r => r.arrayBuffer()).then(buf => {
  const bytes = new Uint8Array(buf); let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  done([img.src, btoa(s)]);
}).catch(e => done(null));
"""


def _image(driver):
    """``(src, png bytes)`` of the figure shown in the page, or None."""
    got = driver.execute_async_script(_FETCH_IMAGE)
    return (got[0], base64.b64decode(got[1])) if got else None


def _readout(driver):
    """``{field: text}`` of the readout table shown in the page."""
    # one script, so the kernel cannot replace the table between reading two rows
    return driver.execute_script(
        "const out = {}; for (const r of document.querySelectorAll('table.sam-readout tr[data-field]')) "
        "out[r.getAttribute('data-field')] = r.querySelector('td').innerText; return out;"
    )


def test_slider_moves_redraw_figure_and_readout_in_voila(voila_server, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    url, proc = voila_server
    driver = browser
    log = bk.NetworkLog(driver)
    driver.get(url)
    _poll(lambda: driver.find_elements(By.CSS_SELECTOR, "table.sam-readout"), what="the explorer widgets")
    before_img = _poll(lambda: _image(driver), what="the figure")
    for width in bk.WIDTHS:
        assert_explorer_usable(driver, width)
    # the static book's browser explorer stays hidden where the kernel runs, and the
    # live app never sends its user away to get a copy of the project
    assert not driver.find_element(By.CSS_SELECTOR, ".sam-static-explorer").is_displayed()
    assert "clone" not in driver.find_element(By.TAG_NAME, "body").text.lower()
    bk.set_viewport(driver, 1280)
    before_readout = _readout(driver)

    # The page shows what a fresh run of the starting values gives.
    start = ex.Explorer.from_figure(SE.DEFAULT_FIGURE).values()
    expected0 = ex.compute(start)
    assert before_readout == {k: t for k, (_, t) in ex.readout_fields(expected0).items()}
    assert before_img[1] == ex.FigureRenderer().render(expected0)

    # Move mu with the keyboard: focus its handle, press the right arrow.
    handle = driver.find_element(By.CSS_SELECTOR, ".sam-slider-mu .noUi-handle")
    mu_before = float(handle.get_attribute("aria-valuetext"))
    handle.click()
    handle.send_keys(Keys.ARROW_RIGHT)
    mu_after = float(
        _poll(
            lambda: (lambda v: v if v and float(v) != mu_before else None)(handle.get_attribute("aria-valuetext")),
            what="the mu slider to move",
        )
    )
    assert mu_after > mu_before

    # Wait for the kernel: the image and the readout are replaced.
    after_img = _poll(
        lambda: (lambda im: im if im and im[1] != before_img[1] else None)(_image(driver)),
        what="a new figure from the kernel",
    )
    _poll(
        lambda: (lambda r: r if r and r != before_readout else None)(_readout(driver)),
        what="a new readout from the kernel",
    )
    assert after_img[0] != before_img[0]

    # ... and they are what sam.simulate gives for the new mu, computed here.
    # (Arrow presses are sent one by one; wait until the page settles on the
    # slider's final value.)
    mu_final = float(handle.get_attribute("aria-valuetext"))
    expected = ex.compute({**start, "mu": mu_final})
    want = {k: t for k, (_, t) in ex.readout_fields(expected).items()}
    _poll(lambda: _readout(driver) == want, what=f"the readout for mu = {mu_final}")
    assert _readout(driver)["status"] == expected.trajectory.status
    assert _readout(driver)["t_end"].startswith(f"{expected.trajectory.t_end:.3f}\u00a0s")
    want_png = ex.FigureRenderer().render(expected)
    _poll(lambda: (_image(driver) or (None, b""))[1] == want_png, what=f"the figure for mu = {mu_final}")

    # Nothing was fetched from outside the local server (no CDN), nothing failed.
    assert log.external(url) == []
    assert log.failed() == []
    assert proc.poll() is None, "Voila died during the test"


PAGE = ex.REPO_ROOT / "_build" / "html" / "book" / "generated" / "explorer.html"


@pytest.mark.build
def test_static_book_page_shows_the_browser_explorer_not_the_kernel_widgets(browser):
    """The book's explorer page, opened from disk: the kernel's widgets (which cannot move
    the figure without a kernel) are hidden; the browser explorer is shown, has drawn the
    starting figure with the readout of ``sam.simulate``, and its canvas and every slider
    are visible inside the viewport at every width; no request fails or leaves the machine.
    (``tests/book/browser/test_static_explorer.py`` checks the browser explorer itself in depth.)"""
    from selenium.webdriver.common.by import By

    bk.require_file(PAGE)
    driver = browser
    log = bk.NetworkLog(driver)
    driver.get(PAGE.as_uri())
    got = _poll(
        lambda: driver.execute_script("return window.samExplorer && window.samExplorer.last"),
        what="the browser explorer's first drawing",
    )
    start = ex.compute(ex.Explorer.from_figure(SE.DEFAULT_FIGURE).values())
    assert got["readout"]["status"] == start.trajectory.status
    assert got["readout"]["t_end"] == ex.readout_fields(start)["t_end"][1]
    assert driver.find_element(By.CSS_SELECTOR, ".sam-static-explorer").is_displayed()
    for el in driver.find_elements(By.CSS_SELECTOR, ".sam-explorer"):
        assert not el.is_displayed()
    assert "clone" not in driver.find_element(By.TAG_NAME, "body").text.lower()
    for width in bk.WIDTHS:
        bk.set_viewport(driver, width)
        time.sleep(0.5)
        problems = []
        for el in driver.find_elements(By.CSS_SELECTOR, ".sam-static-explorer input, canvas.sam-js-figure"):
            v = bk.visibility(driver, el)
            if v["why"] or v["left"] < 0 or v["right"] > width:
                problems.append(f"{el.get_attribute('data-name') or 'canvas'}: {v['why'] or 'cut'}")
        assert not problems, (width, problems)
    time.sleep(0.5)  # let late font requests finish
    assert log.failed() == []
    assert log.external("file:///") == []
