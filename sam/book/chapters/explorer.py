"""The interactive explorer: sliders for every run parameter, a live paper figure.

All of the explorer's logic lives here; ``notebooks/explorer.ipynb`` only
builds an :class:`Explorer` and displays it. The same notebook runs

* in JupyterLab (``make lab``), with a live kernel;
* as a Voila web app (``make explore``, i.e. ``python -m sam book explore``);
* in the static book, where no kernel runs: there the book's stylesheet hides
  these widgets and shows the browser's own explorer instead
  (:func:`static_explorer`, whose markup :mod:`sam.book.pages.staticexplorer` assembles,
  and ``book/_static/sam-explorer.js``, the paper's RK4, readout and polar figure in
  plain JavaScript).

The sliders (:data:`sam.book.pages.staticexplorer.SLIDERS`), shared by both explorers, are
defined there too.

The figure is rendered into an ``ipywidgets.Image`` as PNG bytes from one
reused Agg figure (:class:`FigureRenderer`). That works identically in all
three places, needs no interactive matplotlib backend, and makes "the plot
changed" testable by comparing bytes.

One update (:meth:`Explorer.update`) is: read the sliders, validate and
integrate with :func:`sam.simulate` (:func:`compute`), redraw with
:func:`sam.core.figures.draw_paper_axes` (:meth:`FigureRenderer.render`) and
rewrite the readout (:func:`readout_html`). Bad input never raises out of an
update: the ``ValueError`` message goes to the readout; an ``"overflow"`` run
shows the paper's message and no curve, as the paper abandons plotting.

>>> ex = Explorer.from_figure("wiki-mu2.394")      # doctest: +SKIP
>>> ex.sliders["mu"].value = 3.3                   # doctest: +SKIP
>>> ex.outcome.trajectory.status                   # doctest: +SKIP
"""

from __future__ import annotations

import base64
import contextlib
import html
import io
import math
import os
import socket
import subprocess
import sys
import time
import urllib.request
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from sam.book.pages import numberformat as NF
from sam.book.pages.staticexplorer import DEFAULT_FIGURE, PARAMETERS, SLIDERS, static_explorer_html
from sam.core import runspec
from sam.core.paths import REPO_ROOT

__all__ = [
    "Outcome",
    "compute",
    "powers",
    "readout_fields",
    "readout_html",
    "FigureRenderer",
    "Explorer",
    "static_explorer",
    "NOTEBOOK",
    "DEFAULT_PORT",
    "VOILA_TEMPLATE",
    "free_port",
    "voila_command",
    "voila_env",
    "start_voila",
    "wait_for_http",
    "stop_process",
    "main",
]

#: The notebook the Voila app serves.
NOTEBOOK = REPO_ROOT / "notebooks" / "explorer.ipynb"
#: Voila's default port; ``serve`` without ``--port`` falls back to a free port
#: when it is taken (with ``--port N``, a taken port is an error, exit status 2).
DEFAULT_PORT = 8866
#: Our Voila template: the "lab" template minus its two CDN stylesheet links.
VOILA_TEMPLATE = "sam-offline"
#: Data directory holding ``voila/templates/sam-offline`` (put on ``JUPYTER_PATH``).
VOILA_DATA_DIR = Path(__file__).resolve().parent.parent / "jupyter"


@dataclass(frozen=True)
class Outcome:
    """The result of one explorer update, before drawing.

    Attributes
    ----------
    values : dict
        The parameters used, in explorer units (degrees).
    trajectory : sam.Trajectory or None
        ``None`` when the parameters were rejected.
    error : str
        The ``ValueError`` message when rejected, else ``""``.
    warnings : tuple of str
        Warnings raised by the run (e.g. the paper's equilibrium warning).
    """

    values: dict
    trajectory: object = None
    error: str = ""
    warnings: tuple = field(default=())


def compute(values: Mapping) -> Outcome:
    """Validate ``values`` (explorer units) and integrate with :func:`sam.simulate`.

    Never raises for bad parameter values: a ``ValueError`` is returned as
    ``Outcome.error`` (a missing or unknown key is a programming error and
    does raise).
    """
    from sam.core.integrate import simulate

    unknown = set(values) - set(PARAMETERS)
    if unknown:
        raise KeyError(f"unknown explorer parameters {sorted(unknown)}; allowed: {PARAMETERS}")
    v = {k: values[k] for k in PARAMETERS}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            traj = simulate(v["mu"], **runspec.si_kwargs(v))
        except (ValueError, TypeError) as exc:
            return Outcome(values=v, error=str(exc))
    return Outcome(values=v, trajectory=traj, warnings=tuple(str(w.message) for w in caught))


