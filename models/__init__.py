"""Robot models shipped with mpdrake, and helpers to load them into Drake.

The folder holding this file is a ROS-style package named ``mpdrake`` (see
``package.xml``), so models are addressed as ``package://mpdrake/<name>/<name>.sdf``
once :func:`add_mpdrake_package` has registered the folder with a parser's
package map.  Model sources and assumptions are documented in ``README.md``.

Example::

    from pydrake.multibody.plant import MultibodyPlant
    from mpdrake.models import add_lwr4, lwr4_home_position

    plant = MultibodyPlant(time_step=1e-3)
    arm = add_lwr4(plant)
    plant.Finalize()
    plant.SetDefaultPositions(arm, lwr4_home_position())
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.tree import ModelInstanceIndex

__all__ = [
    "MODELS_DIR",
    "PACKAGE_NAME",
    "LWR4_URL",
    "LWR4_MODEL_NAME",
    "model_path",
    "model_url",
    "add_mpdrake_package",
    "add_lwr4",
    "lwr4_home_position",
]

#: The folder that holds ``package.xml`` and one sub-folder per model.
MODELS_DIR: Path = Path(__file__).resolve().parent

#: Package name declared in ``package.xml``.
PACKAGE_NAME = "mpdrake"

#: URL of the 7-DOF KUKA LWR-4 arm; resolvable after :func:`add_mpdrake_package`.
LWR4_URL = "package://mpdrake/lwr4/lwr4.sdf"

#: Name of the model (and of its model instance) inside ``lwr4.sdf``.
LWR4_MODEL_NAME = "lwr4"


def model_path(name: str) -> Path:
    """Return the file of model ``name`` (``<name>/<name>.sdf`` or ``.urdf``).

    Raises:
        FileNotFoundError: no such model file exists; the message names the
            model, the paths tried and the models that do exist.
    """
    candidates = [MODELS_DIR / name / f"{name}{ext}" for ext in (".sdf", ".urdf")]
    for path in candidates:
        if path.is_file():
            return path
    available = sorted(
        p.name for p in MODELS_DIR.iterdir()
        if p.is_dir() and any((p / f"{p.name}{e}").is_file() for e in (".sdf", ".urdf"))
    )
    raise FileNotFoundError(
        f"mpdrake has no model named {name!r}: none of "
        f"{[str(c) for c in candidates]} exists; available models: {available}"
    )


def model_url(name: str) -> str:
    """Return the ``package://mpdrake/...`` URL of model ``name``.

    Raises:
        FileNotFoundError: as :func:`model_path`.
    """
    return f"package://{PACKAGE_NAME}/{model_path(name).relative_to(MODELS_DIR).as_posix()}"


def add_mpdrake_package(package_map_or_parser: PackageMap | Parser) -> PackageMap:
    """Register the ``mpdrake`` package (this folder) and return the package map.

    Accepts a ``Parser`` (its ``package_map()`` is used) or a ``PackageMap``.
    Calling it again on the same map is a no-op.

    Raises:
        TypeError: the argument is neither a ``Parser`` nor a ``PackageMap``.
        ValueError: the map already binds ``mpdrake`` to a different folder.
    """
    if isinstance(package_map_or_parser, Parser):
        package_map = package_map_or_parser.package_map()
    elif isinstance(package_map_or_parser, PackageMap):
        package_map = package_map_or_parser
    else:
        raise TypeError(
            "add_mpdrake_package() expects a pydrake Parser or PackageMap, got "
            f"{type(package_map_or_parser).__name__}"
        )
    if package_map.Contains(PACKAGE_NAME):
        existing = Path(package_map.GetPath(PACKAGE_NAME)).resolve()
        if existing != MODELS_DIR:
            raise ValueError(
                f"package {PACKAGE_NAME!r} is already registered at {existing}, "
                f"not at {MODELS_DIR}"
            )
        return package_map
    package_map.AddPackageXml(str(MODELS_DIR / "package.xml"))
    return package_map


def add_lwr4(
    plant,
    *,
    parser: Parser | None = None,
    weld_base: bool = True,
    model_name: str | None = None,
) -> ModelInstanceIndex:
    """Add a KUKA LWR-4 arm to ``plant`` (not yet finalized).

    Args:
        plant: the ``MultibodyPlant`` to add the arm to.  If it is registered
            with a ``SceneGraph`` (e.g. via ``AddMultibodyPlantSceneGraph``),
            visual and collision geometry are registered too.
        parser: an existing ``Parser`` for ``plant`` (e.g. one bound to a
            ``DiagramBuilder``); a new one is made when ``None``.  The
            ``mpdrake`` package is added to its package map.
        weld_base: weld ``lwr4_link0`` to the world at the origin.  When
            ``False``, the caller must weld or otherwise attach the base.
        model_name: name of the new model instance (default ``"lwr4"``).
            Give distinct names to add several arms to one plant; frame and
            body names (``lwr4_link0`` ...) are then looked up per instance.

    Returns:
        The model instance of the arm.

    Raises:
        ValueError: ``parser`` belongs to another plant, or a model instance
            named ``model_name`` already exists.
        FileNotFoundError: the model file is missing.
    """
    name = LWR4_MODEL_NAME if model_name is None else model_name
    if not name:
        raise ValueError("add_lwr4(): model_name must be a non-empty string")
    if plant.HasModelInstanceNamed(name):
        raise ValueError(
            f"add_lwr4(): the plant already has a model instance named {name!r}; "
            "pass a different model_name"
        )
    if parser is None:
        parser = Parser(plant)
    elif parser.plant() is not plant:
        raise ValueError("add_lwr4(): parser is bound to a different MultibodyPlant")
    add_mpdrake_package(parser)
    url = model_url(LWR4_MODEL_NAME)

    # The file always declares model "lwr4"; auto-renaming avoids a clash with
    # an earlier arm while parsing, then the instance gets its final name.
    auto_renaming = parser.GetAutoRenaming()
    parser.SetAutoRenaming(True)
    try:
        (instance,) = parser.AddModels(url=url)
    finally:
        parser.SetAutoRenaming(auto_renaming)
    if plant.GetModelInstanceName(instance) != name:
        plant.RenameModelInstance(instance, name)

    if weld_base:
        plant.WeldFrames(
            plant.world_frame(), plant.GetFrameByName("lwr4_link0", instance)
        )
    return instance


def lwr4_home_position() -> np.ndarray:
    """A non-singular home configuration [rad], well inside the joint limits.

    Elbow bent (q4 = -1.2), shoulder (q2) and wrist (q6) pitched, so the
    Jacobian has full rank and gravity loads joints 2, 4 and 6.
    """
    return np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0])
