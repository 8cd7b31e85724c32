"""The explorer's sliders and the static book's explorer page (JavaScript, no kernel).

Both explorers, the kernel's (:class:`sam.book.chapters.explorer.Explorer`: ipywidgets, in
JupyterLab and Voila) and the browser's (``book/_static/sam-explorer.js``, in the static book),
offer the same sliders: :data:`SLIDERS` (one :class:`SliderSpec` per run parameter of
:data:`PARAMETERS`, with the steps :data:`DT_OPTIONS` for ``dt``), starting by default from the
catalogue figure :data:`DEFAULT_FIGURE`. This module holds them and assembles the browser's
explorer: its configuration (:func:`static_explorer_config`), its markup
(:func:`static_explorer_html`, which ``notebooks/explorer.ipynb`` displays through
:func:`sam.book.chapters.explorer.static_explorer`) and a whole page with it alone
(:func:`standalone_page`, for the browser test and the benchmark, which need no book build).
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass

from sam.analysis.robustness import STEP_FACTORS
from sam.analysis.vocabulary import T_MAX_SYMBOL
from sam.core import runspec
from sam.core.paths import REPO_ROOT

__all__ = [
    "SliderSpec",
    "SLIDERS",
    "DT_OPTIONS",
    "PARAMETERS",
    "DEFAULT_FIGURE",
    "slider_unit",
    "STATIC_DIR",
    "STATIC_JS",
    "STATIC_CSS",
    "static_explorer_config",
    "static_explorer_html",
    "standalone_page",
]

#: The steps offered for ``dt`` (s), a SelectionSlider: every rung of the robustness study's ladder at the paper's
#: step (:data:`sam.analysis.robustness.STEP_FACTORS` times :data:`sam.core.runspec.DT`: 2, 1, 0.5, 0.25 and
#: 0.1 ms, so that a reader can redo the ladder of a figure's robustness table), 0.2 ms, and coarser steps to see
#: the method fail. The ladder's extra rungs (0.05 and 0.025 ms, :data:`sam.analysis.robustness.EXTRA_FACTORS`)
#: are left out: an 80-s run at them holds 1.6 and 3.2 million states, too many for a phone's browser.
DT_OPTIONS = tuple(sorted({round(runspec.DT * f, 12) for f in STEP_FACTORS} | {2e-4, 5e-3, 1e-2}))

#: Parameters of a run, in the explorer's (and the catalogue's) units and order:
#: angles in degrees, thetadot0 in degrees/s, everything else SI (:mod:`sam.core.runspec`).
PARAMETERS = runspec.TEMPLATE_ORDER

#: The catalogue figure (``book/figures.yml``) the sliders start from by default.
DEFAULT_FIGURE = "wiki-mu2.394"


@dataclass(frozen=True)
class SliderSpec:
    """One slider: name (a :data:`PARAMETERS` entry), label, unit and range.

    The unit is the parameter's display unit in :mod:`sam.core.runspec` (empty for a
    dimensionless one, :func:`slider_unit`); the range is the explorer's own and
    lies inside the parameter's allowed range (a test checks it).

    ``options`` set means a ``SelectionSlider`` over those values; otherwise a
    ``FloatSlider`` from ``min`` to ``max`` in steps of ``step``.
    """

    name: str
    label: str
    unit: str
    min: float = 0.0
    max: float = 1.0
    step: float = 0.1
    readout_format: str = ".3f"
    options: tuple = ()

    def __post_init__(self):
        if self.name not in PARAMETERS:
            raise ValueError(f"slider name must be one of {PARAMETERS} (got {self.name!r})")
        if not self.options and not (self.min < self.max and 0 < self.step <= self.max - self.min):
            raise ValueError(f"slider {self.name!r}: need min < max and 0 < step <= max - min")

    def check(self, value) -> None:
        """Raise ``ValueError`` if ``value`` is outside this slider's range."""
        if self.options:
            if not any(math.isclose(value, o, rel_tol=1e-12) for o in self.options):
                raise ValueError(f"{self.name} must be one of {self.options} for the explorer (got {value!r})")
        elif not self.min <= value <= self.max:
            raise ValueError(
                f"{self.name} must be in [{self.min:g}, {self.max:g}] {self.unit} for the explorer (got {value!r})"
            )


