"""The named machines of the paper and their data: empirical models with source and validity.

Every machine here is a named function returning an :class:`ElectricMachine` built from a data
file in ``mltd_opt/data`` (each file keeps its ``# SOURCE`` provenance lines) through a loss model
fitted with :func:`~mltd_opt.machines.loss_model.fit_loss_model`. :data:`MACHINES` lists them by
name and :func:`machine_by_name` builds one, so an alternative model (a new data set, another fit)
is one more factory function and one more entry.

Traction motor M (Nissan Leaf, paper Fig. 17): :func:`leaf_traction_motor`
-----------------------------------------------------------------------------
* Loss data: the Motor-CAD "Nissan Leaf sample" map (``LEAF_MotorCAD_sample_map_loss.csv``,
  motor only, 375 V, 65 C; 39 speeds 500-10 000 rpm x 60 torques, motoring and generating),
  the only physically consistent source (efficiency and each loss component from one
  electromagnetic model). Fitted on its points inside the paper's clipped envelope (280 N m,
  80 kW) with ``|T| >= 1 N m`` (the file's near-zero-torque rows carry placeholder zeros),
  motoring and generating together (n = 1701). ``T_ref = 280 N m``, ``omega_ref = 10 000 rpm``.
  Fit quality against the Motor-CAD efficiency (motor only, ``|T| >= 5 N m``, inside the
  80 kW envelope): RMS 0.26 / max 0.8 efficiency points motoring (n = 746), RMS 0.25 / max 1.1
  points generating (n = 762); asserted in ``tests/test_machines.py`` (RMS < 0.5, max < 1.0 /
  1.5) with :func:`~mltd_opt.machines.loss_model.efficiency_fit_error`. Cross-checks only: the
  25 digitised Leaf points differ by RMS 2.1 / max 3.5 points (Motor-CAD is 1-3 points more
  efficient at light load), the 15x15 course table by RMS 5.0 points read rows = speed, 3.9
  transposed (worst near stall).
* Inverter: ``eta_inv = 0.96``, the median of the in-envelope entries of the 15x15 Leaf inverter
  table (``LEAF_inverter_eff_15x15_percent.csv``); the median of a table's entries does not depend
  on which axis is speed, so the table's orientation ambiguity does not matter. Pass
  ``inverter_efficiency=1.0`` for the motor alone.
* Envelope: ``T_max(omega) = min(280 N m, 80 kW/|omega|)`` (corner 2728 rpm), zero above the top
  speed. The Motor-CAD machine (peak 138 kW, 280 N m to 4250 rpm) can deliver this envelope
  everywhere, so it is a pure clip. Top speed 10 500 rpm (about the production Leaf's): the paper's
  160 km/h needs 10 212 rpm with r_m = 7.94 and R_w = 0.33 m, and 10 500 rpm limits the car to
  164.5 km/h. Between 10 000 and 10 500 rpm the loss model extrapolates the fit (5 % in speed).
* Versus the paper: its Fig. 17 map is not in the text. Its straight-driving ``eta_sys`` (0.781
  at 20 km/h, 0.837 at 115 km/h; eq. 49 with ``eta_t = 0.97`` and no DM power) implies
  ``eta_M`` of about 0.805 at (8.4 N m, 1280 rpm) and 0.863 at (26 N m, 7340 rpm); this model
  gives 0.89 and 0.92 there, so system efficiencies computed with it come out higher.

Traction motor M from the measured Leaf tables: :func:`leaf_table_traction_motor`
-----------------------------------------------------------------------------------
Name ``"leaf_tables"``: the same envelope, motor and inverter losses fitted to the 15x15 Leaf
motor and inverter tables, the inverter with a fixed (idling) loss; see
:mod:`mltd_opt.machines.leaf_tables` for the fit, its errors and the tables' caveats.

Distributing motor DM (Prius, scaled; paper Fig. 22): :func:`prius_distributing_motor`
---------------------------------------------------------------------------------------
* Loss data: ADVISOR ``MC_PRIUS_JPN`` raw (motor-only) efficiency table, converted to losses as
  ADVISOR does, ``loss = (1/eta - 1) T omega`` on positive torque and speed, symmetric about zero
  torque. Fitted on the 49 measured points inside the continuous envelope at 500-4500 rpm (the
  6000 rpm row is a copy of the 4500 rpm row, the zero row and column are placeholders).
  ``T_ref = 305 N m``, ``omega_ref = 6000 rpm``. Fit quality against ``0.95 x raw`` (the map
  ADVISOR uses): RMS 0.44 / max 1.5 efficiency points over all 49 points, RMS 0.30 / max 0.75
  at ``T >= 35 N m`` (the 5 N m column is the worst); against the copied 6000 rpm row (an
  extrapolation for the fit) RMS 2.3 points.
* Inverter: ``eta_inv = 0.95``, ADVISOR's factor for inverter/controller losses, so the DM's
  ``P_el`` is on the same DC-bus footing as M's.
* No-load loss: the file's zero-torque column is a placeholder (ADVISOR copies the 5 N m loss
  there), so it is not fitted; the loss at zero torque is the fit's speed terms (``|s|``,
  ``s^2``; ``s^4`` fits to 0), extrapolated from the 5-305 N m columns. It lies below the 5 N m
  loss by that column's copper loss only (3.3 W of the base machine), as it should for a PM
  machine whose magnet-induced iron loss does not depend on torque, and is within 9 % of the 5 N m
  loss at 500-4500 rpm. The constant-efficiency inverter has no fixed loss: at zero torque it
  adds ``(1/0.95 - 1)`` of the motor's no-load loss (it "idles" only through that). The paper's
  DM spins with the wheels in straight driving (``omega_DM = omega_w`` for the neutral set):
  160.8 / 482.3 / 924.4 rpm at 20 / 60 / 115 km/h, no-load loss 10.9 / 40.4 / 97.4 W (motor)
  + 0.6 / 2.1 / 5.1 W (inverter) = 11.5 / 42.5 / 102.5 W.
* Envelope: 305 N m up to 940 rpm, then the constant power of the data (30.02 kW, median of
  ``T*omega`` over the constant-power points), to 6000 rpm; generating ``-T_max`` as in ADVISOR.

The paper's DM, the Prius map scaled ADVISOR-style by 0.8 and 0.25
(:mod:`mltd_opt.machines.electric_machine`), has 0.8 x 305 = 244 N m, 0.25 x 6000 = 1500 rpm and
0.8 x 0.25 x 30 kW = 6 kW.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable

import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.machines._checks import check_scalar, is_symbolic
from mltd_opt.machines.data_files import (
    leaf_inverter_table_15x15,
    leaf_motorcad_map,
    prius_efficiency_table,
    prius_torque_envelope,
)
from mltd_opt.machines.electric_machine import ElectricMachine
from mltd_opt.machines.leaf_tables import (
    leaf_table_inverter_loss_model,
    leaf_table_motor_loss_model,
)
from mltd_opt.machines.loss_model import LossModel, fit_loss_model
from mltd_opt.schema import SchemaError
from mltd_opt.units import RPM_TO_RADPS

__all__ = [
    "MACHINES",
    "machine_by_name",
    "leaf_traction_motor",
    "leaf_table_traction_motor",
    "base_prius_motor",
    "prius_distributing_motor",
    "leaf_loss_model",
    "prius_loss_model",
    "leaf_inverter_efficiency",
]

# Fit regions, see the module docstring.
_LEAF_FIT_TORQUE_NM = 280.0  # the paper's rating of M
_LEAF_FIT_POWER_W = 80e3
_LEAF_FIT_MIN_TORQUE_NM = 1.0  # Motor-CAD near-zero-torque rows carry placeholder powers
_LEAF_TORQUE_REF_NM = 280.0
_LEAF_SPEED_REF_RPM = 10000.0  # top speed of the Motor-CAD grid
_PRIUS_FIT_MAX_SPEED_RPM = 4500.0  # 6000 rpm row is a copy of the 4500 rpm row
_PRIUS_INVERTER_EFFICIENCY = 0.95  # ADVISOR's factor in MC_PRIUS_JPN.m


@functools.cache
def leaf_loss_model() -> LossModel:
    """Motor loss of M fitted to the Motor-CAD map inside 280 N m / 80 kW (motor only).

    Returns
    -------
    LossModel
        ``T_ref = 280 N m``, ``omega_ref = 10 000 rpm``; see the module docstring.
    """
    d = leaf_motorcad_map()
    omega = d["speed_rpm"] * RPM_TO_RADPS
    torque = d["torque_nm"]
    t_max = np.minimum(_LEAF_FIT_TORQUE_NM, _LEAF_FIT_POWER_W / omega)
    sel = (np.abs(torque) >= _LEAF_FIT_MIN_TORQUE_NM) & (np.abs(torque) <= t_max * (1 + 1e-6))
    return fit_loss_model(
        torque[sel],
        omega[sel],
        d["loss_w"][sel],
        torque_ref_nm=_LEAF_TORQUE_REF_NM,
        speed_ref_radps=_LEAF_SPEED_REF_RPM * RPM_TO_RADPS,
        source=(
            "LEAF_MotorCAD_sample_map_loss.csv (Motor-CAD, motor only): Total_Loss at "
            f"{int(sel.sum())} points with 1 N m <= |T| <= min(280 N m, 80 kW/omega), "
            "motoring and generating; weighted NNLS"
        ),
    )


@functools.cache
def leaf_inverter_efficiency() -> float:
    """Constant inverter efficiency of M: median of the 15x15 Leaf inverter table [-].

    Returns
    -------
    float
        Median of the table's in-envelope (non-zero) entries; independent of the table's
        ambiguous orientation.
    """
    _, _, eff = leaf_inverter_table_15x15()
    return float(np.median(eff[eff > 0]))


def _prius_fit_points():
    """Points of the Prius raw map used in the fit: (T [N m], omega [rad/s], eta_raw [-])."""
    speed_rpm, torque, eff = prius_efficiency_table()
    env_rpm, env_t = prius_torque_envelope()
    n_grid, t_grid = np.meshgrid(speed_rpm, torque, indexing="ij")
    t_lim = mnp.interp_linear(n_grid, env_rpm, env_t)
    sel = (
        (n_grid > 0)
        & (n_grid <= _PRIUS_FIT_MAX_SPEED_RPM)
        & (t_grid > 0)
        & (t_grid <= t_lim * (1 + 1e-9))
    )
    return t_grid[sel], n_grid[sel] * RPM_TO_RADPS, eff[sel]


@functools.cache
def prius_loss_model() -> LossModel:
    """Motor loss of the Prius base machine fitted to ADVISOR's raw (motor-only) map.

    Returns
    -------
    LossModel
        ``T_ref = 305 N m``, ``omega_ref = 6000 rpm``; see the module docstring.
    """
    torque, omega, eta = _prius_fit_points()
    loss = (1.0 / eta - 1.0) * torque * omega
    env_rpm, env_t = prius_torque_envelope()
    return fit_loss_model(
        torque,
        omega,
        loss,
        torque_ref_nm=float(np.max(env_t)),
        speed_ref_radps=float(np.max(env_rpm)) * RPM_TO_RADPS,
        source=(
            "MC_PRIUS_JPN_eff_map.txt (ADVISOR, raw motor-only table): loss = (1/eta - 1) T w at "
            f"{torque.size} points 500-4500 rpm inside the continuous envelope; weighted NNLS"
        ),
    )


def leaf_traction_motor(
    max_torque_nm: float = 280.0,
    rated_power_w: float = 80e3,
    max_speed_rpm: float = 10500.0,
    inverter_efficiency: float | None = None,
) -> ElectricMachine:
    """Traction motor M: Nissan Leaf class, Motor-CAD loss fit, paper's 280 N m / 80 kW.

    Parameters
    ----------
    max_torque_nm : float
        Peak torque [N m], > 0 (paper: 280).
    rated_power_w : float
        Rated (peak) power [W], > 0 (paper: 80 kW).
    max_speed_rpm : float
        Top speed [rpm], > 0 (default 10 500; the paper's 160 km/h needs 10 212 rpm).
    inverter_efficiency : float or None
        Constant inverter efficiency in (0, 1] [-]; None = :func:`leaf_inverter_efficiency`
        (0.96); 1.0 = motor only.

    Returns
    -------
    ElectricMachine
        Unscaled machine (``torque_scale = speed_scale = 1``).

    Notes
    -----
    Source: Motor-CAD "Nissan Leaf sample" loss map (motor only) and the 15x15 Leaf inverter
    table (median). Validity: the loss fit covers 500-10 000 rpm and
    ``1 N m <= |T| <= min(280 N m, 80 kW/omega)``, motoring and generating; between 10 000 rpm
    and the 10 500 rpm top speed, and for larger ``max_torque_nm`` / ``rated_power_w``, it is
    extrapolated. Below 1 N m and 500 rpm the smooth loss terms are a model, not data.
    """
    eta_inv = leaf_inverter_efficiency() if inverter_efficiency is None else inverter_efficiency
    eta_inv = check_scalar(eta_inv, "inverter_efficiency", hi=1.0)
    return _leaf_machine(
        "M (Nissan Leaf)",
        (max_torque_nm, rated_power_w, max_speed_rpm),
        leaf_loss_model(),
        eta_inv,
        None,
        lambda t_pk, p, n_max: (
            f"Leaf-class IPM, envelope min({t_pk:g} N m, {p / 1e3:g} kW/omega) to "
            f"{n_max:g} rpm; inverter eta {eta_inv:g}; loss: {leaf_loss_model().source}"
        ),
    )


def _leaf_machine(name, envelope, loss_model, eta_inv, inverter_loss_model, describe):
    """An unscaled M from its envelope ``(T_peak [N m], P [W], n_max [rpm])`` (checked here;
    CasADi symbols pass: the DOE's envelope over M's ratings, described without numbers)."""
    t_pk = check_scalar(envelope[0], "max_torque_nm", allow_symbolic=True)
    p = check_scalar(envelope[1], "rated_power_w", allow_symbolic=True)
    n_max = check_scalar(envelope[2], "max_speed_rpm", allow_symbolic=True)
    symbolic = any(is_symbolic(x) for x in (t_pk, p, n_max))
    return ElectricMachine(
        name=name,
        base_peak_torque_nm=t_pk,
        base_rated_power_w=p,
        base_max_speed_radps=n_max * RPM_TO_RADPS,
        loss_model=loss_model,
        inverter_efficiency=eta_inv,
        inverter_loss_model=inverter_loss_model,
        description=f"{name}, envelope over CasADi symbols"
        if symbolic
        else describe(t_pk, p, n_max),
    )


def leaf_table_traction_motor(
    max_torque_nm: float = 280.0,
    rated_power_w: float = 80e3,
    max_speed_rpm: float = 10500.0,
    *,
    inverter_efficiency: float | None = None,
) -> ElectricMachine:
    """Traction motor M from the measured 15x15 Leaf tables: motor and inverter as losses.

    The signature is :func:`leaf_traction_motor`'s (``inverter_efficiency`` by keyword).

    Parameters
    ----------
    max_torque_nm, rated_power_w, max_speed_rpm : float
        Envelope as :func:`leaf_traction_motor`: peak torque [N m], rated power [W], top
        speed [rpm], each > 0.
    inverter_efficiency : float or None
        None (default): the inverter is
        :func:`~mltd_opt.machines.leaf_tables.leaf_table_inverter_loss_model` (a fixed loss,
        idling at zero torque, plus load-dependent losses); a number in (0, 1]: a constant
        inverter efficiency instead [-] (1.0 = motor only).

    Returns
    -------
    ElectricMachine
        Unscaled machine (``torque_scale = speed_scale = 1``) with the envelope of
        :func:`leaf_traction_motor` and the motor loss
        :func:`~mltd_opt.machines.leaf_tables.leaf_table_motor_loss_model`.

    Notes
    -----
    Source: the 15x15 Leaf motor and inverter tables (whole percent, digitised, no stated
    provenance; see the data files' SOURCE lines), see :mod:`mltd_opt.machines.leaf_tables`.
    Validity: 203-9,684 rpm and 4.4-279 N m inside the tables' envelope, motoring; generating
    is the same loss at the same ``(|T|, |omega|)``; above 9,684 rpm and below 4.4 N m the
    smooth model extrapolates.
    """
    if inverter_efficiency is None:
        inverter, eta_inv = leaf_table_inverter_loss_model(), 1.0
        inv_text = f"inverter loss: {inverter.source}"
    else:
        inverter = None
        eta_inv = check_scalar(inverter_efficiency, "inverter_efficiency", hi=1.0)
        inv_text = f"inverter eta {eta_inv:g}"
    motor = leaf_table_motor_loss_model()
    return _leaf_machine(
        "M (Nissan Leaf tables)",
        (max_torque_nm, rated_power_w, max_speed_rpm),
        motor,
        eta_inv,
        inverter,
        lambda t_pk, p, n_max: (
            f"Leaf IPM from the measured 15x15 tables, envelope min({t_pk:g} N m, "
            f"{p / 1e3:g} kW/omega) to {n_max:g} rpm; motor loss: {motor.source}; {inv_text}"
        ),
    )


def base_prius_motor(inverter_efficiency: float = _PRIUS_INVERTER_EFFICIENCY) -> ElectricMachine:
    """Unscaled Prius (ADVISOR ``MC_PRIUS_JPN``) 30 kW PM motor with inverter.

    Parameters
    ----------
    inverter_efficiency : float
        Constant inverter efficiency in (0, 1] [-] (ADVISOR: 0.95; 1.0 = motor only).

    Returns
    -------
    ElectricMachine
        305 N m to 940 rpm, 30.02 kW, 6000 rpm (all read from the envelope table).

    Notes
    -----
    Source: ADVISOR ``MC_PRIUS_JPN`` (raw motor-only efficiency table, continuous torque
    envelope, 0.95 inverter factor). Validity: the loss fit covers 500-4500 rpm and
    5-305 N m inside the continuous envelope (49 points); 4500-6000 rpm is extrapolated (the
    file's 6000 rpm row is a copy), generating is ADVISOR's mirror of motoring.
    """
    eta_inv = check_scalar(inverter_efficiency, "inverter_efficiency", hi=1.0)
    env_rpm, env_t = prius_torque_envelope()
    t_pk = float(np.max(env_t))
    const_power = (env_rpm > 0) & (env_t < t_pk)
    p = float(np.median(env_t[const_power] * env_rpm[const_power] * RPM_TO_RADPS))
    return ElectricMachine(
        name="Prius MC_PRIUS_JPN",
        base_peak_torque_nm=t_pk,
        base_rated_power_w=p,
        base_max_speed_radps=float(np.max(env_rpm)) * RPM_TO_RADPS,
        loss_model=prius_loss_model(),
        inverter_efficiency=eta_inv,
        description=(
            f"ADVISOR MC_PRIUS_JPN: min({t_pk:g} N m, {p / 1e3:.2f} kW/omega) to "
            f"{float(np.max(env_rpm)):g} rpm; inverter eta {eta_inv:g}; loss: "
            f"{prius_loss_model().source}"
        ),
    )


def prius_distributing_motor(
    torque_scale=0.8, speed_scale=0.25, inverter_efficiency: float = _PRIUS_INVERTER_EFFICIENCY
) -> ElectricMachine:
    """Distributing motor DM: the Prius machine scaled ADVISOR-style.

    Parameters
    ----------
    torque_scale, speed_scale : float, SX or MX
        Scale factors ``kT``, ``kw`` > 0 [-] (paper: 0.8 and 0.25 -> 244 N m, 6 kW, 1500 rpm).
    inverter_efficiency : float
        Constant inverter efficiency in (0, 1] [-] (ADVISOR: 0.95).

    Returns
    -------
    ElectricMachine
        The scaled machine.

    Notes
    -----
    Source and validity as :func:`base_prius_motor`, with the torque axis scaled by ``kT`` and
    the speed axis by ``kw`` (paper case: fitted to 4 N m-244 N m, 125-1125 rpm). Scaling one
    map is ADVISOR's linear extrapolation; it does not model how a smaller machine's losses
    really change.
    """
    machine = base_prius_motor(inverter_efficiency).scaled(torque_scale, speed_scale)
    return dataclasses.replace(machine, name="DM (Prius, scaled)")


MACHINES: dict[str, Callable[..., ElectricMachine]] = {
    "leaf_motorcad": leaf_traction_motor,
    "leaf_tables": leaf_table_traction_motor,
    "prius_mc_prius_jpn": base_prius_motor,
    "prius_scaled_dm": prius_distributing_motor,
}
"""The named machine models: name -> factory (keyword arguments as the factory's)."""


def machine_by_name(name: str, **kwargs) -> ElectricMachine:
    """Build a machine of :data:`MACHINES` by name.

    Parameters
    ----------
    name : str
        A key of :data:`MACHINES` (``"leaf_motorcad"`` is the paper's M,
        ``"prius_scaled_dm"`` its DM).
    **kwargs : object
        Arguments of the factory (e.g. ``inverter_efficiency``).

    Returns
    -------
    ElectricMachine
        The machine.

    Raises
    ------
    SchemaError
        If ``name`` is not a known machine (the message lists the valid names).
    """
    if name not in MACHINES:
        raise SchemaError(f"unknown machine {name!r}; valid: {', '.join(MACHINES)}")
    return MACHINES[name](**kwargs)
