"""The drivetrain's numbers as inputs of the fast kernel: its form, its inputs, its symbols.

The machine-limit rows of the kernel (:mod:`~mltd_opt.analysis.cornering.fast_kernel`) are
the drivetrain's own (:meth:`~mltd_opt.drivetrain.Drivetrain.limit_rows`), written over a copy
of the drivetrain whose numbers are CasADi symbols (:func:`symbolic_drivetrain`):

* every numeric field of its config sections (the dataclass fields of the drivetrain that
  are dataclasses, walked recursively: gear ratios or tooth counts, r_m, eta_t, the mesh
  model's efficiencies, a clutch's capacity, ...), named ``<field>.<name>``
  (``gear.motor_ratio``, ``params.efficiency``);
* the envelope of each electric machine (``<machine>.peak_torque_nm``, ``.rated_power_w``,
  ``.max_speed_radps``), computed from the config by the machine's own model (a map, a
  scaling) outside the kernel, so a motor rating or the DM's scale is a number per point.

What stays in the code is the *form* (:class:`DrivetrainForm`): the kind, its sections'
classes and their non-numeric fields (loss model, flags, the traction motor's model), and the
machines' names. One kernel serves every drivetrain of a form: a sweep with another r_m, tooth
count or motor rating compiles nothing.
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from mltd_opt.drivetrain.base import LimitPoint
from mltd_opt.machines import MachineEnvelope

__all__ = [
    "DrivetrainForm",
    "MACHINE_INPUTS",
    "drivetrain_form",
    "drivetrain_inputs",
    "symbolic_drivetrain",
]

#: Per electric machine, its envelope as kernel inputs (SI: N m, W, rad/s).
MACHINE_INPUTS = ("peak_torque_nm", "rated_power_w", "max_speed_radps")


def _is_number(value) -> bool:
    """A real number that is not a flag (int, float, numpy scalar)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _leaves(obj, prefix: str = "") -> list[tuple[str, object]]:
    """(dotted name, value) of every field of a dataclass instance, sections walked into."""
    out = []
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        name = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            out += _leaves(value, f"{name}.")
        else:
            out.append((name, value))
    return out


@dataclass(frozen=True)
class DrivetrainForm:
    """What a drivetrain's limit rows' code depends on: everything but its numbers.

    Two drivetrains of one form differ only in the numbers :func:`drivetrain_inputs`
    returns, so their kernels are one.

    Parameters
    ----------
    kind : str
        The drivetrain class (module and name).
    fixed : tuple
        (dotted name, value) of every non-numeric field (flags, choices, None sections) and
        of the numeric fields that cannot be inputs (see :func:`drivetrain_form`).
    numbers : tuple of str
        Dotted names of the numeric fields that are inputs, in the kernel's input order.
    machines : tuple of str
        The electric machines' names, in the kernel's input order.
    template : Drivetrain
        One drivetrain of the form (its numbers are replaced by symbols before use; not part
        of the form's identity).
    """

    kind: str
    fixed: tuple
    numbers: tuple
    machines: tuple
    template: object = field(compare=False, repr=False, default=None)

    @property
    def input_names(self) -> tuple[str, ...]:
        """The kernel's drivetrain inputs: the numeric fields, then each machine's envelope."""
        env = tuple(f"{m}.{q}" for m in self.machines for q in MACHINE_INPUTS)
        return (*self.numbers, *env)


def drivetrain_form(dt) -> DrivetrainForm:
    """The form of a drivetrain (its kind, non-numeric fields and machines' names).

    Every numeric field is an input where the kind's limit rows can be written over a symbol
    in its place; a field the rows branch on in Python (``max(cap, 1.0)`` of the brake kind's
    scale) cannot, and stays fixed, part of the form (found by building the rows over the
    symbols: each such field is fixed in turn, first the one that alone lets them build;
    where no single one does, every number is fixed: a kernel per config, as before).

    Parameters
    ----------
    dt : Drivetrain
        A drivetrain (a frozen dataclass of config sections).

    Returns
    -------
    DrivetrainForm
        Hashable; equal for drivetrains that differ only in their inputs' numbers.
    """
    return _form(dt)


