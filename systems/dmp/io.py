"""Saving and loading learned DMPs (``mpdrake.common.files`` format, kind "dmp", version 1).

A loaded payload is checked field by field before anything is built: a file that passes its
checksum can still have been written by other code or re-signed after a careless edit, and
the constructors' own checks do not know which field of a file they are looking at.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

import numpy as np

from mpdrake.common.files import (PayloadFields, load_versioned, register_kind,
                                          write_versioned)

from .bases import Basis, DiscretePeriodicBasis, GaussianBasis, VonMisesBasis
from .formulation import DmpFormulation
from .phase import DiscretePeriodicPhase
from .primitive import DmpPrimitive

KIND = "dmp"
VERSION = 1

_FIELDS = ("formulation", "basis", "weights", "y0", "goal", "ydot0", "tempo", "phase0",
           "duration")

_DEFAULTS = {x.name: x.default for x in dataclasses.fields(DmpFormulation)
             if x.default is not dataclasses.MISSING}

# The basis each kind of formulation is fitted with (``DmpFormulation.basis_for``).
BASIS_OF_KIND = {"discrete": "gaussian", "periodic": "von_mises",
                 "discrete_periodic": "discrete_periodic"}


def primitive_to_dict(primitive: DmpPrimitive) -> dict:
    """The JSON-ready content of a primitive (plain lists and numbers)."""
    return {
        "formulation": dataclasses.asdict(primitive.formulation),
        "basis": primitive.basis.to_dict(),
        "weights": primitive.weights.tolist(),
        "y0": primitive.y0.tolist(),
        "goal": primitive.goal.tolist(),
        "ydot0": primitive.ydot0.tolist(),
        "tempo": primitive.tempo,
        "phase0": primitive.phase0.tolist(),
        "duration": primitive.duration,
    }


def primitive_from_dict(data: dict, where: str = "") -> DmpPrimitive:
    """Inverse of ``primitive_to_dict``. A missing, unknown, malformed or inconsistent field
    raises ValueError naming it (prefixed by ``where``, the dict's path in a larger payload)."""
    top = PayloadFields(data, where)
    top.expect(_FIELDS)
    form = formulation_from_fields(top.object("formulation"))
    basis_fields = top.object("basis")
    basis = basis_from_fields(basis_fields)
    _check_basis_matches(basis_fields, basis, form, top.path("formulation"))
    weights = top.matrix("weights")
    if weights.shape[0] != basis.size:
        raise top.error("weights", f"{weights.shape[0]} rows but the basis has {basis.size} "
                                   f"kernels")
    n_dof = weights.shape[1]
    per_dof = {name: _per_dof(top, name, n_dof) for name in ("y0", "goal", "ydot0")}
    tempo = top.number("tempo", positive=True)
    duration = top.number("duration", positive=True)
    phase0 = _phase0(top, form)
    try:  # the checks above cover the constructor's; this names the payload if they drift
        return DmpPrimitive(formulation=form, basis=basis, weights=weights, tempo=tempo,
                            phase0=phase0, duration=duration, **per_dof)
    except (ValueError, TypeError) as err:
        raise ValueError(f"payload {where or 'primitive'!r} is inconsistent: {err}") from None


def formulation_from_fields(f: PayloadFields) -> DmpFormulation:
    """A ``DmpFormulation`` from its payload object; fields with a default may be omitted."""
    fields = dataclasses.fields(DmpFormulation)
    f.expect([x.name for x in fields if _no_default(x)],
             [x.name for x in fields if not _no_default(x)])
    kind = f.text("kind", choices=BASIS_OF_KIND)
    scale = f.text("scale", choices=("goal", "phase", "amplitude", "none"))
    if kind != "discrete" and scale in ("goal", "phase"):
        raise f.error("scale", f"{scale!r} scales by the discrete phase s; a {kind} "
                               f"formulation has none (use 'amplitude' or 'none')")
    values = dict(
        name=f.text("name"), kind=kind, scale=scale,
        alpha_z=f.number("alpha_z", positive=True), beta_z=f.number("beta_z", positive=True),
        n_kernels=f.integer("n_kernels", minimum=2),
        alpha_s=f.number("alpha_s", positive=kind == "discrete", default=_DEFAULTS["alpha_s"]),
        kernel_width=f.number("kernel_width", positive=kind == "periodic",
                              default=_DEFAULTS["kernel_width"]),
        amplitude=f.number("amplitude", default=_DEFAULTS["amplitude"]),
        n_discrete_kernels=f.integer("n_discrete_kernels",
                                     minimum=2 if kind == "discrete_periodic" else 0,
                                     default=_DEFAULTS["n_discrete_kernels"]),
        dp_phase=_dp_phase(f.object("dp_phase")) if f.has("dp_phase") else DiscretePeriodicPhase(),
        reference=f.text("reference", default=_DEFAULTS["reference"]),
    )
    try:
        return DmpFormulation(**values)
    except ValueError as err:
        raise ValueError(f"payload field {f.where!r}: {err}") from None


def _dp_phase(f: PayloadFields) -> DiscretePeriodicPhase:
    fields = dataclasses.fields(DiscretePeriodicPhase)
    f.expect([], [x.name for x in fields])
    values = {x.name: (f.boolean(x.name) if isinstance(x.default, bool) else
                       f.number(x.name, positive=True))
              for x in fields if f.has(x.name)}
    try:
        return DiscretePeriodicPhase(**values)
    except ValueError as err:
        raise ValueError(f"payload field {f.where!r}: {err}") from None


def basis_from_fields(b: PayloadFields) -> Basis:
    """A kernel basis from its payload object (``Basis.to_dict``): centres and widths of
    matching lengths, finite, widths > 0."""
    kind = b.text("kind", choices=("gaussian", "von_mises", "discrete_periodic"))
    if kind in ("gaussian", "von_mises"):
        b.expect(["kind", "centers", "widths"])
        centers, widths = _kernels(b, "centers", "widths")
        return (GaussianBasis if kind == "gaussian" else VonMisesBasis)(centers, widths)
    b.expect(["kind", "periodic_centers", "periodic_widths", "discrete_centers",
              "discrete_widths", "mu1", "mu2"])
    periodic_centers, periodic_widths = _kernels(b, "periodic_centers", "periodic_widths")
    discrete_centers = b.matrix("discrete_centers")
    if discrete_centers.shape[1] != 2:
        raise b.error("discrete_centers", f"rows must be points (x, y) of the phase plane, "
                                          f"got {discrete_centers.shape[1]} entries per row")
    discrete_widths = b.vector("discrete_widths", positive=True)
    if discrete_widths.size != discrete_centers.shape[0]:
        raise b.error("discrete_widths", f"{discrete_widths.size} entries but "
                                         f"'discrete_centers' has {discrete_centers.shape[0]}")
    mu1, mu2 = b.number("mu1", positive=True), b.number("mu2", positive=True)
    if not mu1 < mu2:
        raise b.error("mu2", f"{mu2!r} must be above mu1 = {mu1!r} (the gates blend between)")
    return DiscretePeriodicBasis(periodic_centers, periodic_widths, discrete_centers,
                                 discrete_widths, mu1, mu2)


def _kernels(b: PayloadFields, centers: str, widths: str) -> tuple[np.ndarray, np.ndarray]:
    c = b.vector(centers)
    w = b.vector(widths, positive=True)
    if w.size != c.size:
        raise b.error(widths, f"{w.size} entries but {centers!r} has {c.size}")
    return c, w


def _check_basis_matches(b: PayloadFields, basis: Basis, form: DmpFormulation,
                         form_path: str) -> None:
    """The basis is the one the formulation describes: its kind and its kernel counts."""
    expected = BASIS_OF_KIND[form.kind]
    if basis.kind != expected:
        raise b.error("kind", f"a {basis.kind!r} basis, but the formulation is "
                              f"{form.kind!r} ('{form_path}.kind'), which uses a {expected!r} "
                              f"basis")
    if isinstance(basis, DiscretePeriodicBasis):
        counts = {"n_kernels": basis.periodic_centers.size,
                  "n_discrete_kernels": basis.discrete_widths.size}
        law = form.dp_phase
        for name, value, own in (("mu1", basis.mu1, law.mu1), ("mu2", basis.mu2, law.mu2)):
            if not math.isclose(value, own, rel_tol=1e-12):
                raise b.error(name, f"{value!r}, but the formulation's DP phase gives "
                                    f"{name} = {own!r} ('{form_path}.dp_phase')")
    else:
        counts = {"n_kernels": basis.size}
    for name, size in counts.items():
        if getattr(form, name) != size:
            raise ValueError(f"payload field '{form_path}.{name}': {getattr(form, name)}, but "
                             f"the basis has {size} such kernels ('{b.where}')")


def _per_dof(top: PayloadFields, name: str, n_dof: int) -> np.ndarray:
    v = top.vector(name)
    if v.size != n_dof:
        raise top.error(name, f"{v.size} entries but the weights have {n_dof} columns (one "
                              f"per degree of freedom)")
    return v


def _phase0(top: PayloadFields, form: DmpFormulation) -> np.ndarray:
    names = form.phase_law.names
    value = top.get("phase0")
    if isinstance(value, list) and len(value) != len(names):
        raise top.error("phase0", f"{len(value)} entries but the {form.kind} phase has "
                                  f"{len(names)} ({', '.join(names)})")
    phase0 = top.vector("phase0")
    if form.kind == "discrete" and not phase0[0] > 0:
        raise top.error("phase0", f"s0 = {phase0[0]!r}, but the discrete phase s starts > 0")
    return phase0


def _no_default(field: dataclasses.Field) -> bool:
    return field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING


def _load_payload(payload: dict, version: int) -> DmpPrimitive:
    return primitive_from_dict(payload)


def save_primitive(primitive: DmpPrimitive, path: str | os.PathLike) -> Path:
    """Save to a versioned JSON file (atomic: an existing file is replaced only on success;
    see ``mpdrake.common.files`` for permissions and symlinks)."""
    return write_versioned(path, KIND, VERSION, primitive_to_dict(primitive))


def load_primitive(path: str | os.PathLike, *, accept_edits: bool = False) -> DmpPrimitive:
    """Load a primitive saved by ``save_primitive``; clear errors for bad files.

    The payload is validated field by field. A file whose payload no longer matches its
    checksum (a hand edit) is refused unless ``accept_edits``: then it is validated, loaded
    and an ``EditedFileWarning`` issued (``mpdrake resign FILE`` makes the edit permanent).
    """
    return load_versioned(path, KIND, accept_edits=accept_edits, stacklevel=2)


register_kind(KIND, VERSION, _load_payload)
