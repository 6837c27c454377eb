"""Loads beyond what any simulation can take: the acceleration the applied loads alone give a drive train
(M^-1 f, at rest and undeflected) against MuJoCo's limit on any acceleration (``mjMAXVAL``, 1e10 in SI
units: MuJoCo stops a simulation there, whatever the time step). A real drive train is far below it (the
Lin & Parker sun, 5.8e-4 kg m^2, under 24 N m: 4e4 rad/s^2); a load that reaches it is a unit or typing
error in the case, and a smaller time step cannot help, so the messages say the loads."""

from __future__ import annotations

import mujoco
import numpy as np

from ..mechanics.frames import is_translation

ACCELERATION_LIMIT = float(mujoco.mjMAXVAL)


def _unit(label: str) -> str:
    dof = label.rsplit(":", 1)[-1]
    if dof.startswith("mode"):
        return "(modal)"
    return "m/s^2" if is_translation(dof) else "rad/s^2"


def excessive_loads(M: np.ndarray, F: np.ndarray, times: np.ndarray, labels) -> str | None:
    """Why the loads ``F`` (n, nv) at ``times`` (n,) are beyond simulation (the largest acceleration M^-1 f
    beyond ACCELERATION_LIMIT, or a load that is not finite), or None when they are not."""
    F = np.atleast_2d(np.asarray(F, float))
    if not len(F):
        return None
    if not np.all(np.isfinite(F)):
        i, j = np.argwhere(~np.isfinite(F))[0]
        return f"the loads are not finite ({F[i, j]} on '{labels[j]}' at t = {times[i]:.6g} s)"
    try:
        A = np.linalg.solve(M, F.T).T
    except np.linalg.LinAlgError:
        A = np.linalg.lstsq(M, F.T, rcond=None)[0].T
    big = np.where(np.isfinite(A), np.abs(A), np.inf)
    i, j = np.unravel_index(int(np.argmax(big)), big.shape)
    if big[i, j] <= ACCELERATION_LIMIT:
        return None
    k = int(np.argmax(np.abs(F[i])))
    return (f"the loads alone accelerate '{labels[j]}' at {A[i, j]:.3g} {_unit(labels[j])} at t = {times[i]:.6g} s "
            f"(largest load there {F[i, k]:.3g} on '{labels[k]}'), beyond MuJoCo's limit of {ACCELERATION_LIMIT:g} "
            "on any acceleration: check the case's loads (their magnitude or unit); a smaller time step does not help")


__all__ = ["ACCELERATION_LIMIT", "excessive_loads"]
