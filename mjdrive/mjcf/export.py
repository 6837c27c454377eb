"""MJCF export: the compiled model as an XML file plain MuJoCo loads, every physical number at full precision,
with the parts' solids as visual meshes (STL files beside the XML). Written atomically."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco

from ..io.files import atomic_write_bytes, atomic_write_text
from ..mechanics.solids import PartShape, part_mesh

if TYPE_CHECKING:
    from .compiled import CompiledDriveTrain


def export_xml(cdt: CompiledDriveTrain, path: str | os.PathLike, *, visual: bool = True,
               timestep: float | None = None, integrator: str | None = None, step_note: str = "",
               dead_bands: dict[int, tuple[float, float]] | None = None) -> Path:
    """Write MJCF that plain MuJoCo loads (coefficients at carrier angle 0). Written atomically.

    ``visual``: each body gets its part as a mesh geom (no collision, no mass), the STL files in
    ``<name>_assets/`` beside the XML, so ``python -m mujoco.viewer --mjcf=...`` shows the gearbox.
    ``timestep``, ``integrator``: written into ``<option>`` with an XML comment (``step_note``: how they
    were chosen), and the rigid ties' ``solref``/``solimp`` as the model holds them (set for that step);
    without them MuJoCo's default 0.002 s step is left, which a stiff drive train does not survive.
    ``dead_bands``: tendon index -> (low, high) written as the tendon's two-valued ``springlength`` (backlash,
    bearing clearance: MuJoCo's spring then acts only beyond the band; the compiled model keeps [0, 0], the
    time loop writing the bands itself).
    """
    path = Path(path)
    root = ET.fromstring(cdt.spec.to_xml())
    m = cdt.model
    # MjSpec.to_xml drops explicit inertials (mujoco issue #2370) and prints 6 digits: write the
    # inertials and every number that carries physics back at full precision
    for body in root.iter("body"):
        name = body.get("name")
        mass, inertia, com = cdt.inertials[name]
        for old in body.findall("inertial"):
            body.remove(old)
        el = ET.Element("inertial", pos=_num(*com), mass=_num(mass),
                        fullinertia=_num(inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                         inertia[0, 1], inertia[0, 2], inertia[1, 2]))
        body.insert(0, el)
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        body.set("pos", _num(*m.body_pos[bid]))
        body.set("quat", _num(*m.body_quat[bid]))
    for joint in root.iter("joint"):
        if joint.get("name") is None:
            continue
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint.get("name"))
        if j < 0:
            continue
        joint.set("stiffness", _num(m.jnt_stiffness[j]))
        joint.set("damping", _num(m.dof_damping[m.jnt_dofadr[j]]))
    tendon_root = root.find("tendon")
    if tendon_root is not None:
        for t, fixed in enumerate(tendon_root.iter("fixed")):
            fixed.set("stiffness", _num(m.tendon_stiffness[t]))
            fixed.set("damping", _num(m.tendon_damping[t]))
            if dead_bands and t in dead_bands:
                fixed.set("springlength", _num(*dead_bands[t]))
            for k, jel in enumerate(fixed.iter("joint")):
                jel.set("coef", _num(m.wrap_prm[m.tendon_adr[t] + k]))
    eq_root = root.find("equality")
    if eq_root is not None:
        for e, el in enumerate(eq_root):
            el.set("polycoef", _num(*m.eq_data[e][:5]))
        if timestep is not None:
            for e, el in enumerate(eq_root):
                el.set("solref", _num(*m.eq_solref[e]))
                el.set("solimp", _num(*m.eq_solimp[e]))
    if timestep is not None:
        _set_step(root, timestep, integrator, step_note)
    if visual and cdt.parts:
        _add_visuals(cdt, root, path)
    ET.indent(root)
    atomic_write_text(path, ET.tostring(root, encoding="unicode") + "\n")
    return path


def _set_step(root: ET.Element, timestep: float, integrator: str | None, note: str) -> None:
    option = root.find("option")
    if option is None:
        option = ET.Element("option")
        root.insert(0, option)
    option.set("timestep", _num(timestep))
    if integrator is not None:
        option.set("integrator", {"euler": "Euler", "rk4": "RK4"}.get(integrator, integrator))
    text = (f" time step {timestep:.6g} s and integrator {integrator or 'default'} as mjdrive chooses them"
            f"{': ' + note if note else ''}; MuJoCo's default 0.002 s step is unstable for this drive train ")
    root.insert(list(root).index(option), ET.Comment(text.replace("--", "- -")))


def _add_visuals(cdt: CompiledDriveTrain, root: ET.Element, path: Path) -> None:
    assets_dir = path.parent / f"{path.stem}_assets"
    assets_dir.mkdir(parents=True, exist_ok=True)
    compiler = root.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(root, "compiler")
    compiler.set("inertiafromgeom", "false")  # the inertials above are the physics; meshes only look
    asset = root.find("asset")
    if asset is None:
        asset = ET.Element("asset")
        root.insert(list(root).index(compiler) + 1, asset)
    vis = root.find("visual")
    if vis is None:
        vis = ET.Element("visual")
        root.insert(list(root).index(asset) + 1, vis)
    ET.SubElement(vis, "headlight", ambient="0.35 0.35 0.35", diffuse="0.7 0.7 0.7", specular="0.1 0.1 0.1")
    done: dict[PartShape, str] = {}
    for body in root.iter("body"):
        name = body.get("name")
        shape = cdt.parts.get(name)
        if shape is None:
            continue
        if shape not in done:
            fname = f"{name}.stl"
            atomic_write_bytes(assets_dir / fname, part_mesh(shape).export(file_type="stl"))
            ET.SubElement(asset, "mesh", name=f"{name}_mesh", file=f"{assets_dir.name}/{fname}")
            done[shape] = f"{name}_mesh"
        rgba = "0.55 0.6 0.7 0.35" if shape.translucent else "0.75 0.72 0.6 1"
        geom = ET.Element("geom", type="mesh", mesh=done[shape], contype="0", conaffinity="0", group="1",
                          rgba=rgba, mass="0")
        body.insert(1, geom)


def _num(*values) -> str:
    return " ".join(repr(float(v)) for v in values)
