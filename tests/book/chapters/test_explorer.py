"""The explorer: its pure parts, the widgets in process, and the notebook in a real kernel."""

from __future__ import annotations

import hashlib
import html
import json
import math
import re

import nbformat
import pytest

import sam
from sam.book.catalogue import load_catalogue
from sam.book.chapters import explorer as ex
from sam.book.pages import staticexplorer as SE
from sam.core.trajectory import paper_message

# mu = 6 launched at 30 deg with no threshold overflows at the pivot.
OVERFLOW = dict(mu=6.0, theta0=30.0, threshold=0.0)


def _values(**kw):
    return {**ex.Explorer.from_figure(SE.DEFAULT_FIGURE).values(), **kw}


def _simulate(v):
    """A fresh ``sam.simulate`` of explorer values (degrees), written out here."""
    return sam.simulate(
        v["mu"],
        theta0=math.radians(v["theta0"]),
        r0=v["r0"],
        rdot0=v["rdot0"],
        thetadot0=math.radians(v["thetadot0"]),
        g=v["g"],
        t_max=v["t_max"],
        dt=v["dt"],
        threshold=v["threshold"],
    )


def _field(readout: str, name: str) -> str:
    m = re.search(rf'<tr data-field="{name}">.*?<td class="sam-value">(.*?)</td>', readout)
    assert m, f"no {name!r} row in the readout"
    return html.unescape(m.group(1))


# --- pure parts -------------------------------------------------------------------


def test_every_catalogue_figure_fits_the_sliders():
    for entry in load_catalogue():
        for spec in SE.SLIDERS:
            spec.check(getattr(entry, spec.name))


def test_slider_range_check_names_the_parameter():
    spec = {s.name: s for s in SE.SLIDERS}
    with pytest.raises(ValueError, match="mu must be in"):
        spec["mu"].check(1000.0)
    with pytest.raises(ValueError, match="dt must be one of"):
        spec["dt"].check(0.003)
    with pytest.raises(ValueError, match="theta0"):
        ex.Explorer.from_figure(SE.DEFAULT_FIGURE, theta0=400.0)


def test_compute_agrees_with_simulate():
    v = _values(mu=3.3, theta0=-45.0, t_max=30.0)
    out = ex.compute(v)
    ref = _simulate(v)
    assert out.error == ""
    assert out.trajectory.status == ref.status and out.trajectory.t_end == ref.t_end
    assert (out.trajectory.state == ref.state).all()
    fields = ex.readout_fields(out)
    assert fields["status"][1] == ref.status
    assert fields["t_end"][1].startswith(f"{ref.t_end:.3f}\u00a0s")
    assert fields["message"][1] == ref.message
    assert fields["energy_drift"][1] == ex.powers(f"{ref.energy_drift():.3e}")
    assert "e-" not in fields["energy_drift"][1] and "\u00d7 10" in fields["energy_drift"][1]


def test_invalid_combination_goes_to_the_readout_not_a_traceback():
    out = ex.compute(_values(t_max=0.001, dt=0.01))
    assert out.trajectory is None
    assert "dt must be < t_max" in out.error
    fields = ex.readout_fields(out)
    assert fields["status"][1] == "invalid parameters"
    assert "dt must be < t_max" in fields["error"][1]
    assert "dt must be &lt; t_max" in ex.readout_html(out)  # escaped
    png = ex.FigureRenderer().render(out)  # draws a note, does not raise
    assert png.startswith(b"\x89PNG")


def test_overflow_shows_the_papers_message_and_no_curve():
    v = _values(**OVERFLOW)
    out = ex.compute(v)
    assert out.trajectory.status == "overflow"
    msg = paper_message("overflow", out.trajectory.t_end, out.trajectory.config, v["r0"])
    assert ex.readout_fields(out)["message"][1] == msg
    renderer = ex.FigureRenderer()
    renderer.render(out)
    assert len(renderer.ax.lines) == 0  # plotting abandoned, as in the paper
    renderer.render(ex.compute(_values()))
    # the orbit and, for this start from rest, its energy bound dashed
    assert [ln.get_linestyle() for ln in renderer.ax.lines] == ["-", "--"]


