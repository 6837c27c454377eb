"""The signals of the loads report, taken from the compiled model's element records (``ElementInfo.geometry``)
and the model description (life data): each gear mesh's and coupling's
torque with the speed that turns it, each bearing's loads with the relative speed of its rings, and the
Wöhler family of every recorded load channel.

- Gear mesh ``m``: torque on gear A of the pair (pinion, sun or ring, as the stage names it)
  T = F r_bA cos(beta_b) from ``mesh/m/force_N`` (F along the line of action in the normal plane; its
  transverse part F cos(beta_b) acts at the base radius), turning at gear A's speed relative to the carrier
  (planetary meshes) or its own speed (parallel pairs). T >= 0 compresses the flank the stage models
  (its ``flank``): "drive" below; T < 0 the other ("coast").
- Coupling ``c``: ``coupling/c/torque_Nm`` at the speed of its first member; the generator's torque
  ``generator/g/torque_Nm`` at the generator's speed. Beam-shaft section torques are not recorded.
- Bearing ``b`` with life data: Fr = hypot(Fx, Fy), Fa = |Fz| (bearing frame), each divided by the
  life data's ``count``; speed: the supported body's spin relative to the other ring's body (``to``),
  or its own spin (to ground; a planet's spin DOF is already relative to its carrier).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..description.model import BearingLifeData, DriveTrain, RollingBearingData
from ..mjcf.compiled import CompiledDriveTrain
from ..mjcf.elements import ElementKind
from .loads_inputs import RunData, speed_channel

#: DEL families per channel family (names of `mjdrive.loads.WOHLER_EXPONENTS`)
MESH_FAMILIES = ("gear_contact", "gear_bending")
SHAFT_FAMILY = "shaft"
BEARING_FAMILY = {"ball": "bearing_ball", "roller": "bearing_roller"}
AXIAL_NOTE_SHARE = 0.01  # a radial-only bearing's axial load is noted above this share of its radial load
LOAD_QUANTITIES = ("Fx_N", "Fy_N", "Fz_N", "Mx_Nm", "My_Nm", "Mz_Nm", "torque_Nm", "force_N")


class MissingChannel(KeyError):
    """A channel an item needs is not in a run."""


@dataclass(frozen=True)
class TorqueItem:
    """A torque to count (LDD / LRD, T_eq): ``channel`` x ``scale`` = torque (N m) on ``gear``, turning at
    the speed of body ``speed_body`` minus that of ``minus_body`` (None: absolute)."""

    name: str
    kind: str  # "mesh", "coupling", "generator"
    channel: str
    scale: float
    gear: str
    speed_body: str
    minus_body: str | None = None

    def signals(self, run: RunData) -> tuple[np.ndarray, np.ndarray]:
        """(torque (n,) N m, speed (n,) rad/s) in one run."""
        tq = _channel(run, self.channel) * self.scale
        return tq, _relative_speed(run, self.speed_body, self.minus_body)


@dataclass(frozen=True)
class BearingItem:
    """A bearing with life data: its load channels and the bodies of its two rings."""

    name: str
    life: BearingLifeData
    body: str
    other_body: str | None
    rolling: RollingBearingData | None = None  # its internal geometry: the reference life L10r too
    axial_spring: float = 0.0  # N/m of a linear axial spring beside its rolling elements (a rolling planet bearing's)

    def load_vectors(self, run: RunData) -> np.ndarray:
        """(n, 5) [Fx, Fy, Fz, Mx, My] per bearing of ``count`` (a direction without stiffness: 0)."""
        zero = np.zeros_like(run.time)
        cols = [run.channels.get(self.channel(q), zero) for q in ("Fx_N", "Fy_N", "Fz_N", "Mx_Nm", "My_Nm")]
        return np.column_stack(cols) / self.life.count

    def element_load_vectors(self, run: RunData) -> np.ndarray:
        """``load_vectors`` less the axial spring beside the rolling elements (its k dz): what the elements carry
        (a cylindrical roller bearing's law carries no axial load; the recorded Fz is the spring's)."""
        F = self.load_vectors(run)
        if self.axial_spring:
            dz = run.channels.get(self.channel("dz_m"))
            if dz is None:
                raise MissingChannel(f"{self.channel('dz_m')}: the axial spring's deflection is not recorded")
            F[:, 2] -= self.axial_spring * dz / self.life.count
        return F

    def channel(self, quantity: str) -> str:
        return f"bearing/{self.name}/{quantity}"

    def signals(self, run: RunData) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, list[str]]:
        """(Fr (n,) N, speed (n,) rad/s, Fa (n,) N or None, notes) per bearing of ``count`` in one run."""
        notes = []
        comps = [run.channels.get(self.channel(q)) for q in ("Fx_N", "Fy_N")]
        if all(c is None for c in comps):
            raise MissingChannel(f"{self.channel('Fx_N')} and {self.channel('Fy_N')}: no radial load recorded")
        zero = np.zeros_like(run.time)
        fx, fy = (zero if c is None else c for c in comps)
        fr = np.hypot(fx, fy) / self.life.count
        fz = run.channels.get(self.channel("Fz_N"))
        fa = None if fz is None else np.abs(fz) / self.life.count
        if fz is None:
            notes.append(f"{self.name}: no axial channel (no axial stiffness): Fa = 0")
        if self.life.e is None and fa is not None:
            if fa.max() > AXIAL_NOTE_SHARE * max(float(fr.max()), 0.0):
                notes.append(f"{self.name}: radial-only rating (no e, X, Y): its axial load (up to {fa.max():.4g} N, "
                             f"{fa.max() / fr.max():.2g} x the radial) is not in P")
            fa = None
        return fr, _relative_speed(run, self.body, self.other_body), fa, notes


def _channel(run: RunData, name: str) -> np.ndarray:
    try:
        return run.channels[name]
    except KeyError:
        raise MissingChannel(f"{name}: not recorded in run {run.ref.name}") from None


def _relative_speed(run: RunData, body: str, minus: str | None) -> np.ndarray:
    w = _channel(run, speed_channel(body))
    if minus is not None:
        w = w - _channel(run, speed_channel(minus))
    return w


def torque_items(dt: DriveTrain, cdt: CompiledDriveTrain) -> list[TorqueItem]:
    """Every gear mesh, coupling and generator torque of a description, in model order (the meshes' and
    couplings' records in the compiled model ``cdt``)."""
    host = _host(cdt)
    out = []
    for name, e in cdt.elements.items():
        if e.kind == ElementKind.MESH:
            g = e.geometry
            out.append(TorqueItem(name, "mesh", f"mesh/{name}/force_N", g.pair.base_radius_a * np.cos(g.pair.beta_b),
                                  g.a, host(g.a), host(g.carrier) if g.carrier is not None else None))
    for c in dt.couplings:
        out.append(TorqueItem(c.name, "coupling", f"coupling/{c.name}/torque_Nm", 1.0, c.between[0],
                              host(cdt.elements[c.name].components[0])))
    if dt.drive is not None:
        g = dt.drive.output
        out.append(TorqueItem(g, "generator", f"generator/{g}/torque_Nm", 1.0, g, host(g)))
    return out


def bearing_items(dt: DriveTrain, cdt: CompiledDriveTrain) -> tuple[list[BearingItem], list[str]]:
    """(bearings with life data, names of the bearings without, as "name: reason"): the bearings' records in
    the compiled model ``cdt``, then the planets' bearings'."""
    host = _host(cdt)
    described = {b.name: b for b in dt.bearings}
    planetary = {s.name: s for s in dt.planetary_stages}
    items, skipped = [], []
    for kind in (ElementKind.BEARING, ElementKind.PLANET_BEARING):
        for name, e in cdt.elements.items():
            if e.kind != kind:
                continue
            g = e.geometry
            rolling, axial = None, 0.0
            if kind == ElementKind.BEARING:
                life, rolling = described[name].life, described[name].rolling
            else:
                pb = planetary[cdt.components[g.host].stage].planets.bearing
                life, rolling, axial = pb.life, pb.rolling, (float(pb.axial) if pb.rolling is not None else 0.0)
            if life is None:
                skipped.append(f"{name}: no life data in the model file")
                continue
            items.append(BearingItem(name, life, host(g.host), host(g.other) if g.other is not None else None, rolling,
                                     axial))
    return items, skipped


def _host(cdt: CompiledDriveTrain):
    """body -> the body whose spin channel turns with it (``ComponentInfo.host``)."""
    return lambda name: cdt.components[name].host


def del_families(channel: str, life_types: dict[str, str]) -> tuple[str, ...]:
    """The Wöhler families a load channel's DEL is computed for (none for motions and speeds).
    ``life_types``: bearing name -> "ball" / "roller" (bearings without life data count as roller)."""
    parts = channel.split("/")
    if len(parts) != 3 or parts[2] not in LOAD_QUANTITIES + ("Fr_N",):
        return ()
    family, name, _ = parts
    if family == "mesh":
        return MESH_FAMILIES
    if family == "bearing":
        return (BEARING_FAMILY[life_types.get(name, "roller")],)
    if family in ("coupling", "held", "generator"):
        return (SHAFT_FAMILY,)
    return ()
