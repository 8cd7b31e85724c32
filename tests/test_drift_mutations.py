"""Proof by mutation: the drift gate fails on deliberately altered builds, naming the figure.

Each altered build comes from the real generator path: ``python -m
sam.bookbuild --only ID --outdir DIR --no-html --no-chapters`` executes
``notebooks/trajectory.ipynb`` with papermill for the affected entry,

* for a catalogue mutation with ``--catalogue`` pointing at an altered copy
  of ``book/figures.yml``;
* for a code mutation from a patched copy of the ``sam/`` sources (with the
  template and catalogue) that is first on ``PYTHONPATH`` of the build and
  therefore of its kernel (papermill's kernel inherits the environment and
  runs in the output folder, so the checkout's ``sam`` is not on its path),
  with ``NUMBA_CACHE_DIR`` in a temporary folder.

The other outputs of the real build (``book/generated``) are linked into the
altered build folder, so the gate sees a complete build with one altered
entry. A control runs the same patched-copy path with an unpatched copy and
must pass. The figure of each mutation is one where its effect is real (see
``MUTATIONS``). The real build must exist (``make test`` builds it first);
without it these tests skip, or fail under ``SAM_REQUIRE_BUILD=1`` / ``CI``.
"""
import copy
import json
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml

from sam import drift
from sam.catalogue import CATALOGUE_PATH, REPO_ROOT

PY = sys.executable
pytestmark = pytest.mark.build

#: Catalogue mutations: name -> (figure, change(entry, defaults)); why this figure in the comment.
CATALOGUE_MUTATIONS = {
    # any figure: a 0.1 % change of mu moves the orbit at once
    "mu": ("pivot-mu2", lambda f, d: f.update(mu=f["mu"] * 1.001)),
    # a figure with a finite horizon: at it, dt and dt/2 differ by 1e-6, so dt
    # and 2 dt differ by ~16 times that before it
    "dt": ("paper-mu25", lambda f, d: f.update(dt=2 * f.get("dt", d["dt"]))),
    # a figure that goes singular (at 1.353 s): a larger threshold stops it earlier
    "threshold": ("paper-mu10", lambda f, d: f.update(threshold=0.02)),
}

#: Code mutations: name -> (figure, file, old text, new text). Each old text
#: must occur exactly once in the checkout's source.
CODE_MUTATIONS = {
    # an asymmetric figure (its mirror image differs by RMS ~46)
    "sign": ("pivot-mu6", "figures.py", "PAPER_SIGN = -1.0", "PAPER_SIGN = 1.0"),
    # the 2 of the Coriolis term of thetaddot, 1e-6 relative; on this figure the
    # drift exceeds 1e-6 at t ~ 0.93 s, before its horizon (the whole 1.23 s run)
    "coefficient": (
        "pivot-mu3-heart",
        "model.py",
        "(2 * ((radiusdot) * (thetadot)) / radius)",
        "(2.000002 * ((radiusdot) * (thetadot)) / radius)",
    ),
    # any figure: the picture turns upside down
    "zero": ("pivot-mu3-teardrop", "figures.py", 'PAPER_ZERO_LOCATION = "S"', 'PAPER_ZERO_LOCATION = "N"'),
    # the control: the same patched-copy path, nothing changed
    "control": ("pivot-mu6", None, None, None),
}

MISSING = "gallery-mu3"


def require_build():
    """Skip when no build exists (fail under SAM_REQUIRE_BUILD=1 or CI); a partial build is gated."""
    if not drift.build_present():
        msg = f"no book build in {drift.GENERATED_DIR}; run `make book` first (make test does)"
        if os.environ.get("SAM_REQUIRE_BUILD") == "1" or os.environ.get("CI"):
            pytest.fail(msg + "; required because SAM_REQUIRE_BUILD=1 or CI is set")
        pytest.skip(msg)


