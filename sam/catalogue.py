"""The figure catalogue ``book/figures.yml``: the one home of figure parameters.

>>> from sam.catalogue import load_catalogue
>>> entry = load_catalogue()[0]
>>> traj = entry.simulate()
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import yaml

__all__ = ["CATALOGUE_PATH", "REPO_ROOT", "FigureEntry", "Group", "load_catalogue", "load_groups", "get_entry"]

REPO_ROOT = Path(__file__).resolve().parent.parent
CATALOGUE_PATH = REPO_ROOT / "book" / "figures.yml"

#: Parameters of an entry, in the notebook template's units.
PARAMETERS = ("mu", "theta0", "r0", "rdot0", "thetadot0", "t_max", "dt", "threshold", "g")


@dataclass(frozen=True)
class Group:
    id: str
    title: str
    source: str


@dataclass(frozen=True)
class FigureEntry:
    """One catalogue figure. Angles in degrees (thetadot0 in degrees/s)."""

    id: str
    group: str
    title: str
    source: str
    mu: float
    theta0: float
    r0: float
    rdot0: float
    thetadot0: float
    t_max: float
    dt: float
    threshold: float
    g: float

    def parameters(self) -> dict:
        """The papermill parameters of this entry (template units) plus ``figure_id``."""
        d = {k: getattr(self, k) for k in PARAMETERS}
        d["figure_id"] = self.id
        return d

    def simulate_kwargs(self) -> dict:
        """Keyword arguments of ``sam.simulate`` (SI units, radians)."""
        return dict(
            theta0=math.radians(self.theta0),
            r0=self.r0,
            rdot0=self.rdot0,
            thetadot0=math.radians(self.thetadot0),
            g=self.g,
            t_max=self.t_max,
            dt=self.dt,
            threshold=self.threshold,
        )

    def simulate(self):
        from .integrate import simulate

        return simulate(self.mu, **self.simulate_kwargs())

    def simulate_reference(self, **kw):
        from .integrate import simulate_reference

        return simulate_reference(self.mu, **self.simulate_kwargs(), **kw)

    def as_dict(self) -> dict:
        return asdict(self)


def _read(path=None) -> dict:
    with open(path or CATALOGUE_PATH, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def load_groups(path=None) -> dict[str, Group]:
    data = _read(path)
    return {gid: Group(id=gid, title=g["title"], source=g["source"]) for gid, g in data["groups"].items()}


def load_catalogue(path=None) -> list[FigureEntry]:
    """All entries, in catalogue order, defaults filled in, validated."""
    data = _read(path)
    defaults = data.get("defaults", {})
    groups = load_groups(path)
    entries, seen = [], set()
    for raw in data["figures"]:
        fid = raw["id"]
        if fid in seen:
            raise ValueError(f"duplicate figure id {fid!r} in the catalogue")
        seen.add(fid)
        if raw["group"] not in groups:
            raise ValueError(f"figure {fid!r}: unknown group {raw['group']!r}")
        merged = {**defaults, **raw}
        unknown = set(merged) - set(PARAMETERS) - {"id", "group", "title"}
        if unknown:
            raise ValueError(f"figure {fid!r}: unknown keys {sorted(unknown)}")
        entry = FigureEntry(
            id=fid,
            group=raw["group"],
            title=raw["title"],
            source=groups[raw["group"]].source,
            **{k: float(merged[k]) for k in PARAMETERS},
        )
        # validate now, so a bad catalogue fails before any notebook runs
        from .integrate import build_run

        build_run(entry.mu, **entry.simulate_kwargs())
        entries.append(entry)
    return entries


def get_entry(figure_id: str, path=None) -> FigureEntry:
    for e in load_catalogue(path):
        if e.id == figure_id:
            return e
    raise KeyError(f"no figure {figure_id!r} in {path or CATALOGUE_PATH}")
