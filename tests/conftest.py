"""Shared fixtures and helpers for the foundation tests (derivations, params, kinematics)."""

from __future__ import annotations

import functools
import tomllib

import pytest

from mltd_opt import config as params

#: Commands whose answers rest on the steady-turn model (``vehicle.turn_model``).
TURN_COMMANDS = ("corner", "sweep", "energy", "compare", "codesign", "cycle", "powertrain")
#: The paper's turn model on the command line (issue 24 made the equilibrium the default).
PAPER_TURNS = ("--set", "vehicle.turn_model=paper")


def paper_model_case() -> params.Config:
    """The paper's design case on the paper's turn model (``vehicle.turn_model = "paper"``).

    For tests of the paper's numbers and of mechanics the turn model is not under test in
    (the default is the equilibrium, issue 24; its own tests build their configs).
    """
    return _paper_case()


def paper_turns(argv):
    """``argv`` with :data:`PAPER_TURNS` appended when its command solves turns.

    Parameters
    ----------
    argv : sequence of str
        A command line (the command first).

    Returns
    -------
    list of str
    """
    argv = list(argv)
    return [*argv, *PAPER_TURNS] if argv and argv[0] in TURN_COMMANDS else argv


@functools.lru_cache(maxsize=1)
def _paper_case() -> params.Config:
    return params.paper_case().replace(vehicle__turn_model="paper")


@pytest.fixture(scope="session")
def paper_cfg() -> params.Config:
    """The paper's design case (Tables 1 and 2) on the paper's turn model, loaded once.

    The tests that take it are about the paper's numbers or about mechanics the turn model is
    not under test in; the equilibrium (the default since issue 24) has its own tests.
    """
    return _paper_case()


@pytest.fixture
def paper_doc() -> dict:
    """A fresh, mutable parsed copy of ``paper_case.toml``."""
    return tomllib.loads(params.paper_case_path().read_text())


def solve_points_counting_groups(columns: dict, cfg, outputs=()):
    """``mltd_opt.doe.solve.solve_points`` of a config, with the size of each group it made.

    The domain check runs once per group (its fifth argument holds the group's speeds), so
    the sizes are read from its calls.

    Returns
    -------
    tuple
        (the outputs, the list of group sizes).
    """
    from mltd_opt.config import config_to_dict
    from mltd_opt.doe import solve

    groups = []
    orig = solve.domain_reasons

    def counted(*args, **kw):
        groups.append(len(args[4]))
        return orig(*args, **kw)

    solve.domain_reasons = counted
    try:
        out = solve.solve_points(columns, config_to_dict(cfg), 64, tuple(outputs))
    finally:
        solve.domain_reasons = orig
    return out, groups


#: Ipopt's options where a test compares another method with it to 1e-8: with the package's
#: defaults Ipopt stops ~1e-8 inside (or outside) a binding row, ~1e-7 in a_y*; the iteration
#: cap is the package's (an infeasible point's restoration beyond it gave no other verdict).
TIGHT_IPOPT = {"ipopt.tol": 1e-13, "ipopt.constr_viol_tol": 1e-13, "ipopt.max_iter": 200}


#: The default co-design that tests of its output read (``codesign_run``): the README's
#: ``mltd-opt codesign --json``, with ``--plot`` beside it (the plot adds a file, not a result).
#: Tests that read it carry ``pytest.mark.xdist_group("codesign")`` so one worker runs it once.
CODESIGN_ARGS = ("codesign", "--json")


@pytest.fixture(scope="session")
def codesign_run(tmp_path_factory):
    """Run ``mltd-opt codesign --json --plot PNG`` once per session (worker).

    Returns a dict: ``stdout`` (the JSON it printed), ``plot`` (the PNG's path) and ``argv``
    (the arguments it ran with).
    """
    import contextlib
    import io

    from mltd_opt.cli import main

    out = tmp_path_factory.mktemp("codesign")
    argv = [*CODESIGN_ARGS, "--plot", str(out / "codesign.png")]
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        assert main(argv) == 0
    return {"stdout": stdout.getvalue(), "plot": out / "codesign.png", "argv": argv}


#: The quick reproduce every test of it reads (``quick_reproduce``): the README's command
#: ``mltd-opt reproduce --out DIR`` with ``--quick`` and ``--readme`` into a copy. Tests that
#: read it carry ``pytest.mark.xdist_group("reproduce")`` so one worker runs it once.
QUICK_REPRODUCE_ARGS = ("reproduce", "--quick")


@pytest.fixture(scope="session")
def quick_reproduce(tmp_path_factory):
    """Run the quick reproduce once per session (worker) into a temporary directory.

    Returns the output directory; ``stdout.txt`` holds what it printed, ``README_copy.md``
    the README it rewrote, ``argv.txt`` the arguments it ran with.
    """
    import contextlib
    import io
    from pathlib import Path

    from mltd_opt.cli import main

    out = tmp_path_factory.mktemp("results")
    readme = out / "README_copy.md"
    readme.write_text((Path(__file__).resolve().parent.parent / "README.md").read_text())
    argv = [*QUICK_REPRODUCE_ARGS, "--out", str(out), "--readme", str(readme)]
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        assert main(argv) == 0
    (out / "stdout.txt").write_text(stdout.getvalue())
    (out / "argv.txt").write_text("\n".join(argv))
    return out
