"""``--plot FILE.png|svg`` on every command, and the plot functions of :mod:`mltd_opt.plots`.

Each command's plot is written through the CLI and checked to be a valid image of the size its
module states (PNG: width x height in pixels = SIZE [in] x DPI, read from the PNG header by
matplotlib; SVG: an XML document whose width and height are SIZE x 72 pt). The functions' own
tests put known numbers in and find them in the drawing.
"""

from __future__ import annotations

import argparse
import ast
import struct
import xml.etree.ElementTree as ET
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from mltd_opt import plots
from mltd_opt.cli import build_parser, main

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE_CYCLE = ROOT / "mltd_opt" / "data" / "cycle_example.csv"


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) [px] of a PNG: the IHDR chunk of the header, and the decoded image."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert head[12:16] == b"IHDR"
    w, h = struct.unpack(">II", head[16:24])
    img = matplotlib.image.imread(path)  # decodes the whole file: a broken one raises
    assert img.shape[:2] == (h, w)
    return w, h


def svg_size_pt(path: Path) -> tuple[float, float]:
    """(width, height) [pt] of an SVG document (parsed as XML)."""
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg"), root.tag
    return tuple(float(root.get(k).removesuffix("pt")) for k in ("width", "height"))


def assert_image(path: Path, size_in: tuple[float, float]) -> None:
    """``path`` is a PNG or SVG of ``size_in`` inches (pixels at plots.DPI, or points)."""
    assert path.is_file() and path.stat().st_size > 0, path
    w_in, h_in = size_in
    if path.suffix == ".png":
        assert png_size(path) == (round(w_in * plots.DPI), round(h_in * plots.DPI))
    else:
        assert svg_size_pt(path) == pytest.approx((72 * w_in, 72 * h_in), abs=0.01)


# -- every command's --plot ---------------------------------------------------------------------


def test_corner_plot_png(tmp_path):
    from mltd_opt.plots.corner import SIZE

    out = tmp_path / "corner.png"
    assert main(["corner", "--speed-kmh", "60", "--plot", str(out)]) == 0
    assert_image(out, SIZE)


def test_corner_plot_svg_right_turn(tmp_path):
    from mltd_opt.plots.corner import SIZE

    out = tmp_path / "corner.svg"
    assert main(["corner", "--speed-kmh", "60", "--turn", "right", "--plot", str(out)]) == 0
    assert_image(out, SIZE)


def test_sweep_plot_map_png(tmp_path):
    from mltd_opt.plots.sweep import SIZE

    out = tmp_path / "sweep.png"
    args = ["sweep", "--speed-kmh", "30:90:4", "--mu", "0.5,1", "--out", str(tmp_path / "s.csv")]
    assert main([*args, "--quiet", "--plot", str(out)]) == 0
    assert_image(out, SIZE)


def test_sweep_plot_line_svg(tmp_path):
    from mltd_opt.plots.sweep import SIZE

    out = tmp_path / "sweep.svg"
    args = [
        "sweep",
        "--speed-kmh",
        "60",
        "--mu",
        "1",
        "--ax=-2:2:5",
        "--out",
        str(tmp_path / "s.csv"),
    ]
    assert main([*args, "--quiet", "--plot", str(out)]) == 0
    assert_image(out, SIZE)


def test_sweep_plot_refuses_three_varied_axes_before_the_work(tmp_path, capsys):
    """A map has two axes: three varied SPECs are refused (exit 2) before anything is solved
    or written."""
    out = tmp_path / "s.csv"
    args = ["sweep", "--speed-kmh", "30,60", "--mu", "0.5,1", "--ax", "0,1", "--out", str(out)]
    assert main([*args, "--plot", str(tmp_path / "p.png")]) == 2
    err = capsys.readouterr().err
    assert "--plot" in err and "--speed-kmh, --mu, --ax" in err
    assert not out.exists()


def test_powertrain_plot_png(tmp_path):
    from mltd_opt.plots.powertrain import PANEL_SIZE

    out = tmp_path / "powertrain.png"
    assert main(["powertrain", "--speed-kmh", "20:120:4", "--plot", str(out)]) == 0
    # the MLTD carries two machines, M and the DM: two panels side by side
    assert_image(out, (2 * PANEL_SIZE[0], PANEL_SIZE[1]))


