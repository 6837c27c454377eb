"""What every section of the study reads: the options, the model and its compiled drive train, the parts
the seed's study looks at, the rated torques; the summary the sections fill; the markdown table."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..analysis.steady import rigid_rotation
from ..description.model import DriveTrain
from ..mjcf.builder import CompiledDriveTrain


@dataclass(frozen=True)
class StudyOptions:
    """The study's options. The rating (``rated_power_W``, ``rated_rotor_rpm``, ``speed_range_rpm``) None:
    taken from the model (``resolve_rating``). ``aeroelastic``: OpenFAST output files (.out / .outb) whose
    loads drive the drive train in section 7 (`mjdrive.report.study_loads`), each over ``aeroelastic_window``
    (file time [s]; None: the whole file), integrated accurately to ``aeroelastic_bandwidth_hz``."""

    quick: bool = False
    rated_power_W: float | None = None
    rated_rotor_rpm: float | None = None
    speed_range_rpm: tuple[float, float] | None = None
    fault_ratio: float = 2.5  # grid-fault peak / rated generator torque
    fmax_hz: float = 1500.0
    one_dof_model: Path | None = None  # default: models/nrel_5mw_elastodyn_1dof.yaml when present
    one_dof_stiffness: float = 8.67637e8  # N m/rad, ElastoDyn DTTorSpr (low-speed side)
    aeroelastic: tuple[Path, ...] = ()
    aeroelastic_window: tuple[float, float] | None = None
    aeroelastic_bandwidth_hz: float = 200.0


@dataclass
class Study:
    """One study run: its inputs, the quantities derived once, and ``summary`` (summary.json), which the
    sections fill in the order they run."""

    model_path: Path
    out: Path  # the (temporary) report folder
    dt: DriveTrain
    cdt: CompiledDriveTrain
    who: dict[str, str | None]  # see members()
    ratio: float  # generator speed / rotor speed
    rated_gen: float  # rated generator torque [N m]
    options: StudyOptions
    summary: dict
    progress: Callable[[str], object]
    aeroelastic: tuple = ()  # `mjdrive.report.study_loads.AeroelasticInput`s, built and checked in the setup


def members(cdt: CompiledDriveTrain, dt: DriveTrain) -> dict[str, str | None]:
    """The parts the seed's study looks at: pinion, intermediate and low-speed suns, the coupling at the output."""
    planetary = [s for s in cdt.stages.values() if s.kind == "planetary"]
    parallel = [s for s in cdt.stages.values() if s.kind == "parallel"]
    out = {"ls_sun": planetary[0].members["sun"] if planetary else None,
           "ims_sun": planetary[-1].members["sun"] if len(planetary) > 1 else None,
           "pinion": None, "hs_mesh": None, "ims_mesh": None, "output_coupling": None}
    if parallel:
        s = parallel[-1]
        # the pinion is the faster member of the last parallel stage
        z = s.teeth
        out["pinion"] = s.members["wheel"] if (z.get("wheel") or 0) < (z.get("pinion") or 0) else s.members["pinion"]
        out["hs_mesh"] = s.name
    if out["ims_sun"]:
        out["ims_mesh"] = f"{planetary[-1].name}_sun_planet1"
    gen = cdt.drive[1] if cdt.drive else None
    for c in dt.couplings:
        if gen in c.between and c.kind != "rigid":
            out["output_coupling"] = c.name
    return out


def kinematic_ratio(cdt: CompiledDriveTrain) -> float:
    """|generator spin / rotor spin| in the rigid rotation of the drive train."""
    a, b = cdt.drive
    mode = rigid_rotation(cdt, a)
    return float(abs(mode[cdt.components[b].dofs["spin"]] / mode[cdt.components[a].dofs["spin"]]))


def md_table(header: list[str], rows: list[list]) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


NREL_5MW = {"rated_power_W": 5.0e6, "rated_rotor_rpm": 12.1, "speed_range_rpm": (6.9, 12.1)}  # Jonkman 2009, table 1-1
NREL_5MW_MODELS = ("nrel_5mw",)  # model names starting so are the NREL 5 MW reference turbine's


def resolve_rating(o: StudyOptions, dt: DriveTrain) -> StudyOptions:
    """``o`` with the rating filled in: what the options give, else the model's ``rating`` section
    (``rated_power_W``, ``rated_rotor_rpm``, ``speed_range_rpm``; when the schema has one), else the
    NREL 5 MW figures for an NREL 5 MW model. Any other model without a rating is a ValueError naming
    the options: the NREL figures on, say, a 1-kW gear pair give loads off by orders of magnitude.
    The operating range defaults to 57 % (6.9 / 12.1) to 100 % of the rated rotor speed."""
    rating = getattr(dt, "rating", None)
    src = {k: getattr(rating, k, None) for k in NREL_5MW} if rating is not None else {}
    if not src and dt.name.lower().startswith(NREL_5MW_MODELS):
        src = dict(NREL_5MW)
    power = o.rated_power_W if o.rated_power_W is not None else src.get("rated_power_W")
    rpm = o.rated_rotor_rpm if o.rated_rotor_rpm is not None else src.get("rated_rotor_rpm")
    missing = [f for f, v in (("--rated-power (rated power, W)", power), ("--rated-rpm (rated rotor speed, rpm)", rpm))
               if v is None]
    if missing:
        raise ValueError(f"model '{dt.name}' states no rating: give {' and '.join(missing)} (the NREL 5 MW "
                         "figures apply only to the NREL 5 MW model)")
    for name, v in (("--rated-power", power), ("--rated-rpm", rpm)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be a positive finite number, got {v}")
    span = o.speed_range_rpm or src.get("speed_range_rpm") or (round(rpm * 6.9 / 12.1, 6), rpm)
    return replace(o, rated_power_W=float(power), rated_rotor_rpm=float(rpm), speed_range_rpm=tuple(span))


def rated_generator_torque(o: StudyOptions, ratio: float) -> tuple[float, float]:
    """(rated rotor torque, rated generator torque) [N m] from the rated power and rotor speed."""
    if o.rated_power_W is None or o.rated_rotor_rpm is None:
        raise ValueError("the study's rating is not resolved: call resolve_rating(options, model) first")
    rated_rotor = o.rated_power_W / (o.rated_rotor_rpm * 2 * np.pi / 60)
    return rated_rotor, float(rated_rotor / ratio)