def test_equilibrium_warning_is_shown():
    out = ex.compute(_values(theta0=0.0, thetadot0=0.0))
    assert "equilibrium" in ex.readout_fields(out)["warnings"][1]


def test_reused_figure_draws_the_same_bytes_as_a_fresh_one():
    # The renderer reuses its axes; nothing of one update may leak into the next.
    renderer = ex.FigureRenderer()
    cases = [
        _values(t_max=20.0),
        _values(mu=8.3, theta0=-90.0, t_max=20.0),
        _values(**OVERFLOW),
        _values(mu=0.9, theta0=-90.0, t_max=20.0),
        _values(t_max=0.001, dt=0.01),
        _values(mu=21.0, r0=3.0, t_max=20.0),
    ]
    pngs = []
    for v in cases:
        out = ex.compute(v)
        pngs.append(renderer.render(out))
        assert pngs[-1] == ex.FigureRenderer().render(out), v
    assert len(set(pngs)) == len(cases)


# --- widgets in this process ------------------------------------------------------


def test_widget_update_in_process():
    e = ex.Explorer.from_figure(SE.DEFAULT_FIGURE)
    assert e.updates == 1
    png0, html0 = e.png(), e.readout.value
    e.sliders["dt"].value = 0.002
    assert e.updates == 2 and e.outcome.trajectory.config.dt == 0.002
    assert e.png() != png0 and e.readout.value != html0
    e.sliders["threshold"].value = 0.0
    e.sliders["theta0"].value = OVERFLOW["theta0"]
    e.sliders["mu"].value = OVERFLOW["mu"]
    assert _field(e.readout.value, "status") == "overflow"
    bundle = e._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle and "image/png" in bundle


# --- the Voila launcher (no server started here) ------------------------------------


def test_voila_command_and_template():
    cmd = ex.voila_command(12345)
    assert "--Voila.ip=127.0.0.1" in cmd and "--port=12345" in cmd and "--no-browser" in cmd
    assert f"--template={ex.VOILA_TEMPLATE}" in cmd and str(ex.NOTEBOOK) in cmd
    tpl = ex.VOILA_DATA_DIR / "voila" / "templates" / ex.VOILA_TEMPLATE / "index.html.j2"
    assert "cdn.jsdelivr.net" in tpl.read_text()  # the links it filters out
    assert ex.voila_env({"JUPYTER_PATH": "/x"})["JUPYTER_PATH"].split(":") == [str(ex.VOILA_DATA_DIR), "/x"]
    with pytest.raises(ValueError, match="port"):
        ex.voila_command(0)


def test_serve_rejects_a_bad_port():
    with pytest.raises(SystemExit) as exc:
        ex.main(["serve", "--port", "70000"])
    assert exc.value.code == 2


def test_free_port_prefers_the_given_one_unless_it_is_taken():
    import socket

    p = ex.free_port()
    assert ex.free_port(p) == p
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", p))
        listener.listen()
        assert ex.free_port(p) != p


# --- the notebook in a real kernel -------------------------------------------------


_QUERY = """
import hashlib as _h, json as _j
print(_j.dumps({"readout": explorer.readout.value, "png": _h.sha256(explorer.image.value).hexdigest(),
                "values": explorer.values(), "updates": explorer.updates}))
"""


def _in_kernel(client, nb, code):
    """Run ``code`` + a state query in the notebook's kernel; return the query's JSON."""
    cell = nbformat.v4.new_code_cell(code + "\n" + _QUERY)
    nb.cells.append(cell)
    client.execute_cell(cell, len(nb.cells) - 1)
    errors = [o for o in cell.outputs if o.output_type == "error"]
    assert not errors, errors
    text = "".join(o.text for o in cell.outputs if o.output_type == "stream" and o.name == "stdout")
    return json.loads(text.strip().splitlines()[-1])