def test_compare_plot_svg(tmp_path):
    from mltd_opt.plots.compare import SIZE

    out = tmp_path / "compare.svg"
    assert main(["compare", "--speed-kmh", "60", "--mu", "1", "--plot", str(out)]) == 0
    assert_image(out, SIZE)


def test_cycle_plot_png(tmp_path):
    from mltd_opt.plots.cycle import SIZE

    out = tmp_path / "cycle.png"
    assert main(["cycle", "--cycle", str(EXAMPLE_CYCLE), "--plot", str(out)]) == 0
    assert_image(out, SIZE)


@pytest.mark.slow
@pytest.mark.xdist_group("codesign")
def test_codesign_plot_png(codesign_run):
    """About 20 s: the co-design, then its Pareto sweep (the session's run, conftest's
    ``codesign_run``, which passes ``--plot``)."""
    from mltd_opt.plots.codesign import SIZE

    assert "--plot" in codesign_run["argv"]
    assert_image(codesign_run["plot"], SIZE)


COMMANDS_WITH_PLOT = ("corner", "sweep", "powertrain", "compare", "cycle", "codesign")


@pytest.mark.parametrize("suffix", [".pdf", ".jpg", ""])
@pytest.mark.parametrize("command", COMMANDS_WITH_PLOT)
def test_plot_suffix_is_checked_when_parsing(command, suffix, capsys):
    """Another suffix is a usage error (exit 2) naming --plot and the valid suffixes, raised
    while the command line is parsed, i.e. before any work."""
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args([command, "--plot", f"picture{suffix}"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--plot" in err and ".png, .svg" in err


def test_plot_directory_is_checked_when_parsing(tmp_path, capsys):
    """A --plot path inside a file (not a directory) is refused while parsing."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(["corner", "--plot", str(blocker / "p.png")])
    assert exc.value.code == 2
    assert "--plot" in capsys.readouterr().err


def test_every_command_with_a_result_picture_offers_plot():
    """The commands of the issue take --plot (and say so in their help)."""
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for command in COMMANDS_WITH_PLOT:
        assert "--plot FILE.png|svg" in sub.choices[command].format_help(), command


# -- the functions ------------------------------------------------------------------------------


def test_plots_do_not_import_the_paper():
    """plots/ is shared by the CLI and the paper report; the paper is a leaf above it."""
    for path in (ROOT / "mltd_opt" / "plots").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            assert not any(n.startswith("mltd_opt.paper") for n in names), path.name


def test_save_figure_refuses_other_suffixes(tmp_path):
    from mltd_opt.plots.corner import plot_corner

    fig = plot_corner([0, 1], [1, 2], 1.0, 2.0)
    with pytest.raises(ValueError, match=r"\.png, \.svg"):
        plots.save_figure(fig, tmp_path / "x.pdf")
    assert list(tmp_path.iterdir()) == []


def test_corner_plot_marks_the_given_point():
    """The marker sits at the (zeta*, a_y*) given, on a tent curve whose peak it is."""
    from mltd_opt.plots.corner import plot_corner

    z = np.linspace(-1, 1, 41)
    ay = 10.0 - np.abs(z - 0.3)
    fig = plot_corner(z, ay, 0.3, 10.0, "tent")
    ax = fig.axes[0]
    marker = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(marker) == 1
    assert marker[0].get_xydata().tolist() == [[0.3, 10.0]]
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), ay)


def test_sweep_map_puts_each_value_at_its_axes():
    """The map's cell (mu_i, v_j) holds the value of the point at (v_j, mu_i), whatever the
    order of the points: a_y = mu g (the friction limit) and zeta = v / 100 put in shuffled."""
    from mltd_opt.plots.sweep import plot_sweep

    v, mu = np.meshgrid([30.0, 60.0, 90.0], [0.5, 1.0], indexing="ij")
    order = np.random.default_rng(1).permutation(v.size)
    cols = {
        "speed_kmh": v.ravel()[order],
        "mu": mu.ravel()[order],
        "ax_mps2": np.zeros(v.size),
        "mass_kg": np.full(v.size, 1600.0),
        "ay_max_mps2": 9.81 * mu.ravel()[order],
        "zeta_opt": v.ravel()[order] / 100,
    }
    fig = plot_sweep(cols, ["speed_kmh", "mu"])
    ay_mesh = fig.axes[0].collections[0].get_array().reshape(2, 3)
    zeta_mesh = fig.axes[1].collections[0].get_array().reshape(2, 3)
    np.testing.assert_allclose(ay_mesh, 9.81 * np.array([[0.5] * 3, [1.0] * 3]))
    np.testing.assert_allclose(zeta_mesh, np.array([[0.3, 0.6, 0.9]] * 2))


def test_sweep_line_is_sorted_along_its_axis():
    from mltd_opt.plots.sweep import plot_sweep

    cols = {
        "speed_kmh": np.array([90.0, 30.0, 60.0]),
        "mu": np.ones(3),
        "ax_mps2": np.zeros(3),
        "mass_kg": np.full(3, 1600.0),
        "ay_max_mps2": np.array([9.0, 3.0, 6.0]),
        "zeta_opt": np.array([0.9, 0.3, 0.6]),
    }
    fig = plot_sweep(cols, ["speed_kmh"])
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_xdata(), [30, 60, 90])
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_ydata(), [3, 6, 9])
    with pytest.raises(ValueError, match="one or two"):
        plot_sweep(cols, ["speed_kmh", "mu", "ax_mps2"])


def test_compare_bars_carry_the_values():
    from mltd_opt.plots.compare import plot_compare

    kinds = ["open_differential", "mltd"]
    e = {"straight": [100.0, 101.0], "left": [102.0, 103.0], "right": [104.0, 105.0]}
    fig = plot_compare(kinds, [9.5, 9.8], e)
    ax_a, ax_e = fig.axes[:2]
    assert [p.get_height() for p in ax_a.patches] == [9.5, 9.8]
    assert sorted(p.get_height() for p in ax_e.patches) == sorted(sum(e.values(), []))


def test_cycle_traces_in_display_units():
    """Speed in km/h (m/s x 3.6), SOC in %, time in minutes from the start."""
    from mltd_opt.plots.cycle import plot_cycle

    fig = plot_cycle([60.0, 120.0], [10.0, 20.0], [0.0, 0.5], [0.9, 0.8])
    v, z, s = (ax.lines[0] for ax in fig.axes[:3])
    np.testing.assert_allclose(v.get_xdata(), [0.0, 1.0])
    np.testing.assert_allclose(v.get_ydata(), [36.0, 72.0])
    np.testing.assert_allclose(z.get_ydata(), [0.0, 0.5])
    np.testing.assert_allclose(s.get_ydata(), [90.0, 80.0])


def test_powertrain_panels_per_machine(paper_cfg):
    """One efficiency-map panel per machine, each with its three series of points."""
    from mltd_opt import drivetrain
    from mltd_opt.plots.powertrain import PANEL_SIZE, plot_powertrain

    machines = drivetrain.from_config(paper_cfg).electric_machines
    omega = np.full((3, 2), 300.0)
    torque = np.array([[20.0, 30.0], [10.0, 15.0], [0.0, 5.0]])
    maps = [(name, m, omega, torque) for name, m in machines.items()]
    fig = plot_powertrain(maps, [40.0, 80.0])
    labels = [c.get_label() for c in fig.axes[0].collections if c.get_label()[:1] != "_"]
    assert labels == ["left turn", "straight", "right turn"]
    assert len(fig.axes) == 2 * len(maps)  # a map and its colour bar per machine
    assert tuple(fig.get_size_inches()) == (PANEL_SIZE[0] * len(maps), PANEL_SIZE[1])


def test_ymd_plot_png(tmp_path):
    """``ymd --plot`` writes the yaw-moment diagram at its fixed size."""
    from mltd_opt.plots.ymd import SIZE

    out = tmp_path / "ymd.png"
    argv = ["ymd", "--speed-kmh", "60", "--mu", "1.1", "--plot", str(out)]
    assert main([*argv, "--sideslip-deg=-2:2:2", "--steer-deg", "0:4:2"]) == 0
    assert_image(out, SIZE)


@pytest.mark.slow
def test_handling_plot_png(tmp_path):
    """``handling --plot`` writes the manoeuvre's time histories at their fixed size."""
    from mltd_opt.plots.handling import SIZE

    out = tmp_path / "step.png"
    argv = ["handling", "--manoeuvre", "step_steer", "--speed-kmh", "60", "--plot", str(out)]
    assert main(argv) == 0  # ok or limited
    assert_image(out, SIZE)
