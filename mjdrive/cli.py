"""Command line: ``mjdrive modes``, ``mjdrive export``, ``mjdrive check``.

A user mistake (bad model file, bad option) prints ``error: ...`` and exits with status 2; it never
shows a traceback.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Optional

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from .build import BuildError, build
from .loader import ModelError, load_model
from .modes import normal_modes
from .outputs import write_csv, write_json

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Wind-turbine drive-train dynamics on MuJoCo.")
out = Console(soft_wrap=True)
err = Console(stderr=True, soft_wrap=True)  # messages are never broken mid-line

LEVELS = ("torsional", "planar", "rigid")


def _fail(message: str) -> None:
    err.print(f"[bold red]error:[/] {message}", highlight=False)
    raise typer.Exit(code=2)


def _load(path: Path, level: Optional[str]):
    if level is not None and level not in LEVELS:
        _fail(f"--level: '{level}' is not one of {', '.join(LEVELS)}")
    try:
        dt = load_model(path)
        return dt, build(dt, level=level)
    except (ModelError, BuildError) as exc:
        _fail(str(exc))


def _carrier_angles(values: list[str]) -> dict[str, float]:
    angles = {}
    for v in values:
        stage, sep, deg = v.partition("=")
        try:
            if not sep:
                raise ValueError
            angles[stage] = float(np.radians(float(deg)))
        except ValueError:
            _fail(f"--carrier-angle: expected STAGE=DEGREES, got '{v}'")
    return angles


@app.command()
def modes(
    model: Path = typer.Argument(..., help="drive-train model file (YAML)"),
    level: Optional[str] = typer.Option(None, help="override the modelling level: torsional, planar or rigid"),
    json_out: Optional[Path] = typer.Option(None, "--json", help="write the modes as JSON"),
    csv_out: Optional[Path] = typer.Option(None, "--csv", help="write the modes as CSV"),
    carrier_angle: list[str] = typer.Option([], help="operating point: STAGE=DEGREES (repeatable)"),
    limit: int = typer.Option(0, help="print only the first N modes (0: all)"),
    shapes: bool = typer.Option(False, "--shapes", help="include each mode's shape per component DOF in --json"),
):
    """Natural frequencies and mode families of a drive train."""
    dt, cdt = _load(model, level)
    angles = _carrier_angles(carrier_angle)
    t0 = time.perf_counter()
    try:
        res = normal_modes(cdt, carrier_angles=angles)
    except ValueError as exc:
        _fail(str(exc))
    wall = time.perf_counter() - t0
    table = Table(title=f"{res.model} — level {res.level}, {res.n_dof} DOF")
    for col in ("#", "frequency [Hz]", "mult.", "family", "dominant"):
        table.add_column(col, justify="right" if col != "family" and col != "dominant" else "left")
    shown = res.modes if limit <= 0 else res.modes[:limit]
    for m in shown:
        table.add_row(str(m.index), f"{m.frequency_hz:.2f}", str(m.multiplicity), m.family, m.dominant)
    out.print(table)
    for w in res.warnings:
        err.print(f"[yellow]warning:[/] {w}", highlight=False)
    out.print(f"modal analysis: {wall:.3f} s wall", highlight=False)
    try:
        if json_out is not None:
            data = res.to_dict(cdt if shapes else None)
            data["wall_time_s"] = wall
            write_json(json_out, data)
        if csv_out is not None:
            write_csv(csv_out, ["index", "frequency_hz", "multiplicity", "family", "dominant"],
                      [[m.index, repr(m.frequency_hz), m.multiplicity, m.family, m.dominant] for m in res.modes])
    except OSError as exc:
        _fail(f"cannot write output: {exc}")


@app.command()
def export(
    model: Path = typer.Argument(..., help="drive-train model file (YAML)"),
    output: Path = typer.Option(..., "-o", "--output", help="MJCF file to write"),
    level: Optional[str] = typer.Option(None, help="override the modelling level"),
):
    """Write the generated MJCF (plain MuJoCo loads it)."""
    _, cdt = _load(model, level)
    try:
        cdt.export_xml(output)
    except OSError as exc:
        _fail(f"cannot write {output}: {exc}")
    out.print(f"wrote {output} ({cdt.model.nbody - 1} bodies, {cdt.model.nv} DOF, {cdt.model.ntendon} tendons)",
              highlight=False)
    if cdt.has_rotating_coefficients():
        out.print("note: mesh coefficients are written at carrier angle 0; under large carrier rotation "
                  "mjdrive refreshes them every step (CompiledDriveTrain.refresh)", highlight=False)


@app.command()
def check(model: Path = typer.Argument(..., help="drive-train model file (YAML)")):
    """Validate a model file and print its warnings."""
    dt, cdt = _load(model, None)
    for w in cdt.warnings:
        err.print(f"[yellow]warning:[/] {w}", highlight=False)
    out.print(f"{model}: ok — {len(cdt.components)} bodies, {cdt.model.nv} DOF, {cdt.model.ntendon} tendons, "
              f"{len(cdt.ties)} rigid ties", highlight=False)


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
