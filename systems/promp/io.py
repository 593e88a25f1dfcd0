"""The primitive library as a file (``mpdrake.common.files`` format, kind
"promp_library", version 1): every ProMP's mean, covariance, basis and duration, exactly."""

from __future__ import annotations

import os
from pathlib import Path

from mpdrake.common.files import (PayloadFields, load_versioned, register_kind,
                                          write_versioned)

from .library import Primitive, PrimitiveLibrary
from .promp import ProMP

LIBRARY_KIND, LIBRARY_VERSION = "promp_library", 1


def promp_to_dict(p: ProMP) -> dict:
    return {"n_dims": p.n_dims, "n_basis": p.n_basis, "duration": p.duration,
            "noise": p.noise, "overlap": p.overlap, "mean": p.mean.tolist(),
            "cov": p.cov.tolist()}


def promp_from_dict(data: dict, where: str = "") -> ProMP:
    f = PayloadFields(data, where)
    f.expect(["n_dims", "n_basis", "duration", "noise", "overlap", "mean", "cov"])
    n_dims, n_basis = f.integer("n_dims", minimum=1), f.integer("n_basis", minimum=2)
    mean, cov = f.vector("mean"), f.matrix("cov")
    if mean.shape != (n_dims * n_basis,) or cov.shape != (n_dims * n_basis,) * 2:
        raise f.error("mean", f"mean {mean.shape} / cov {cov.shape} do not fit {n_dims} "
                              f"dims x {n_basis} basis functions")
    try:
        return ProMP(mean, cov, n_dims, n_basis, f.number("duration", positive=True),
                     f.number("noise", positive=True), f.number("overlap", positive=True))
    except ValueError as err:
        raise ValueError(f"payload field '{where}': {err}") from None


def library_to_dict(library: PrimitiveLibrary) -> dict:
    return {"info": library.info,
            "primitives": [{"direction": p.direction, "line": p.line,
                            "task": promp_to_dict(p.task),
                            "actuation": promp_to_dict(p.actuation)}
                           for p in library.primitives]}


def library_from_dict(data: dict) -> PrimitiveLibrary:
    top = PayloadFields(data)
    top.expect(["info", "primitives"])
    items = top.get("primitives")
    if not isinstance(items, list):
        raise top.error("primitives", "must be a list")
    prims = []
    for i, item in enumerate(items):
        f = PayloadFields(item, f"primitives[{i}]")
        f.expect(["direction", "line", "task", "actuation"])
        try:
            prims.append(Primitive(f.text("direction"), f.integer("line", minimum=0),
                                   promp_from_dict(f.get("task"), f.path("task")),
                                   promp_from_dict(f.get("actuation"), f.path("actuation"))))
        except ValueError as err:
            raise ValueError(f"payload field 'primitives[{i}]': {err}") from None
    return PrimitiveLibrary(tuple(prims), dict(top.object("info").data))


def save_library(library: PrimitiveLibrary, path: str | os.PathLike) -> Path:
    """Versioned JSON of the whole grid (round-trips exactly)."""
    return write_versioned(path, LIBRARY_KIND, LIBRARY_VERSION, library_to_dict(library))


def load_library(path: str | os.PathLike, *, accept_edits: bool = False) -> PrimitiveLibrary:
    return load_versioned(path, LIBRARY_KIND, accept_edits=accept_edits, stacklevel=2)


register_kind(LIBRARY_KIND, LIBRARY_VERSION, lambda payload, version: library_from_dict(payload))

__all__ = ["save_library", "load_library", "library_to_dict", "library_from_dict",
           "promp_to_dict", "promp_from_dict"]
