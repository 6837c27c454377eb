"""Command line: ``mjdrive modes``, ``frf``, ``campbell``, ``stiffness``, ``sweep``, ``export``, ``check``,
``channels`` (on a model alone: ``analysis_cmds``), ``view``, ``simulate``, ``study`` (in time: ``run_cmds``)
``loads`` (loads and life of runs), ``waterfall`` (order plot of a run-up) and ``batch`` (many runs: ``batch_cmds``).

A user mistake (bad model file, bad option) prints ``error: ...`` and exits with status 2; it never
shows a traceback (``common``).
"""

from __future__ import annotations

from .analysis_cmds import campbell, channels, check, export, frf, modes, schema, stiffness, sweep
from .batch_cmds import batch
from .common import app
from .run_cmds import loads, simulate, study, view, waterfall

# registered here, in this order: ``mjdrive --help`` lists the commands so
for _command in (modes, export, frf, campbell, stiffness, sweep, view, simulate, study, batch, loads, waterfall, check, channels, schema):
    app.command()(_command)

__all__ = ["app", "batch", "campbell", "channels", "check", "export", "frf", "loads", "modes", "schema", "simulate", "stiffness", "study", "sweep", "view", "waterfall"]