def powers(text: str) -> str:
    """``text`` with every number in e-notation written by the book's one rule in Unicode
    (:func:`sam.book.pages.numberformat.unicode_text`): ``6.723e-09`` as ``6.723 × 10⁻⁹``, ``1e+20`` as
    ``10²⁰``, ``2.500e+00`` as ``2.500`` (an exponent of zero is never written), ``0.000e+00`` as ``0``.
    ``book/_static/sam-explorer.js`` has the same rule (``powers``), so the static page's readout equals this
    one."""
    return NF.unicode_text(text)


def readout_fields(outcome: Outcome) -> dict:
    """The readout as ``{field: (label, text)}``, in display order.

    Fields: ``status``, ``t_end``, ``message``, ``r_range``, ``energy_bound``,
    ``energy_drift``, ``points`` (or ``error`` alone for rejected input),
    plus ``warnings`` when the run warned. The numbers are written as a reader writes
    them (:func:`powers`); the paper's message and the warnings are the program's words, as printed.
    """
    if outcome.error:
        return {"status": ("Outcome", "invalid parameters"), "error": ("Error", outcome.error)}
    traj = outcome.trajectory
    bound = traj.energy_bound()
    r_max = float(traj.r.max())
    if math.isinf(bound):
        verdict = "no bound: for \u03bc \u2264 1 the energy does not confine r"
    elif r_max <= bound:
        verdict = f"{bound:.6g}\u00a0m; the largest r is within it (margin {bound - r_max:.3g}\u00a0m)"
    else:
        verdict = f"{bound:.6g}\u00a0m; the largest r exceeds it by {r_max - bound:.3g}\u00a0m"
    drift = traj.energy_drift()
    fields = {
        "status": ("Outcome", traj.status),
        "t_end": ("Run ends at", f"{traj.t_end:.3f}\u00a0s of the {traj.config.t_max:g}\u00a0s asked"),
        "message": ("Paper's message", traj.message),
        "r_range": ("Range of r", f"{float(traj.r.min()):.6g}\u00a0m to {r_max:.6g}\u00a0m"),
        "energy_bound": ("Energy bound on r", verdict),
        "energy_drift": (
            "Energy drift, max |E \u2212 E\u2080| / |E\u2080|",
            f"{drift:.3e}" if math.isfinite(drift) else "undefined (the energy overflowed)",
        ),
        "points": ("Grid points", f"{len(traj):,} (dt = {traj.config.dt:g}\u00a0s)"),
    }
    fields = {k: (label, text if k in ("message",) else powers(text)) for k, (label, text) in fields.items()}
    if outcome.warnings:
        fields["warnings"] = ("Warnings", " | ".join(outcome.warnings))
    return fields


def readout_html(outcome: Outcome) -> str:
    """The readout as an HTML table; each row carries ``data-field="<name>"``."""
    rows = []
    for name, (label, text) in readout_fields(outcome).items():
        rows.append(
            f'<tr data-field="{name}"><th style="text-align:left;padding-right:1em">'
            f'{html.escape(label)}</th><td class="sam-value">{html.escape(text)}</td></tr>'
        )
    return '<table class="sam-readout">' + "".join(rows) + "</table>"


#: Styles of the explorer, shipped inside it (an HTML widget) so that they apply alike in
#: JupyterLab, Voila and the static book: when the slider column is narrower than 340 px
#: (a phone, or JupyterLab's notebook beside its side panels), each slider's label goes
#: on its own line above the track, so the track keeps most of the width.
EXPLORER_CSS = """<style>
.sam-controls { container-type: inline-size; container-name: sam-controls; }
@container sam-controls (max-width: 340px) {
  .sam-controls .widget-hslider { flex-wrap: wrap; height: auto; }
  .sam-controls .widget-hslider > .widget-label {
    width: 100% !important; max-width: 100% !important; flex: 0 0 100%; text-align: left; }
}
</style>"""


