"""The time-stepping schemes, one module each behind one protocol (``base.Scheme``), and their registry.

``REGISTRY`` maps a scheme's name (what a case's ``integrator`` names, what run.json records) to its factory
``rho_inf -> Scheme`` (only the core uses the spectral radius). A new scheme is one module here and one
``register`` call; the case schema takes its names from the registry (``description.case.SCHEMES`` is filled
here: the description layer never imports the schemes).
"""

from __future__ import annotations

from typing import Callable

from ...description import case as _case
from . import alpha, linear, linear_local, mujoco_integrators
from .base import (
    PASSED,
    RETRIED,
    Band,
    Candidate,
    Failure,
    ProbeResult,
    RunContext,
    RunError,
    SampleStepper,
    Scheme,
    SteppedScheme,
    Stepper,
    bound_ratio,
)

REGISTRY: dict[str, Callable[[float], Scheme]] = {}


def register(name: str, factory: Callable[[float], Scheme], summary: str) -> None:
    """Make the scheme ``factory(rho_inf)`` available under ``name`` to cases, the CLI and the step choice (``summary``:
    what it is, in a few words)."""
    REGISTRY[name] = factory
    _case.SCHEMES[name] = summary


def unregister(name: str) -> None:
    REGISTRY.pop(name, None)
    _case.SCHEMES.pop(name, None)


def get(name: str, rho_inf: float = 1.0) -> Scheme:
    """The scheme registered under ``name`` (``rho_inf``: the core's spectral radius)."""
    if name not in REGISTRY:
        raise ValueError(f"integrator: '{name}' is not one of {', '.join(REGISTRY)}")
    return REGISTRY[name](rho_inf)


def default_names(rho_inf: float = 1.0) -> tuple[str, ...]:
    """The schemes the step choice tries when none is asked for (cheapest first after probing: any order)."""
    return ("linear", "midpoint" if rho_inf == 1.0 else "generalized-alpha", "implicitfast", "euler", "rk4")


def reference() -> Scheme:
    """The response probe's reference: MuJoCo's RK4 (at a fraction of the step proved, ``stepping.Prover``)."""
    return get("rk4")


def gear_scheme() -> str | None:
    """The registered scheme whose probes and stepper carry the gear excitation (None: none)."""
    return next((n for n, f in REGISTRY.items() if f(1.0).excited_gears), None)


def mujoco_names() -> tuple[str, ...]:
    """The schemes plain MuJoCo runs (an exported MJCF file names one of them)."""
    return tuple(n for n, f in REGISTRY.items() if isinstance(f(1.0), mujoco_integrators.MujocoScheme))


register("linear", lambda rho: linear.LinearScheme(), "the exact map of the linearised equations")
register("linear-followed", lambda rho: linear.FollowedScheme(),
         "the linearised equations, the carrier angles followed: the trapezoidal rule")
register("linear-gauss", lambda rho: linear.GaussScheme(),
         "the linearised equations, the carrier angles followed: the 2-stage Gauss-Legendre rule (order 4)")
register("linear-gauss-exp", lambda rho: linear.GaussExpScheme(),
         "the linearised equations, the carrier angles followed: exponential collocation at the 2 Gauss nodes")
register("linear-local", lambda rho: linear_local.LocalScheme(),
         "the linearised equations, the carrier angles followed, the excited meshes and dead bands as local forces")
register("midpoint", alpha.midpoint, "mjdrive's core at rho_inf 1: the implicit midpoint rule")
register("generalized-alpha", alpha.generalized_alpha, "mjdrive's core at the case's rho_inf")
register("implicitfast", mujoco_integrators.implicitfast, "MuJoCo's implicitfast")
register("euler", mujoco_integrators.euler, "MuJoCo's semi-implicit Euler")
register("rk4", mujoco_integrators.rk4, "MuJoCo's RK4")

__all__ = ["PASSED", "REGISTRY", "RETRIED", "Band", "Candidate", "Failure", "ProbeResult", "RunContext", "RunError",
           "SampleStepper", "Scheme", "SteppedScheme", "Stepper", "bound_ratio", "default_names", "get", "reference",
           "mujoco_names", "register", "unregister"]