def _bookbuild(ids, outdir, *, cwd, env=None, catalogue=None):
    cmd = [PY, "-m", "sam.bookbuild", "--outdir", str(outdir), "--no-html", "--no-chapters", "--jobs", "1"]
    for i in ids:
        cmd += ["--only", i]
    if catalogue is not None:
        cmd += ["--catalogue", str(catalogue)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env={**os.environ, **(env or {})}, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    return time.perf_counter() - t0


def _patched_tree(root: Path, file, old, new) -> Path:
    """A copy of sam/, the template and the catalogue, with one source edit."""
    shutil.copytree(REPO_ROOT / "sam", root / "sam", ignore=shutil.ignore_patterns("__pycache__"))
    (root / "notebooks").mkdir()
    shutil.copyfile(REPO_ROOT / "notebooks" / "trajectory.ipynb", root / "notebooks" / "trajectory.ipynb")
    (root / "book").mkdir()
    shutil.copyfile(CATALOGUE_PATH, root / "book" / "figures.yml")
    shutil.copyfile(REPO_ROOT / "requirements.txt", root / "requirements.txt")
    if file is not None:
        path = root / "sam" / file
        src = path.read_text()
        if src.count(old) != 1:
            raise RuntimeError(f"mutation cannot be applied: {old!r} occurs {src.count(old)} times in sam/{file}")
        path.write_text(src.replace(old, new))
    return root


@pytest.fixture(scope="module")
def altered(tmp_path_factory):
    """Execute every altered entry once; returns {mutation: folder with its outputs} and timings."""
    require_build()
    base = tmp_path_factory.mktemp("mutations")
    data = yaml.safe_load(CATALOGUE_PATH.read_text())
    by_id = {f["id"]: f for f in data["figures"]}
    for name, (fid, change) in CATALOGUE_MUTATIONS.items():
        change(by_id[fid], data["defaults"])
    cat = base / "figures-mutated.yml"
    cat.write_text(yaml.safe_dump(data, sort_keys=False))
    tasks = {"catalogue": lambda: _bookbuild([f for f, _ in CATALOGUE_MUTATIONS.values()], base / "catalogue", cwd=REPO_ROOT, catalogue=cat)}
    for name, (fid, file, old, new) in CODE_MUTATIONS.items():
        tree = _patched_tree(base / f"tree-{name}", file, old, new)
        env = {"PYTHONPATH": str(tree), "NUMBA_CACHE_DIR": str(base / f"numba-{name}")}
        tasks[name] = (lambda fid=fid, tree=tree, env=env, name=name:
                       _bookbuild([fid], base / name, cwd=tree, env=env))
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {k: pool.submit(f) for k, f in tasks.items()}
        seconds = {k: f.result() for k, f in futures.items()}
    seconds["wall"] = time.perf_counter() - t0
    print("mutation builds:", {k: round(v, 1) for k, v in seconds.items()})
    return base, seconds


def assemble(dest: Path, altered_dir: Path | None = None, ids=(), drop=()):
    """A complete build: the real build's outputs linked, ``ids`` taken from ``altered_dir``."""
    dest.mkdir()
    src = drift.GENERATED_DIR
    for p in list(src.glob("*.npz")) + list(src.glob("*.drift.png")) + [src / "ledger.json"]:
        fid = p.name.split(".npz")[0].split(".drift.png")[0]
        if p.exists() and fid not in ids and fid not in drop:
            (dest / p.name).symlink_to(p)
    for fid in ids:
        for suffix in (".npz", ".drift.png"):
            if (altered_dir / f"{fid}{suffix}").exists():
                shutil.copyfile(altered_dir / f"{fid}{suffix}", dest / f"{fid}{suffix}")
    return dest


def run_gate(build, tmp_path, baselines=drift.BASELINE_DIR):
    res = drift.check(build, baselines, report_dir=tmp_path / "report")
    print(res.summary())
    return res


def checks(res, fid):
    return {f.check for f in res.failures if f.figure_id == fid}


def test_unaltered_build_passes_three_times_in_a_row(tmp_path):
    require_build()
    build = assemble(tmp_path / "build")
    for _ in range(3):
        res = run_gate(build, tmp_path)
        assert res.ok, res.summary()


@pytest.mark.slow
def test_control_the_patched_copy_path_unchanged_passes(altered, tmp_path):
    base, _ = altered
    fid = CODE_MUTATIONS["control"][0]
    res = run_gate(assemble(tmp_path / "build", base / "control", [fid]), tmp_path)
    assert res.ok, res.summary()


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CATALOGUE_MUTATIONS))
def test_catalogue_mutation_fails_naming_the_figure(altered, tmp_path, name):
    base, _ = altered
    fid = CATALOGUE_MUTATIONS[name][0]
    res = run_gate(assemble(tmp_path / "build", base / "catalogue", [fid]), tmp_path)
    assert not res.ok
    assert res.failed_figures() == {fid}, res.summary()
    got = checks(res, fid)
    # named as a parameter mismatch, and caught in the data too (the gate does
    # not rely on the labels in the npz)
    assert "parameters" in got and f"{name} = " in next(f.message for f in res.failures if f.check == "parameters")
    expected_data = {"mu": {"arrays"}, "dt": {"grid", "arrays"}, "threshold": {"t_end"}}[name]
    assert expected_data <= got, res.summary()
    assert (res.report_dir / fid / "expected.png").exists()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sign", "coefficient", "zero"])