def _controls_layout(w):
    """The slider column: 360 px to 440 px wide (label, value and a track long enough to drag)."""
    return w.Layout(flex="1 1 360px", min_width="min(360px, 100%)", max_width="440px", margin="0 1em 0.5em 0")


def _figure_layout(w):
    """The figure's box: 420 px to 640 px wide, under the sliders when the row is narrower."""
    return w.Layout(flex="1 1 420px", min_width="min(420px, 100%)", max_width="640px")


class FigureRenderer:
    """One Agg figure with polar axes, redrawn for every update.

    Reusing the figure and its axes (no pyplot, no new canvas, no new ticks)
    keeps an update within the time budget: the previous curve and note are
    removed, the data limits recomputed, and the trajectory drawn by
    :func:`sam.core.figures.draw_paper_axes`, so the curve is the paper's. The
    bytes equal those of a fresh renderer (tested), so no state leaks from
    one update to the next.
    """

    def __init__(self, figsize=(6.4, 4.8), dpi=100):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.figure = Figure(figsize=figsize, dpi=dpi)
        FigureCanvasAgg(self.figure)
        self.ax = self.figure.add_subplot(111, projection="polar")
        self._theta_grid()

    def _theta_grid(self):
        """The angle ticks give the physical angle, as on the figure pages (:func:`sam.core.figures.theta_ticks`)."""
        from sam.core.figures import theta_ticks

        self.ax.set_thetagrids(*theta_ticks())

    def render(self, outcome: Outcome) -> bytes:
        """Draw ``outcome`` and return the PNG bytes."""
        from sam.core.figures import draw_energy_bound, draw_paper_axes, paper_title

        ax = self.ax
        for artist in list(ax.lines) + list(ax.texts):
            artist.remove()
        ax.relim()
        v = outcome.values
        traj = outcome.trajectory
        if traj is not None and traj.status != "overflow":
            draw_paper_axes(ax, traj)
            # as the figure pages draw it, without moving the axes' limits
            draw_energy_bound(ax, traj, float(traj.r.max()), scalex=False, scaley=False)
        else:
            # No curve: the paper abandons plotting on overflow; bad input has none.
            # (Rare, so the full reset: empty axes keep no stale data limits.)
            ax.cla()
            ax.set_theta_zero_location("S")
            self._theta_grid()
            note = "invalid parameters" if traj is None else "overflow: plotting abandoned"
            ax.text(0.5, 0.5, note, transform=ax.transAxes, ha="center", va="center", color="0.3")
        ax.autoscale_view()
        ax.set_title(paper_title(v["mu"], v["r0"], v["theta0"], v["t_max"]), y=1.06)
        buf = io.BytesIO()
        # compress_level 1: ~10 ms less per update than the default, same pixels.
        self.figure.savefig(buf, format="png", pil_kwargs={"compress_level": 1})
        return buf.getvalue()


def _sam_entry(entry, parameter: str):
    """``entry`` if it is a figure of the SAM (the explorer's sliders are the SAM's), else ``ValueError`` naming
    ``parameter``."""
    if getattr(entry, "model", "sam") != "sam":
        raise ValueError(
            f"{parameter}: the figure {entry.id!r} is a run of the model {entry.model!r}; the explorer "
            f"runs the SAM only (allowed: a figure without a 'model:' key, i.e. model sam)"
        )
    return entry