@pytest.mark.slow
def test_notebook_sliders_in_a_live_kernel():
    from nbclient import NotebookClient

    nb = nbformat.read(ex.NOTEBOOK, as_version=4)
    client = NotebookClient(
        nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(ex.NOTEBOOK.parent)}}
    )
    with client.setup_kernel():
        for i, cell in enumerate(list(nb.cells)):
            if cell.cell_type == "code":
                client.execute_cell(cell, i)
                assert not [o for o in cell.outputs if o.output_type == "error"]
        shown = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "execute_result"]
        assert any("application/vnd.jupyter.widget-view+json" in o.data for o in shown)

        start = _in_kernel(client, nb, "")
        assert start["updates"] == 1
        changed = _in_kernel(client, nb, "explorer.sliders['mu'].value = 3.3")
        overflow = _in_kernel(
            client,
            nb,
            "explorer.sliders['threshold'].value = 0.0\n"
            f"explorer.sliders['theta0'].value = {OVERFLOW['theta0']}\n"
            f"explorer.sliders['mu'].value = {OVERFLOW['mu']}",
        )
        client.set_widgets_metadata()
    # The kernel reported widget state (what the book embeds).
    assert "application/vnd.jupyter.widget-state+json" in nb.metadata["widgets"]

    for got in (start, changed, overflow):
        v = got["values"]
        ref = _simulate(v)  # a fresh run in this process
        assert _field(got["readout"], "status") == ref.status
        assert _field(got["readout"], "t_end").startswith(f"{ref.t_end:.3f}\u00a0s")
        assert _field(got["readout"], "message") == ref.message
        expected = ex.compute(v)
        assert got["readout"] == ex.readout_html(expected)
        assert got["png"] == hashlib.sha256(ex.FigureRenderer().render(expected)).hexdigest()

    assert changed["values"] == {**start["values"], "mu": 3.3}
    assert changed["updates"] == 2
    assert changed["png"] != start["png"] and changed["readout"] != start["readout"]
    assert _field(overflow["readout"], "status") == "overflow"
    assert overflow["png"] != changed["png"]


# --- the executed copy the book renders --------------------------------------------

GENERATED = ex.REPO_ROOT / "book" / "generated" / "explorer.ipynb"


@pytest.mark.build
def test_book_copy_embeds_the_widget_state_of_the_default_figure():
    import base64

    import buildkit

    buildkit.require(GENERATED.exists(), f"{GENERATED.relative_to(ex.REPO_ROOT)} not built (make book)")
    nb = nbformat.read(GENERATED, as_version=4)
    state = nb.metadata["widgets"]["application/vnd.jupyter.widget-state+json"]["state"]
    images = [m for m in state.values() if m["model_name"] == "ImageModel"]
    htmls = [m["state"]["value"] for m in state.values() if m["model_name"] == "HTMLModel"]
    assert len(images) == 1
    (buf,) = images[0]["buffers"]
    assert buf["path"] == ["value"] and buf["encoding"] == "base64"
    start = ex.compute(ex.Explorer.from_figure(SE.DEFAULT_FIGURE).values())
    assert base64.b64decode(buf["data"]) == ex.FigureRenderer().render(start)
    assert ex.readout_html(start) in htmls
    views = [
        o
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if "application/vnd.jupyter.widget-view+json" in o.get("data", {})
    ]
    assert len(views) == 1 and views[0]["data"]["application/vnd.jupyter.widget-view+json"]["model_id"] in state


def test_layout_wraps_and_carries_its_styles():
    """The explorer's own layout: sliders and figure in one wrapping flex row, the slider
    column at least 360 px (or the whole width), the figure at most its native 640 px;
    the narrow-column styles travel inside the widget, so they are saved with its state.
    No "needs a kernel" note: the static book hides these widgets (next test)."""
    e = ex.Explorer.from_figure(SE.DEFAULT_FIGURE)
    caption, body, readout = e.widget.children
    controls, figure = body.children
    assert body.layout.display == "flex" and body.layout.flex_flow == "row wrap"
    assert controls.layout.min_width == "min(360px, 100%)" and figure.layout.max_width == "640px"
    assert e.image.layout.width == "100%" and e.image.layout.max_width == "640px"
    assert controls.children[0] is e.style and "@container sam-controls" in e.style.value
    assert list(controls.children[1:]) == list(e.sliders.values())
    assert "sam-explorer" in e.widget._dom_classes


