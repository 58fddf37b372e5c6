"""Every name the commands write (JSON keys, CSV and Parquet columns) is in the guide's table.

Issue 23 item 7: one name per quantity. The table "Output names" of docs/guide.md lists each
name once with its unit, meaning and commands; this test runs every command in-process on small
inputs, walks its JSON (and the files it writes) and fails on a name the table does not list,
and on an old name of the mapping that comes back.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from mltd_opt.cli import main as cli_main
from tests.conftest import paper_turns


def main(argv):  # mechanics and paper-number tests; the turn model is not under test here
    return cli_main(paper_turns(argv))


ROOT = Path(__file__).resolve().parent.parent
GUIDE = (ROOT / "docs" / "guide.md").read_text()


def _section(title: str) -> str:
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## )", GUIDE + "\n## end", re.S | re.M)
    assert m, f"docs/guide.md has no section {title!r}"
    return m.group(1)


def _table_rows(text: str) -> list[list[str]]:
    rows = []
    for ln in text.splitlines():
        if ln.startswith("|") and not re.match(r"\|\s*-", ln):
            rows.append([c.strip() for c in ln.strip().strip("|").split("|")])
    return rows[1:]  # without the header


def _listed_names() -> tuple[set, set]:
    """(every listed name, the names whose value is a map keyed by data: marked ``*``)."""
    names, maps = set(), set()
    for row in _table_rows(_section("Output names").split("| Old name", 1)[0]):
        for tok in re.findall(r"`([^`]+)`(\*?)", row[0]):
            names.add(tok[0])
            if tok[1]:
                maps.add(tok[0])
    return names, maps


def _old_names() -> dict:
    """Old name -> new name, from the mapping table of the guide."""
    out = {}
    for row in _table_rows("| Old name" + _section("Output names").split("| Old name", 1)[1]):
        old = re.findall(r"`([^`]+)`", row[0])
        new = re.findall(r"`([^`]+)`", row[1])
        if old and new:
            out[old[0]] = new[0]
    return out


NAMES, MAPS = _listed_names()


def _keys(obj, path: str = ""):
    """(path, key) of every dict key in a JSON tree, not descending into data-keyed maps."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield path, k
            if k not in MAPS:
                yield from _keys(v, f"{path}.{k}")
    elif isinstance(obj, list):
        for v in obj:
            yield from _keys(v, f"{path}[]")


def _json(capsys, *argv) -> object:
    rc = main(list(argv))
    out = capsys.readouterr().out
    assert rc == 0, (argv, out)
    return json.loads(out)


def _unlisted(tree, where: str) -> list[str]:
    dotted = re.compile(r"^[a-z_]+\.[a-z_]+$")  # a config field (a DOE variable), an input name
    return [
        f"{where}{p}: {k}" for p, k in _keys(tree) if k not in NAMES and not dotted.match(str(k))
    ]


def _columns(path: Path) -> dict:
    if path.suffix == ".parquet":
        return dict.fromkeys(pq.read_schema(path).names)
    return dict.fromkeys(path.read_text().splitlines()[0].split(","))


def test_guide_lists_each_name_once():
    """The table lists every name once (one name per quantity) and maps the old names."""
    seen = []
    for row in _table_rows(_section("Output names").split("| Old name", 1)[0]):
        seen += re.findall(r"`([^`]+)`", row[0])
    dup = {n for n in seen if seen.count(n) > 1}
    assert not dup, dup
    old = _old_names()
    assert {"tdm_nm", "active", "e_c_wh_per_km", "radius_m", "losses_w"} <= set(old)
    assert not set(old) & NAMES, "an old name is still listed as an output name"
    assert set(old.values()) <= NAMES