class Explorer:
    """Sliders, the figure (an ``ipywidgets.Image``) and the readout.

    Parameters
    ----------
    values : mapping
        Starting values of :data:`sam.book.pages.staticexplorer.PARAMETERS` in explorer units (degrees);
        ``g`` is fixed (no slider). Each must lie in its slider's range.
    caption : str, optional
        A line shown above the sliders (e.g. where the starting values come from).

    Attributes
    ----------
    sliders : dict of str -> ipywidgets widget
        One per :data:`sam.book.pages.staticexplorer.SLIDERS` entry; setting ``.value`` triggers an update.
    image : ipywidgets.Image
        The current figure (PNG bytes in ``image.value``).
    readout : ipywidgets.HTML
        The current readout (:func:`readout_html`).
    outcome : Outcome
        The last update's result.
    widget : ipywidgets.Box
        Everything, laid out; displaying the explorer displays this.
    updates : int
        Number of updates done (1 after construction).
    """

    def __init__(self, values: Mapping, caption: str = ""):
        import ipywidgets as w

        missing = set(PARAMETERS) - set(values)
        if missing:
            raise ValueError(f"explorer values missing {sorted(missing)}")
        self.g = float(values["g"])
        self.sliders = {}
        for spec in SLIDERS:
            value = values[spec.name]
            spec.check(value)
            common = dict(
                description=spec.label,
                continuous_update=False,
                style={"description_width": "8.5em"},
                # the column's full width: never squeezed by the figure
                layout=w.Layout(width="100%", min_width="0"),
            )
            if spec.options:
                # Exact float options, labelled compactly.
                value = min(spec.options, key=lambda o: abs(o - value))
                s = w.SelectionSlider(options=[(f"{o:g}", o) for o in spec.options], value=value, **common)
            else:
                s = w.FloatSlider(
                    value=value,
                    min=spec.min,
                    max=spec.max,
                    step=spec.step,
                    readout_format=spec.readout_format,
                    **common,
                )
            s.add_class(f"sam-slider-{spec.name}")
            self.sliders[spec.name] = s
        # At most its native 640 px, else the width it is given (phones): height follows.
        self.image = w.Image(format="png", layout=w.Layout(width="100%", max_width="640px", height="auto"))
        self.image.add_class("sam-figure")
        self.readout = w.HTML()
        self.readout.add_class("sam-readout-box")
        self.renderer = FigureRenderer()
        self.updates = 0
        self.outcome = None
        self.update()
        self.style = w.HTML(EXPLORER_CSS, layout=w.Layout(height="0px", margin="0"))
        controls = w.VBox([self.style, *self.sliders.values()], layout=_controls_layout(w))
        controls.add_class("sam-controls")
        figure = w.Box([self.image], layout=_figure_layout(w))
        figure.add_class("sam-figure-box")
        self.caption = w.HTML(html.escape(caption))
        self.caption.add_class("sam-caption")
        # Side by side when the page is wide enough for both, else the figure under
        # the sliders (flex wrap): no column is ever squeezed below its minimum.
        body = w.Box(
            [controls, figure],
            layout=w.Layout(display="flex", flex_flow="row wrap", align_items="flex-start", width="100%"),
        )
        self.widget = w.VBox([self.caption, body, self.readout], layout=w.Layout(width="100%"))
        self.widget.add_class("sam-explorer")
        for s in self.sliders.values():
            s.observe(self._on_change, names="value")

    @classmethod
    def from_figure(cls, figure_id: str = DEFAULT_FIGURE, *, parameter: str = "figure_id", **overrides) -> Explorer:
        """Start from a catalogue figure (``book/figures.yml``), optionally overriding values.

        An unknown ``figure_id`` raises ``ValueError`` (one line) naming ``parameter`` (the
        explorer template's ``start_figure``) and the known ids."""
        from sam.book.catalogue import get_entry

        entry = _sam_entry(get_entry(figure_id, name=parameter), parameter)
        params = entry.parameters()
        params.pop("figure_id")
        params.update(overrides)
        caption = f"Starting values: catalogue figure {entry.id} ({entry.title}, g = {entry.g:g}\u00a0m/s\u00b2)"
        if overrides:
            caption += ", changed: " + ", ".join(f"{k} = {v:g}" for k, v in overrides.items())
        return cls(params, caption=caption)

    def values(self) -> dict:
        """The current parameters (explorer units), read from the sliders."""
        v = {name: float(s.value) for name, s in self.sliders.items()}
        v["g"] = self.g
        return v

    def update(self) -> Outcome:
        """Simulate with the slider values, redraw the figure, rewrite the readout."""
        outcome = compute(self.values())
        png = self.renderer.render(outcome)
        self.outcome = outcome
        self.image.value = png
        self.readout.value = readout_html(outcome)
        self.updates += 1
        return outcome

    def _on_change(self, change) -> None:
        self.update()

    def png(self) -> bytes:
        """The current figure as PNG bytes."""
        return bytes(self.image.value)

    def _repr_mimebundle_(self, **kwargs):
        # The live widget where a widget manager exists (JupyterLab, Voila, the
        # book's embedded state); the current figure as a static PNG fallback.
        bundle = self.widget._repr_mimebundle_(**kwargs)
        data = bundle[0] if isinstance(bundle, tuple) else bundle
        data = dict(data)
        data["image/png"] = base64.b64encode(self.png()).decode("ascii")
        return data