def slider_unit(name: str) -> str:
    """The unit a slider shows for run parameter ``name``: its display unit
    (:mod:`sam.core.runspec`), empty for a dimensionless one (mu, threshold)."""
    p = runspec.parameter(name)
    return "" if p.display_unit == "-" or p.display_unit.startswith("fraction") else p.display_unit


#: The sliders, in display order. Ranges cover every catalogue figure.
SLIDERS = (
    SliderSpec("mu", "\u03bc = M/m", slider_unit("mu"), 0.05, 30.0, 0.01, ".3f"),
    SliderSpec("theta0", "\u03b8\u2080 (\u00b0)", slider_unit("theta0"), -180.0, 180.0, 0.5, ".1f"),
    SliderSpec("r0", "r\u2080 (m)", slider_unit("r0"), 0.01, 5.0, 0.01, ".2f"),
    SliderSpec("rdot0", "\u1e59\u2080 (m/s)", slider_unit("rdot0"), -10.0, 10.0, 0.01, ".2f"),
    SliderSpec("thetadot0", "\u03b8\u0307\u2080 (\u00b0/s)", slider_unit("thetadot0"), -720.0, 720.0, 1.0, ".0f"),
    SliderSpec("t_max", f"{T_MAX_SYMBOL} (s)", slider_unit("t_max"), 0.5, 200.0, 0.5, ".1f"),
    SliderSpec("dt", "\u0394t (s)", slider_unit("dt"), options=DT_OPTIONS),
    SliderSpec("threshold", "threshold (\u00d7r\u2080)", slider_unit("threshold"), 0.0, 0.9, 0.001, ".3f"),
)


# --- the static book's explorer (JavaScript, no kernel) -------------------------------

#: Where the book's own static files live (``html_static_path`` in ``_config.yml``).
STATIC_DIR = REPO_ROOT / "book" / "_static"
#: The browser's explorer: the paper's RK4, the readout and the polar figure in plain
#: JavaScript, served with the book (no CDN, no package download).
STATIC_JS = STATIC_DIR / "sam-explorer.js"
#: Its styles; they also hide the kernel widgets in the static book.
STATIC_CSS = STATIC_DIR / "sam-explorer.css"
#: Prefix of the element ids of the static explorer (one per page).
_JS_ID = "sam-js-"


def _number_text(x: float) -> str:
    """A value as the number box shows it: Python's shortest repr, integers without ``.0``."""
    x = float(x)
    return str(int(x)) if x.is_integer() and abs(x) < 1e15 else repr(x)


def static_explorer_config(values: Mapping) -> dict:
    """The static explorer's configuration: ``g`` and one entry per :data:`SLIDERS` spec.

    Each entry holds the spec (name, label, unit, min, max, step, options) and the
    starting value; ``sam-explorer.js`` reads it from the markup's
    ``data-sam-explorer`` attribute, so the browser's sliders have the same ranges
    and steps as the kernel's.
    """
    missing = set(PARAMETERS) - set(values)
    if missing:
        raise ValueError(f"explorer values missing {sorted(missing)}")
    sliders = []
    for spec in SLIDERS:
        value = float(values[spec.name])
        spec.check(value)
        entry = {"name": spec.name, "label": spec.label, "unit": spec.unit, "value": value}
        if spec.options:
            entry["options"] = [float(o) for o in spec.options]
        else:
            entry.update(min=float(spec.min), max=float(spec.max), step=float(spec.step))
        sliders.append(entry)
    return {"g": float(values["g"]), "sliders": sliders}


