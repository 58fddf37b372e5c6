"""The README matches the code: its Python example runs, every `mltd-opt` command it shows
exits 0, and what it says about the notebooks is true."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from mltd_opt.cli import main
from tests.conftest import CODESIGN_ARGS

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()

# arguments that keep a README command small in the test (same code path, smaller work)
SMALLER = {
    "reproduce": ["--quick"],
    "doe": ["--scheduler", "serial", "--quiet"],
}


def _code_blocks(text: str) -> list[str]:
    return re.findall(r"```[a-z]*\n(.*?)```", text, re.S)


def _readme_commands() -> list[str]:
    """Every `mltd-opt ...` line of the README's code blocks, without its comment."""
    cmds = []
    for block in _code_blocks(README):
        for ln in block.splitlines():
            cmd = ln.split("#")[0].strip()
            if re.match(r"(\.venv/bin/)?mltd-opt\b", cmd):
                cmds.append(cmd)
    return cmds


COMMANDS = _readme_commands()


def test_readme_shows_the_two_commands_first():
    """The first code block holds exactly `make reproduce` and `make test`."""
    first = _code_blocks(README)[0]
    cmds = [ln.split("#")[0].strip() for ln in first.splitlines() if ln.strip()]
    assert cmds == ["make reproduce", "make test"]


def test_readme_example_runs(tmp_path, monkeypatch):
    """The README's Python block executes and writes its plot where it is run."""
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "readme_example.png").stat().st_size > 0


def test_readme_shows_commands():
    """The command-line section is found (and covers the main commands)."""
    names = {shlex.split(c)[1] for c in COMMANDS}
    assert {
        "corner",
        "sweep",
        "powertrain",
        "energy",
        "doe",
        "reproduce",
        "compare",
        "cycle",
    } <= names


_REPRODUCE = [pytest.mark.slow, pytest.mark.xdist_group("reproduce")]
_CODESIGN = [pytest.mark.slow, pytest.mark.xdist_group("codesign")]


def _marks(cmd: str) -> list:
    """The session run a README command shares (the quick reproduce, the default co-design)."""
    argv = shlex.split(cmd)[1:]
    if argv[:1] == ["reproduce"]:
        return _REPRODUCE
    return _CODESIGN if tuple(argv) == CODESIGN_ARGS else []


@pytest.mark.parametrize("cmd", [pytest.param(c, id=c[:60], marks=_marks(c)) for c in COMMANDS])
def test_every_readme_command_exits_0(cmd, tmp_path, monkeypatch, capsys, request):
    """Each command runs as written (outputs into a scratch directory that sees the
    repository's data files), with a smaller workload where SMALLER says so. ``reproduce``
    is the session's quick reproduce (conftest's ``quick_reproduce``, which asserts exit 0):
    the README's arguments plus --quick are the ones it ran, but for the output paths;
    ``codesign --json`` is the session's co-design (``codesign_run``), run with these
    arguments (and ``--plot``)."""
    argv = shlex.split(cmd)[1:]
    argv += SMALLER.get(argv[0], [])
    if argv[0] == "reproduce":
        ran = (request.getfixturevalue("quick_reproduce") / "argv.txt").read_text().split("\n")
        paths = {"--out", "--readme"}

        def flags(args):  # the arguments but the output paths
            return sorted(a for a, prev in zip(args, [None, *args[:-1]], strict=True)
                          if a not in paths and prev not in paths)  # fmt: skip

        keep, same = flags(argv), flags(ran)
        assert keep == same and "--out" in argv
        return
    if tuple(argv) == CODESIGN_ARGS:  # the session's run (conftest's codesign_run), exit 0
        assert request.getfixturevalue("codesign_run")["argv"][: len(argv)] == argv
        return
    (tmp_path / "mltd_opt").symlink_to(ROOT / "mltd_opt")
    monkeypatch.chdir(tmp_path)
    if argv == ["--help"]:
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 0
        return
    assert main(argv) == 0, capsys.readouterr().err


def test_readme_counts_the_notebooks():
    """The README names as many notebooks as notebooks/ holds, first and last by name."""
    books = sorted(p.stem for p in (ROOT / "notebooks").glob("*.ipynb"))
    words = {8: "Eight", 9: "Nine", 10: "Ten", 11: "Eleven", 12: "Twelve", 13: "Thirteen"}
    assert f"{words[len(books)]} notebooks" in README
    assert f"`notebooks/{books[0]}`" in README and f"`{books[-1]}`" in README