# --- the static book's explorer (its markup: sam.book.pages.staticexplorer) ---------------


def print_still_html(png: bytes, caption: str = "") -> str:
    """The explorer in print: its figure for the starting values as a still image (``png``, the kernel's figure),
    with ``caption``. Hidden on screen everywhere (its inline style and the ``hidden`` attribute: JupyterLab and
    Voila load no book style sheet); the book's print style sheet (``sam-print.css``) shows it, since neither the
    sliders nor the canvas of the static explorer mean anything on paper."""
    if not isinstance(png, (bytes, bytearray)) or not bytes(png).startswith(b"\x89PNG"):
        raise ValueError("png must be the bytes of a PNG image")
    data = base64.b64encode(bytes(png)).decode("ascii")
    cap = f"<p>{html.escape(caption)}</p>" if caption else ""
    return (
        '<div class="sam-print-only sam-explorer-still" hidden style="display:none">'
        f'<img src="data:image/png;base64,{data}" alt="The explorer\'s figure for its starting values" '
        'style="max-width:100%;height:auto">'
        f"{cap}<p>In the web edition of this book every value can be changed and the orbit is drawn again.</p></div>"
    )


def print_still(explorer: Explorer, figure_id: str = DEFAULT_FIGURE, *, parameter: str = "figure_id"):
    """The explorer's still image for print (:func:`print_still_html`) as an ``IPython.display.HTML``: the
    figure ``explorer`` draws for the starting values of catalogue figure ``figure_id``."""
    from IPython.display import HTML
    from PIL import Image

    from sam.book.catalogue import get_entry

    entry = get_entry(figure_id, name=parameter)
    buf = io.BytesIO()  # the widget's PNG, in 64 colours: a line drawing, a quarter of the bytes
    Image.open(io.BytesIO(explorer.png())).convert("RGB").quantize(colors=64).save(buf, format="PNG", optimize=True)
    return HTML(
        print_still_html(
            buf.getvalue(), caption=f"The explorer's figure for its starting values, those of the figure {entry.title}."
        )
    )


def static_explorer(figure_id: str = DEFAULT_FIGURE, *, parameter: str = "figure_id", **overrides):
    """The static explorer for catalogue figure ``figure_id``, as an ``IPython.display.HTML``.

    Displayed by ``notebooks/explorer.ipynb`` beside the kernel's :class:`Explorer`;
    only one of the two is visible in any place
    (:func:`sam.book.pages.staticexplorer.static_explorer_html`). An unknown
    ``figure_id`` raises ``ValueError`` (one line) naming ``parameter`` (the template's ``start_figure``).
    """
    from IPython.display import HTML

    from sam.book.catalogue import get_entry

    entry = _sam_entry(get_entry(figure_id, name=parameter), parameter)
    params = entry.parameters()
    params.pop("figure_id")
    params.update(overrides)
    caption = f"Starting values: those of the figure {entry.title} (g = {entry.g:g}\u00a0m/s\u00b2)"
    return HTML(static_explorer_html(params, caption=caption))


# --- the Voila app -----------------------------------------------------------------


def free_port(preferred: int | None = None, host: str = "127.0.0.1") -> int:
    """``preferred`` if it can be bound on ``host``, else a free port chosen by the OS."""
    if preferred is not None:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            # as the server will (tornado sets SO_REUSEADDR): a port in TIME_WAIT is free
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind((host, preferred))
                return preferred
            except OSError:
                pass
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def voila_command(port: int, notebook: Path = NOTEBOOK, host: str = "127.0.0.1") -> list:
    """The Voila command line serving ``notebook`` on ``host:port`` (no browser, no CDN)."""
    if not 1 <= int(port) <= 65535:
        raise ValueError(f"port must be in [1, 65535] (got {port!r})")
    return [
        sys.executable,
        "-m",
        "voila",
        str(notebook),
        "--no-browser",
        f"--port={int(port)}",
        f"--Voila.ip={host}",
        "--Voila.port_retries=0",
        f"--template={VOILA_TEMPLATE}",
    ]


def voila_env(base: Mapping | None = None) -> dict:
    """Environment for Voila: our template directory first on ``JUPYTER_PATH``."""
    env = dict(os.environ if base is None else base)
    paths = [str(VOILA_DATA_DIR)] + [p for p in env.get("JUPYTER_PATH", "").split(os.pathsep) if p]
    env["JUPYTER_PATH"] = os.pathsep.join(paths)
    env.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    return env


