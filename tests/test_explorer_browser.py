"""The explorer as a Voila app, driven in a real (headless) chromium.

Starts ``python -m voila`` exactly as ``make explore`` does (through
``sam.explorer.start_voila``) on a free port of 127.0.0.1, opens the page,
moves the mu slider with the keyboard and checks that the kernel redrew the
figure and rewrote the readout, and that both agree with a fresh
``sam.simulate`` of the new values computed in this process. Also checks that
the page loaded nothing from outside 127.0.0.1 (no CDN).

Needs Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs
them). Without them the test is skipped, or fails when ``CI`` or
``SAM_REQUIRE_BUILD=1`` is set.
"""
from __future__ import annotations

import base64
import json
import os
import subprocess
import time
from pathlib import Path
from urllib.parse import urlsplit

import pytest

from sam import explorer as ex

pytestmark = [pytest.mark.browser, pytest.mark.slow]

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
CHROME_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1400,1000",
)
#: Voila's first kernel start, numba's first import: generous, but polled.
WAIT = 90.0


def _require_browser():
    missing = [str(p) for p in (CHROMIUM, CHROMEDRIVER) if not os.access(p, os.X_OK)]
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("the selenium package")
    if missing:
        reason = f"browser test needs {', '.join(missing)} (apt-get install chromium chromium-driver)"
        if os.environ.get("CI") or os.environ.get("SAM_REQUIRE_BUILD") == "1":
            pytest.fail(reason + "; required because CI or SAM_REQUIRE_BUILD=1 is set")
        pytest.skip(reason)


def _poll(fn, timeout=WAIT, interval=0.25, what="condition"):
    deadline = time.monotonic() + timeout
    while True:
        value = fn()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(interval)


@pytest.fixture
def voila_server(tmp_path):
    """Voila on a free port of 127.0.0.1; stopped by process group at the end, pass or fail."""
    _require_browser()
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


@pytest.fixture
def browser(tmp_path, monkeypatch):
    """Headless Debian chromium through /usr/bin/chromedriver; Selenium Manager never runs."""
    _require_browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common import selenium_manager

    monkeypatch.setenv("SE_OFFLINE", "true")

    def _no_manager(*args, **kwargs):
        raise AssertionError("Selenium Manager was invoked (it would try to download a driver)")

    monkeypatch.setattr(selenium_manager.SeleniumManager, "binary_paths", _no_manager)
    opts = Options()
    opts.binary_location = str(CHROMIUM)
    for flag in CHROME_FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={tmp_path / 'chromium-profile'}")
    opts.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)
    try:
        driver.set_page_load_timeout(WAIT)
        yield driver
    finally:
        driver.quit()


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
    from selenium.webdriver.common.by import By

    rows = driver.find_elements(By.CSS_SELECTOR, "table.sam-readout tr[data-field]")
    return {r.get_attribute("data-field"): r.find_element(By.CSS_SELECTOR, "td").text for r in rows}


def _external_requests(driver, url):
    """Every http(s)/ws(s) request the page made to anything but the Voila server."""
    origin = urlsplit(url).netloc
    out = []
    for entry in driver.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        if msg["method"] not in ("Network.requestWillBeSent", "Network.webSocketCreated"):
            continue
        req = msg["params"].get("request", {}).get("url") or msg["params"].get("url", "")
        parts = urlsplit(req)
        if parts.scheme in ("http", "https", "ws", "wss") and parts.netloc != origin:
            out.append(req)
    return out


def test_slider_moves_redraw_figure_and_readout_in_voila(voila_server, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    url, proc = voila_server
    driver = browser
    driver.get(url)
    _poll(lambda: driver.find_elements(By.CSS_SELECTOR, "table.sam-readout"), what="the explorer widgets")
    before_img = _poll(lambda: _image(driver), what="the figure")
    before_readout = _readout(driver)

    # The page shows what a fresh run of the starting values gives.
    start = ex.Explorer.from_figure(ex.DEFAULT_FIGURE).values()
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
    after_readout = _poll(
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
    assert _readout(driver)["t_end"].startswith(f"{expected.trajectory.t_end:.3f} s")
    want_png = ex.FigureRenderer().render(expected)
    _poll(lambda: (_image(driver) or (None, b""))[1] == want_png, what=f"the figure for mu = {mu_final}")

    # Nothing was fetched from outside the local server (no CDN).
    assert _external_requests(driver, url) == []
    assert proc.poll() is None, "Voila died during the test"


PAGE = ex.REPO_ROOT / "_build" / "html" / "book" / "generated" / "explorer.html"


@pytest.mark.build
def test_static_book_page_renders_the_saved_widgets_offline(browser):
    """The book's explorer page, opened from disk: the vendored HTML manager draws
    the saved sliders, figure and readout, and nothing is fetched over the network."""
    from selenium.webdriver.common.by import By

    if not PAGE.exists():
        msg = f"{PAGE.relative_to(ex.REPO_ROOT)} not built (make book)"
        if os.environ.get("SAM_REQUIRE_BUILD") == "1" or os.environ.get("CI"):
            pytest.fail(msg + "; required because SAM_REQUIRE_BUILD=1 or CI is set")
        pytest.skip(msg)
    driver = browser
    driver.get(PAGE.as_uri())
    _poll(lambda: driver.find_elements(By.CSS_SELECTOR, "table.sam-readout"), what="the saved widgets")
    start = ex.compute(ex.Explorer.from_figure(ex.DEFAULT_FIGURE).values())
    assert _readout(driver) == {k: t for k, (_, t) in ex.readout_fields(start).items()}
    src, png = _poll(lambda: _image(driver), what="the saved figure")
    assert png == ex.FigureRenderer().render(start)
    assert len(driver.find_elements(By.CSS_SELECTOR, ".sam-slider-mu .noUi-handle")) == 1
    assert _external_requests(driver, "file:///") == []