def static_explorer_html(values: Mapping, caption: str = "") -> str:
    """The static explorer's markup: sliders with number boxes, a canvas, a readout table.

    Hidden by its inline style (and the ``hidden`` attribute) wherever the book's
    stylesheet ``sam-explorer.css`` is not loaded, i.e. in JupyterLab and Voila,
    where the kernel's :class:`sam.book.chapters.explorer.Explorer` runs; in the static book that stylesheet
    shows it and hides the kernel widgets, and ``sam-explorer.js`` brings it to life.

    Parameters
    ----------
    values : mapping
        Starting values of :data:`PARAMETERS` (explorer units), each inside its slider's range.
    caption : str, optional
        A line above the sliders.
    """
    cfg = static_explorer_config(values)
    rows = []
    for s in cfg["sliders"]:
        name, label = s["name"], html.escape(s["label"])
        rid, bid = f"{_JS_ID}{name}", f"{_JS_ID}{name}-value"
        if "options" in s:
            index = min(range(len(s["options"])), key=lambda k: abs(s["options"][k] - s["value"]))
            rng = f'min="0" max="{len(s["options"]) - 1}" step="1" value="{index}"'
            box = f'min="{s["options"][0]!r}" max="{s["options"][-1]!r}"'
        else:
            rng = f'min="{s["min"]!r}" max="{s["max"]!r}" step="{s["step"]!r}" value="{s["value"]!r}"'
            box = f'min="{s["min"]!r}" max="{s["max"]!r}"'
        rows.append(
            f'<div class="sam-js-row sam-js-slider-{name}"><label for="{rid}">{label}</label>'
            f'<input type="range" id="{rid}" data-name="{name}" {rng}>'
            f'<input type="number" id="{bid}" data-name="{name}" {box} step="any" '
            f'value="{_number_text(s["value"])}" inputmode="decimal" aria-label="{label}, typed value"></div>'
        )
    config = html.escape(json.dumps(cfg, ensure_ascii=True), quote=True)
    cap = f'<p class="sam-js-caption">{html.escape(caption)}</p>' if caption else ""
    return (
        f'<div class="sam-static-explorer" hidden style="display:none" data-sam-explorer="{config}">'
        '<p class="sam-js-note sam-screen-only">Drag a slider, press an arrow key on it (one step), or type '
        "a value in its box and press Enter: the orbit is computed again in this page and redrawn.</p>"
        '<p class="sam-js-note sam-print-only">The explorer as the web edition of this book draws it, '
        "for the values listed with it; there every value can be changed.</p>"
        f"{cap}"
        '<div class="sam-js-body">'
        f'<div class="sam-js-controls">{"".join(rows)}</div>'
        '<div class="sam-js-figure-box"><canvas class="sam-js-figure" width="640" height="576" role="img" '
        'aria-label="The paper\'s polar figure of the orbit for the values of the sliders"></canvas></div>'
        "</div>"
        '<table class="sam-js-readout" aria-live="polite"></table>'
        "<noscript><p>This explorer needs JavaScript, which is switched off in this browser.</p></noscript>"
        "</div>"
    )


def standalone_page(values: Mapping | None = None, static_url: str | None = None, caption: str = "") -> str:
    """A whole HTML page with the static explorer alone, as the book page has it.

    The page loads ``sam-explorer.css`` and ``sam-explorer.js`` from ``static_url``
    (default: ``book/_static`` of this repository as a ``file://`` address). Used by
    the browser test and the benchmark, which need no book build. Its column is at most
    688 px wide, as the book's text column on a 1280 px screen.
    """
    if values is None:
        from sam.book.catalogue import get_entry

        values = get_entry(DEFAULT_FIGURE).parameters()
        values.pop("figure_id")
    base = (static_url or STATIC_DIR.as_uri()).rstrip("/")
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        "<title>The SAM explorer</title>"
        f'<link rel="stylesheet" href="{base}/{STATIC_CSS.name}">'
        f'<script src="{base}/{STATIC_JS.name}" defer></script>'
        "<style>body { font-family: sans-serif; margin: 0 auto; padding: 0 12px; max-width: 688px; }</style>"
        "</head><body><h1>Interactive explorer</h1>"
        f"{static_explorer_html(values, caption=caption)}</body></html>"
    )
