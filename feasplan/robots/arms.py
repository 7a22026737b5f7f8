"""Shipped 7-joint arms: the Franka Emika Panda and the KUKA LBR iiwa 14, from packaged URDFs.

Both are redundant for the pose task (7 joints, 6 task coordinates): planned with all seven
joints by default, or made square with ``lock`` (see :mod:`feasplan.robots.modifiers`). The
kinematics are the URDFs in ``feasplan/robots/data/`` (origins, axes, position and speed
limits; their sources and licences in ``data/LICENSES.md``), read by
:func:`feasplan.robots.urdf.load_urdf`; the task frame is the flange (``panda_link8``,
``iiwa_link_ee``), ``tool`` moves it to a hand's TCP.

Named configurations (``q_singular: elbow`` in a problem), checked by
``tests/robots/test_arms.py``:

=======  ==========  ========================================================================
arm      name        configuration [rad], and why the 6×7 Jacobian has rank 5 there
=======  ==========  ========================================================================
panda    elbow       ``(0, 0.3, 0, q4*, 0, 1.2, π/4)`` with ``q4* = −(atan(a/d3) + atan(a/d5))``
                     ``≈ −0.4670`` (``a = 0.0825``, ``d3 = 0.316``, ``d5 = 0.384`` [m]): the
                     elbow stretched in the arm's plane — the axes of joints 2, 4 and 6 are
                     parallel and their points on one line, so the in-plane motion loses a
                     direction (the one along that line)
panda    ready       ``(0, −π/4, 0, −3π/4, 0, π/2, π/4)``, Franka's regular start (not singular)
iiwa14   elbow       ``(0, π/4, 0, 0, 0, π/2, 0)``: ``q4 = 0``, the elbow stretched (shoulder,
                     elbow and wrist centre on one line), the radial direction lost
iiwa14   aligned     ``(0, 0, 0, π/2, 0, 0, 0)``: ``q2 = q6 = 0``, axes 1 and 3 on one line and
                     axes 5 and 7 on another (each pair counts once)
iiwa14   ready       ``(0, π/6, 0, −π/2, 0, π/3, 0)``, a regular start (not singular)
=======  ==========  ========================================================================

Limits: the URDFs' positions and speeds; accelerations [rad/s²] as documented on each
builder. Jerk limits are not set by default (with them ruckig and the jerk-limited stage
time the motion, which is slower to plan); give ``limits: {joint_jerk: …}`` in a problem.
"""

from __future__ import annotations

import math
from importlib.resources import as_file, files

import numpy as np

from .modifiers import MODIFIER_PARAMETERS
from .robot import Robot
from .spec import ModelParameter, catalog_model
from .urdf import load_urdf

__all__ = ["panda", "iiwa14", "PANDA_ELBOW_Q4", "PANDA_ACCELERATION", "PANDA_JERK",
           "IIWA14_ACCELERATION"]

#: The Panda's stretched-elbow angle: ``q4* = −(atan(0.0825/0.316) + atan(0.0825/0.384))`` [rad].
PANDA_ELBOW_Q4 = -(math.atan(0.0825 / 0.316) + math.atan(0.0825 / 0.384))
#: Franka's published joint acceleration limits [rad/s²] (joints 1–7).
PANDA_ACCELERATION = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
#: Franka's published joint jerk limits [rad/s³] (not applied by default, see the module).
PANDA_JERK = (7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0)
#: The iiwa 14's acceleration limits [rad/s²] as in Drake's iiwa_description.
IIWA14_ACCELERATION = (8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72)

_PARAMETERS = {
    "reference": ModelParameter(None, "where the orientation chart is centred: a named "
                                      "configuration or 7 joint values [rad] (default q = 0)",
                                "any"),
    **MODIFIER_PARAMETERS,
}


def _packaged_urdf(file: str, **kwargs: object) -> Robot:
    with as_file(files("feasplan.robots") / "data" / f"{file}.urdf") as path:
        return load_urdf(path, task="pose", **kwargs)  # type: ignore[arg-type]


def _reference(reference: object, named: dict[str, tuple[float, ...]]) -> object:
    """A named configuration as the chart centre's joint values (others unchanged)."""
    return named[reference] if isinstance(reference, str) and reference in named else reference


def _params(reference: object) -> dict[str, object]:
    return {} if reference is None else {"reference": reference}


_PANDA_NAMED = {
    "elbow": (0.0, 0.3, 0.0, PANDA_ELBOW_Q4, 0.0, 1.2, math.pi / 4),
    "ready": (0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4),
}

_IIWA14_NAMED = {
    "elbow": (0.0, math.pi / 4, 0.0, 0.0, 0.0, math.pi / 2, 0.0),
    "aligned": (0.0, 0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0),
    "ready": (0.0, math.pi / 6, 0.0, -math.pi / 2, 0.0, math.pi / 3, 0.0),
}


@catalog_model("panda", _PARAMETERS,
               "Franka Emika Panda, 7 joints, pose task (redundant; named: elbow, ready)")
def panda(reference: object = None, lock: object = None, tool: object = None) -> Robot:
    """The Franka Emika Panda (``panda_link0`` → flange ``panda_link8``), 7 joints
    ``panda_joint1 … panda_joint7``, pose task.

    Limits: Franka's positions [rad] and speeds (2.175 rad/s for joints 1–4, 2.61 for 5–7);
    accelerations :data:`PANDA_ACCELERATION` [rad/s²]. The Franka Hand's TCP is
    ``tool: {xyz: [0, 0, 0.1034], rpy: [0, 0, -0.7854]}``.
    """
    return _packaged_urdf("panda", name="panda", reference=_reference(reference, _PANDA_NAMED),
                          lock=lock, tool=tool, params=_params(reference),
                          named_configurations=_PANDA_NAMED,
                          acceleration=np.array(PANDA_ACCELERATION))


@catalog_model("iiwa14", _PARAMETERS,
               "KUKA LBR iiwa 14 R820, 7 joints, pose task (redundant; named: elbow, aligned, "
               "ready)")
def iiwa14(reference: object = None, lock: object = None, tool: object = None) -> Robot:
    """The KUKA LBR iiwa 14 R820 (``iiwa_link_0`` → flange ``iiwa_link_ee``), 7 joints
    ``iiwa_joint_1 … iiwa_joint_7``, pose task.

    Limits: KUKA's positions (±170°, ±120°, ±170°, ±120°, ±170°, ±120°, ±175°) and speeds
    (85, 85, 100, 75, 130, 135, 135 °/s); accelerations :data:`IIWA14_ACCELERATION` [rad/s²].
    """
    return _packaged_urdf("iiwa14", name="iiwa14",
                          reference=_reference(reference, _IIWA14_NAMED), lock=lock, tool=tool,
                          params=_params(reference), named_configurations=_IIWA14_NAMED,
                          acceleration=np.array(IIWA14_ACCELERATION))