@pytest.fixture(scope="module")
def doe_spec(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("doe")
    spec = d / "spec.toml"
    spec.write_text(
        'sampler = "grid"\nchunk_size = 2\nbatch_size = 2\n'
        'outputs = ["turn_radius_m", "dm_requirement"]\n'
        "[variables]\nspeed_kmh = { levels = [40.0, 60.0] }\nmu = { levels = [1.1] }\n"
        '"gear_train.motor_ratio" = { levels = [7.94] }\n'
    )
    return spec


def test_every_command_writes_listed_names(capsys, tmp_path, doe_spec):
    """corner, sweep, powertrain, energy, compare, cycle, doe and config show: every key of
    their JSON, and every column of the CSV/Parquet/JSON files they write, is in the guide."""
    bad = []
    trees = {
        "corner": _json(capsys, "corner", "--speed-kmh", "60", "--json"),
        "corner right": _json(capsys, "corner", "--speed-kmh", "60", "--turn", "right", "--json"),
        "corner --zeta": _json(capsys, "corner", "--speed-kmh", "60", "--zeta", "0.2", "--json"),
        "energy": _json(capsys, "energy", "--speed-kmh", "60", "--turn", "left", "--json"),
        "powertrain": _json(capsys, "powertrain", "--speed-kmh", "40,60", "--json"),
        "compare": _json(capsys, "compare", "--speed-kmh", "60", "--mu", "1.1", "--json"),
        "cycle --list": _json(capsys, "cycle", "--list", "--json"),
        "config show": {"derived": _json(capsys, "config", "show", "--json")["derived"]},
    }
    cyc_dir = tmp_path / "trace"
    trees["cycle"] = _json(capsys, "cycle", "--cycle", "udds", "--out", str(cyc_dir), "--json")
    trees["cycle trace"] = _columns(next(cyc_dir.glob("*.parquet")))
    for suffix in (".csv", ".json", ".parquet"):
        out = tmp_path / f"s{suffix}"
        trees[f"sweep{suffix}"] = _json(
            capsys, "sweep", "--speed-kmh", "40,60", "--mu", "1.1", "--out", str(out), "--json"
        )
        trees[f"sweep file{suffix}"] = (
            json.loads(out.read_text()) if suffix == ".json" else _columns(out)
        )
    out = tmp_path / "ops.csv"
    _json(capsys, "powertrain", "--speed-kmh", "40", "--out", str(out), "--json")
    trees["powertrain file"] = _columns(out)
    doe_out = tmp_path / "doe"
    trees["doe"] = _json(
        capsys, "doe", "--config", str(doe_spec), "--out", str(doe_out), "--scheduler", "serial",
        "--quiet", "--json",
    )  # fmt: skip
    trees["doe chunk"] = _columns(next(doe_out.glob("chunk-*.parquet")))
    for where, tree in trees.items():
        bad += _unlisted(tree, where)
    assert not bad, "names missing from docs/guide.md 'Output names':\n" + "\n".join(bad)
    old = _old_names()
    back = [f"{w}: {k}" for w, t in trees.items() for _, k in _keys(t) if k in old]
    assert not back, back


def test_compare_handling_writes_listed_names(capsys):
    """compare --handling --json (the step steer and the sine with dwell, five kinds): every
    key is in the guide's table."""
    bad = _unlisted(_json(capsys, "compare", "--handling", "--json"), "compare --handling")
    assert not bad, "names missing from docs/guide.md 'Output names':\n" + "\n".join(bad)


@pytest.mark.slow
@pytest.mark.xdist_group("codesign")
def test_codesign_writes_listed_names(codesign_run):
    """codesign --json (the session's run, conftest's ``codesign_run``): every key is in the
    guide's table."""
    bad = _unlisted(json.loads(codesign_run["stdout"]), "codesign")
    assert not bad, "names missing from docs/guide.md 'Output names':\n" + "\n".join(bad)


def test_corner_labels_tyres_and_turn(capsys):
    """Regression (issue 23 item 7): corner's JSON gave ``"turn": 1`` and ``tyre_loads_n`` as an
    unlabelled list; a right turn mirrors the left one's loads by name."""
    left = _json(capsys, "corner", "--speed-kmh", "60", "--json")
    right = _json(capsys, "corner", "--speed-kmh", "60", "--turn", "right", "--json")
    assert (left["turn"], right["turn"]) == ("left", "right")
    tyres = ("front_left", "front_right", "rear_left", "rear_right")
    assert tuple(left["tyre_loads_n"]) == tyres
    # in a left turn the load moves to the right (outer) wheels, and the right turn mirrors it
    assert left["tyre_loads_n"]["front_right"] > left["tyre_loads_n"]["front_left"]
    for a, b in (("front_left", "front_right"), ("rear_left", "rear_right")):
        assert right["tyre_loads_n"][a] == pytest.approx(left["tyre_loads_n"][b], rel=1e-6)
    # the loads carry the car's weight (m g; a_x = 0, no aero downforce in the model)
    assert sum(left["tyre_loads_n"].values()) == pytest.approx(left["mass_kg"] * 9.81, rel=1e-3)


def _api_functions():
    import importlib
    import inspect
    import pkgutil

    import mltd_opt.analysis as analysis

    for info in pkgutil.walk_packages(analysis.__path__, "mltd_opt.analysis."):
        mod = importlib.import_module(info.name)
        for name in getattr(mod, "__all__", ()):
            f = getattr(mod, name, None)
            if inspect.isfunction(f) and f.__doc__:
                yield f"{info.name}.{name}", f


def test_api_speeds_in_kmh_are_named_so():
    """Issue 23 item 7: in the Python API speeds are in m/s, or in arguments whose names end
    in ``_kmh``. Every analysis function whose docstring documents a parameter in [km/h] names
    it ``..._kmh`` (``cruise_energy``, ``operating_points``, ``compare`` included)."""
    import inspect

    bad, seen = [], set()
    for where, f in _api_functions():
        params = set(inspect.signature(f).parameters)
        doc = inspect.cleandoc(f.__doc__)
        for m in re.finditer(r"^(\w+) : [^\n]*\n((?:    [^\n]*\n?)+)", doc, re.M):
            if m.group(1) in params and "[km/h]" in m.group(2):
                seen.add(f.__name__)
                if not m.group(1).endswith("_kmh"):
                    bad.append(f"{where}({m.group(1)})")
    assert {"cruise_energy", "operating_points", "compare"} <= seen
    assert not bad, bad