def test_code_mutation_fails_naming_the_figure(altered, tmp_path, name):
    base, _ = altered
    fid = CODE_MUTATIONS[name][0]
    res = run_gate(assemble(tmp_path / "build", base / name, [fid]), tmp_path)
    assert not res.ok
    assert res.failed_figures() == {fid}, res.summary()
    got = checks(res, fid)
    if name == "coefficient":
        assert "arrays" in got and "parameters" not in got and "pixels" not in got, res.summary()
    else:  # the figure layer: same arrays, different pixels
        assert got == {"pixels"}, res.summary()
        rep = res.report_dir / fid
        assert {p.name for p in rep.iterdir()} == {"expected.png", "actual.png", "diff.png"}


def test_missing_figure_fails_naming_it(tmp_path):
    require_build()
    res = run_gate(assemble(tmp_path / "build", drop=[MISSING]), tmp_path)
    assert [(f.figure_id, f.check) for f in res.failures] == [(MISSING, "missing")]


def test_changed_ledger_verdict_fails_naming_the_claim(tmp_path):
    """On the real ledger when the baselines hold one, else on a fabricated one."""
    require_build()
    build = assemble(tmp_path / "build")
    baselines = drift.BASELINE_DIR
    ledger_path = build / "ledger.json"
    manifest = json.loads((baselines / "manifest.json").read_text())
    if manifest.get("ledger"):
        ledger = json.loads(ledger_path.read_text())
    else:
        ledger = {"claims": [{"id": "fabricated", "verdict": "reproduced", "measured": {"x": 1.0}}]}
        baselines = tmp_path / "baselines"
        shutil.copytree(drift.BASELINE_DIR, baselines)
        (baselines / "ledger.json").write_text(json.dumps(ledger))
        manifest["ledger"] = True
        (baselines / "manifest.json").write_text(json.dumps(manifest))
    ledger = copy.deepcopy(ledger)
    claim = ledger["claims"][0]
    old = claim["verdict"]
    claim["verdict"] = "not reproduced" if old != "not reproduced" else "reproduced"
    if ledger_path.is_symlink():
        ledger_path.unlink()
    ledger_path.write_text(json.dumps(ledger))
    res = run_gate(build, tmp_path, baselines)
    assert [(f.figure_id, f.check) for f in res.failures] == [("ledger", "verdict")], res.summary()
    assert repr(claim["id"]) in res.failures[0].message and repr(old) in res.failures[0].message