def test_static_markup_is_hidden_where_the_kernel_runs_and_swapped_in_the_book():
    """The browser's explorer is hidden inline (JupyterLab, Voila); the book's own stylesheet
    shows it and hides the kernel's widgets, so a static page never shows sliders that
    cannot move the figure. Its sliders are the kernel's (same names, ranges, steps) and
    start at the catalogue figure's values."""
    v = ex.Explorer.from_figure(SE.DEFAULT_FIGURE).values()
    markup = ex.static_explorer(SE.DEFAULT_FIGURE).data
    assert markup.startswith('<div class="sam-static-explorer" hidden style="display:none"')
    css = SE.STATIC_CSS.read_text(encoding="utf-8")
    assert re.search(r"^\.sam-static-explorer\s*\{\s*display:\s*block\s*!important", css, re.M)
    assert re.search(r"^\.sam-explorer\s*\{\s*display:\s*none\s*!important", css, re.M)
    config = ex.REPO_ROOT.joinpath("_config.yml").read_text(encoding="utf-8")
    assert SE.STATIC_CSS.name in config and SE.STATIC_JS.name in config and SE.STATIC_JS.exists()
    cfg = json.loads(html.unescape(re.search(r'data-sam-explorer="([^"]*)"', markup).group(1)))
    assert [s["name"] for s in cfg["sliders"]] == [s.name for s in SE.SLIDERS]
    for s, spec in zip(cfg["sliders"], SE.SLIDERS, strict=True):
        assert s["value"] == v[spec.name]
        if spec.options:
            assert s["options"] == list(spec.options)
        else:
            assert (s["min"], s["max"], s["step"]) == (spec.min, spec.max, spec.step)
        assert f'type="range" id="sam-js-{spec.name}"' in markup and f'id="sam-js-{spec.name}-value"' in markup
    assert cfg["g"] == v["g"]
    # a sensible arrow step: mu from 2.4 to 10 in fewer than 1,000 presses
    assert (10 - 2.4) / {s.name: s for s in SE.SLIDERS}["mu"].step < 1000
    with pytest.raises(ValueError, match="mu must be in"):
        SE.static_explorer_html({**v, "mu": 1000.0})


def test_no_page_of_the_explorer_tells_its_reader_to_clone_the_repository():
    nb = nbformat.read(ex.NOTEBOOK, as_version=4)
    text = "\n".join(c.source for c in nb.cells) + ex.static_explorer(SE.DEFAULT_FIGURE).data
    assert "clone" not in text.lower()


@pytest.mark.parametrize(
    "values",
    [dict(mu=3.3, theta0=-45.0, t_max=30.0), dict(mu=0.5, theta0=90.0, t_max=5.0), dict(mu=10.0, theta0=-90.0)],
    ids=["bounded", "no-bound", "singular"],
)
def test_the_readout_is_in_the_readers_words(values):
    """No e-notation, no code names (t_end, r_max, mu <=) in the readout a reader sees; the paper's message and
    the warnings are the program's own words and are shown as printed."""
    fields = ex.readout_fields(ex.compute(_values(**values)))
    for name, (label, text) in fields.items():
        assert "_" not in label, (name, label)
        if name in ("message", "warnings"):
            continue
        assert not re.search(r"\de[+-]?\d", text), (name, text)
        assert not re.search(r"\b(t_end|t_max|r_max|mu|theta0)\b|<=", text), (name, text)


@pytest.mark.parametrize(
    "text, want",
    [
        ("6.723e-09", "6.723 \u00d7 10\u207b\u2079"),
        ("1e+20", "10\u00b2\u2070"),
        ("0.000e+00 and -0.0e+00", "0 and 0"),
        ("1.230e-02", "0.01230"),
        ("2.500e+00", "2.500"),
        ("-1.5e-07 m", "-1.5 \u00d7 10\u207b\u2077 m"),
        ("dt = 0.001 s", "dt = 0.001 s"),
    ],
)
def test_powers_writes_e_notation_as_powers_of_ten(text, want):
    assert ex.powers(text) == want