def start_voila(port: int, notebook: Path = NOTEBOOK, host: str = "127.0.0.1", **popen_kwargs):
    """Start Voila as a subprocess in its own session (kill it with :func:`stop_process`).

    Voila dies with this process, however it ends (``kill -9`` included:
    ``PR_SET_PDEATHSIG`` on Linux, :func:`sam.core.children.preexec`), and its
    kernels with Voila (ipykernel exits when the process that started it is
    gone). Call it from the main thread, or a thread that outlives Voila.
    Returns ``(process, url)``; does not wait for the server to answer.
    """
    import signal

    from sam.core.children import preexec

    popen_kwargs.setdefault("preexec_fn", preexec(signal.SIGTERM))
    proc = subprocess.Popen(
        voila_command(port, notebook, host),
        env=voila_env(),
        cwd=str(Path(notebook).parent),
        start_new_session=True,
        **popen_kwargs,
    )
    return proc, f"http://{host}:{int(port)}/"


def wait_for_http(url: str, timeout: float = 60.0, proc=None) -> None:
    """Poll ``url`` until it answers (any HTTP status), ``proc`` exits, or ``timeout`` s pass."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"server exited with status {proc.returncode} before answering {url}")
        try:
            # Voila's tree of static files answers at once; the notebook page itself
            # waits for the kernel, so probe a cheap URL.
            with urllib.request.urlopen(url.rstrip("/") + "/voila/static/", timeout=5):
                return
        except urllib.error.HTTPError:
            return
        except OSError as exc:
            last = exc
        time.sleep(0.25)
    raise TimeoutError(f"{url} did not answer within {timeout} s (last error: {last})")


def stop_process(proc, timeout: float = 10.0) -> None:
    """Stop ``proc`` and its process group (SIGTERM, then SIGKILL)."""
    import signal

    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=timeout)


def _stop_on_signal(signum, frame):
    raise KeyboardInterrupt


def _serve(args) -> int:
    import signal

    wanted = args.port or DEFAULT_PORT
    port = free_port(wanted)
    if port != wanted:
        if args.port is not None:  # the user asked for this port: do not move silently
            print(
                f"python -m sam book explore: error: --port {wanted} is taken (another server listens "
                f"there); stop it, choose another --port, or omit --port to use a free one",
                file=sys.stderr,
            )
            return 2
        print(f"port {wanted} is taken; using {port}", file=sys.stderr)
    # Ctrl-C (even if SIGINT was ignored on entry, as under `make ... &`), SIGTERM and
    # SIGHUP stop Voila: it runs in its own session, so we stop it here (and kill -9 of
    # this process stops it too: start_voila makes it die with us).
    signal.signal(signal.SIGINT, _stop_on_signal)
    signal.signal(signal.SIGTERM, _stop_on_signal)
    signal.signal(signal.SIGHUP, _stop_on_signal)  # the terminal closed: stop Voila too
    proc, url = start_voila(port)
    try:
        wait_for_http(url, timeout=120, proc=proc)
        print(f"The SAM explorer (Voila) is running at {url}  (Ctrl-C stops it)", flush=True)
        return proc.wait()
    except KeyboardInterrupt:
        return 0
    except (RuntimeError, TimeoutError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        stop_process(proc)


def main(argv=None, prog: str = "python -m sam book explore") -> int:
    """``python -m sam book explore [--port N]``: the explorer as a Voila app on 127.0.0.1."""
    from sam.core.argparsing import Parser

    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["serve"]:  # the module's own command line: ``python -m sam book explore``
        argv = argv[1:]
    p = Parser(prog=prog, description=main.__doc__)  # one-line errors, no usage block
    p.add_argument(
        "--port",
        type=int,
        default=None,
        help=f"TCP port (1-65535); refused if taken. Without --port: {DEFAULT_PORT}, or a free one if that is taken",
    )
    args = p.parse_args(argv)
    if args.port is not None and not 1 <= args.port <= 65535:
        p.exit(2, f"error: --port must be in [1, 65535] (got {args.port})\n")
    return _serve(args)


if __name__ == "__main__":
    sys.exit(main())
