"""canyon-cosim from Python (docs/python.md).

    import canyon_cosim as cc
    sim = cc.Simulation("scenarios/urban_canyon/default.ini", set={"run.duration_s": 1.0},
                        out="runs/py")
    for step in sim:                       # one closed-loop step each
        print(step.step, step.true_xy_m, step.estimates["wls_xy_m"])
    summary = sim.finish()                 # summary.json as a dict; the run directory is written

A receiver of your own is any object with ``step(inp) -> (estimates, request)`` (and optionally
``start(facts) -> request``, ``name``, ``num_paths``): ``cc.Simulation(..., receiver=MyRx())``
puts it in the loop; ``beside=["canyon"]`` runs ours on the same measurements beside it.
"""

import os as _os

_here = _os.path.dirname(_os.path.abspath(__file__))
# Installed: PREFIX/lib/pythonX.Y/dist-packages/canyon_cosim -> PREFIX/share/canyon-cosim holds
# the scenarios and models (the build tree falls back to its source tree).
_share = _os.path.normpath(_os.path.join(_here, "..", "..", "..", "..", "share", "canyon-cosim"))
if "CANYON_COSIM_SHARE" not in _os.environ and _os.path.isdir(_os.path.join(_share, "scenarios")):
    _os.environ["CANYON_COSIM_SHARE"] = _share
_os.environ.setdefault("SUMO_HOME", "/usr/share/sumo")

from . import _core  # noqa: E402
from ._core import ConfigError, ReceiverError, ReceiverInput, Measurements  # noqa: E402,F401
from .simulation import Simulation, Step, side_by_side, trace, config_text, resource_root  # noqa: E402,F401
from . import records  # noqa: E402,F401

__all__ = ["Simulation", "Step", "side_by_side", "trace", "config_text", "resource_root",
           "records", "ConfigError", "ReceiverError", "ReceiverInput", "Measurements"]
