"""Replays: a simulation recorded in Meshcat and saved as one self-contained HTML file
(``Meshcat.StaticHtml``) that opens in a browser without a server or internet.

``record_replay`` runs a diagram drawn by a ``MeshcatVisualizer`` with Meshcat's recording on
(``StartRecording`` / ``StopRecording`` / ``PublishRecording``) and writes the page the way
mpdrake saves every file: atomically (``mpdrake.common.atomic_file``), so a failed run or
write leaves what was at the path. ``offline_meshcat`` makes a Meshcat for that purpose.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context, Diagram, DiagramBuilder

from mpdrake.common.atomic_file import quoted, replace_atomically, write_target


def offline_meshcat() -> Meshcat:
    """A Meshcat on localhost that only records a replay: Drake's "Meshcat listening for
    connections at http://..." line is silenced, since that server is gone when the program
    ends (the HTML file is what remains)."""
    params = MeshcatParams()
    params.host = "localhost"
    logger = logging.getLogger("drake")  # pydrake routes Drake's log through this logger
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        return Meshcat(params)
    finally:
        logger.setLevel(level)


def record_replay(path: str | os.PathLike, system: Simulator | Diagram | DiagramBuilder, *,
                  duration: float, meshcat: Meshcat | None = None, scene_graph=None,
                  prepare: Callable[[Context], None] | None = None,
                  frames_per_second: float = 64.0) -> Path:
    """Simulate ``system`` for ``duration`` seconds while Meshcat records, and save the replay
    as one HTML file at ``path`` (atomically; missing folders are made). Returns the path.

    ``system`` is one of
      - a ``Simulator`` of a diagram with a ``MeshcatVisualizer`` drawing on ``meshcat``: run
        from its context's current time (set its context up before; its logs stay readable
        afterwards). It is initialized (``Simulator.Initialize``) with the recording on, so
        that the first frame is in the replay;
      - a ``Diagram`` with such a visualizer: a new ``Simulator`` runs it from t = 0;
      - a ``DiagramBuilder`` with a ``SceneGraph`` (``scene_graph``): a ``MeshcatVisualizer``
        on ``meshcat`` (default a new ``offline_meshcat()``) is added and the diagram built.
    ``prepare(context)``, for the last two, sets the root context up before the run (initial
    positions, fixed inputs). ``meshcat`` is required with a Simulator or a Diagram: it is the
    one their visualizer draws on, whose recording is saved.

    The recording stops even if the simulation raises, and nothing is written then. The live
    Meshcat is not updated while recording (``set_visualizations_while_recording=False``): a
    run is faster, and the file is the product.
    """
    given = os.fspath(path)
    if not given:
        raise ValueError("record_replay: the path is empty")
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ValueError(f"record_replay: duration must be a finite number of seconds > 0, "
                         f"got {duration!r}")
    if not (math.isfinite(frames_per_second) and frames_per_second > 0):
        raise ValueError(f"record_replay: frames_per_second must be > 0, got "
                         f"{frames_per_second!r}")
    target, mode = write_target(given, "the replay")  # refuse a bad path before the run
    simulator, meshcat = _simulator(system, meshcat, scene_graph, prepare)
    # Recording starts before the first publish, so the replay has the frame at the start.
    meshcat.StartRecording(frames_per_second=frames_per_second,
                           set_visualizations_while_recording=False)
    try:
        simulator.Initialize()
        simulator.AdvanceTo(simulator.get_context().get_time() + duration)
    finally:
        meshcat.StopRecording()
    meshcat.PublishRecording()
    html = meshcat.StaticHtml()
    replace_atomically(target, html.encode(), mode, f"cannot save the replay to {quoted(given)}")
    return Path(given)


def _simulator(system, meshcat, scene_graph, prepare) -> tuple[Simulator, Meshcat]:
    if isinstance(system, DiagramBuilder):
        if scene_graph is None:
            raise ValueError("record_replay(builder, ...) needs the builder's scene_graph, to "
                             "which it adds the MeshcatVisualizer")
        meshcat = offline_meshcat() if meshcat is None else meshcat
        MeshcatVisualizer.AddToBuilder(system, scene_graph, meshcat)
        system = system.Build()
    elif scene_graph is not None:
        raise ValueError("record_replay: scene_graph is only for a DiagramBuilder (a built "
                         "diagram already has its visualizer)")
    if meshcat is None:
        raise ValueError("record_replay: pass the Meshcat that the diagram's MeshcatVisualizer "
                         "draws on (its recording is what is saved)")
    if isinstance(system, Simulator):
        if prepare is not None:
            raise ValueError("record_replay: prepare is for a Diagram or a DiagramBuilder; set "
                             "a Simulator's context up before passing it")
        diagram, simulator = system.get_system(), system
    elif isinstance(system, Diagram):
        diagram = system
        simulator = Simulator(diagram)
        if prepare is not None:
            prepare(simulator.get_mutable_context())
    else:
        raise TypeError(f"record_replay takes a Simulator, a Diagram or a DiagramBuilder, got "
                        f"{type(system).__name__}")
    if not any(isinstance(s, MeshcatVisualizer) for s in _leaves(diagram)):
        raise ValueError("record_replay: the diagram has no MeshcatVisualizer, so the replay "
                         "would be empty; add one (MeshcatVisualizer.AddToBuilder) or pass the "
                         "DiagramBuilder and its scene_graph")
    return simulator, meshcat


def _leaves(system):
    """Every leaf system of a diagram, nested diagrams included."""
    if isinstance(system, Diagram):
        for sub in system.GetSystems():
            yield from _leaves(sub)
    else:
        yield system


__all__ = ["record_replay", "offline_meshcat"]