@lru_cache(maxsize=64)
def _form(dt) -> DrivetrainForm:
    """:func:`drivetrain_form`, cached per drivetrain (the probe builds the rows)."""
    leaves = _leaves(dt)
    kind = f"{type(dt).__module__}.{type(dt).__qualname__}"
    nonnum = tuple((n, v) for n, v in leaves if not _is_number(v))
    nums = [(n, v) for n, v in leaves if _is_number(v)]
    machines = tuple(dt.electric_machines)

    def form(fixed_names):
        fixed = nonnum + tuple((n, float(v)) for n, v in nums if n in fixed_names)
        free = tuple(n for n, _ in nums if n not in fixed_names)
        return DrivetrainForm(kind, fixed, free, machines, dt)

    out = form(set())
    if _builds(out):
        return out
    fixed: set = set()
    while True:
        trial = next((n for n, _ in nums if n not in fixed and _builds(form(fixed | {n}))), None)
        if trial is None:  # no single field more lets the rows build: every number fixed
            return DrivetrainForm(kind, nonnum + tuple(nums), (), (), dt)
        fixed.add(trial)
        if _builds(form(fixed)):
            return form(fixed)


def _builds(form: DrivetrainForm) -> bool:
    """Whether the form's limit rows build over symbols (no Python branch on an input)."""
    pt = ca.SX.sym("point", 5)
    point = LimitPoint(pt[0], pt[1], pt[1], pt[2], pt[3], pt[4], pt[0] * pt[1])
    try:
        eta = ca.SX.sym("drivetrain", len(form.input_names))
        symbolic_drivetrain(form, eta).limit_rows(point)
    except (RuntimeError, TypeError, AttributeError, NotImplementedError):
        return False
    return True


def drivetrain_inputs(dt, form: DrivetrainForm | None = None) -> np.ndarray:
    """A drivetrain's kernel inputs (:attr:`DrivetrainForm.input_names` in order).

    Parameters
    ----------
    dt : Drivetrain
        The drivetrain.
    form : DrivetrainForm, optional
        Its form (default :func:`drivetrain_form` of ``dt``).

    Returns
    -------
    ndarray
        The numeric fields in their config units, then each machine's peak torque [N m],
        rated power [W] and top speed [rad/s].
    """
    form = drivetrain_form(dt) if form is None else form
    values = dict(_leaves(dt))
    env = [
        float(getattr(dt.electric_machines[m], q)) for m in form.machines for q in MACHINE_INPUTS
    ]
    return np.array([float(values[n]) for n in form.numbers] + env)


def _replaced(obj, symbols: dict, prefix: str = ""):
    """A copy of a dataclass instance with the numeric fields named in ``symbols`` replaced."""
    changes = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        name = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            changes[f.name] = _replaced(value, symbols, f"{name}.")
        elif name in symbols:
            changes[f.name] = symbols[name]
    return dataclasses.replace(obj, **changes)


def symbolic_drivetrain(form: DrivetrainForm, theta):
    """A drivetrain of the form whose numbers are the symbols ``theta``.

    Parameters
    ----------
    form : DrivetrainForm
        The form (its template gives the classes and non-numeric fields).
    theta : casadi.SX
        (len(form.input_names),) symbols, in :attr:`DrivetrainForm.input_names`' order.

    Returns
    -------
    Drivetrain
        The template with every numeric field and every machine's envelope symbolic; its
        :meth:`~mltd_opt.drivetrain.Drivetrain.limit_rows` are CasADi expressions of theta.

    Raises
    ------
    TypeError
        Where the kind's ``electric_machines`` is no cached property (the symbolic machines
        could not be set) or theta has the wrong size.
    """
    names = form.input_names
    if theta.numel() != len(names):
        raise TypeError(f"{theta.numel()} drivetrain symbols for {len(names)} inputs")
    sym = {n: theta[i] for i, n in enumerate(names)}
    dt = _replaced(form.template, {n: sym[n] for n in form.numbers})
    if not form.machines:  # every number fixed (see drivetrain_form): the config's machines
        return form.template
    machines = {
        m: MachineEnvelope(*(sym[f"{m}.{q}"] for q in MACHINE_INPUTS), name=m)
        for m in form.machines
    }
    dt.__dict__["electric_machines"] = machines  # a cached property: the instance's value wins
    if dt.electric_machines is not machines:
        raise TypeError(f"{form.kind}.electric_machines is no cached property")
    return dt
