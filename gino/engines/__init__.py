"""Integration engines.  Each module defines

``run(inputs, initial, processing, progress=None, should_stop=None) -> gino.result.Result``

where ``inputs`` is a :class:`gino.pipeline.RunInputs`, ``initial`` the
:class:`gino.types.InitialState` from alignment and ``processing`` the validated
``[processing]`` table of the run file (engine-specific keys included).
"""

from __future__ import annotations

import importlib

from ..errors import RunFileError

ENGINES = {
    "eskf": "gino.engines.eskf",
    "seed-kalman": "gino.engines.seed_kalman",
    "seed-batch": "gino.engines.seed_batch",
    "free-inertial": "gino.engines.free_inertial",
}


def get_engine(name: str):
    """The ``run`` function of engine ``name``."""
    if name not in ENGINES:
        raise RunFileError(f"processing.engine: unknown engine {name!r}; "
                           f"choose one of {', '.join(ENGINES)}")
    return importlib.import_module(ENGINES[name]).run
