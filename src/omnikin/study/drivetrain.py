"""Studies of a robot with a ``drivetrain:`` section (issue 23): each case runs on its motors.

A study whose base scenario's robot has a drivetrain (motors, gearing, mass, battery, traction:
:mod:`omnikin.formats.scenario_drivetrain`) runs every case as :func:`omnikin.simulate` with
that drivetrain, the dynamic plant of :mod:`omnikin.simulation.drivetrain_plant` (per-wheel
velocity loops driving the motors through the rigid-body dynamics), exactly the run
``omnikin simulate`` does for the case's scenario.  There is no batch engine for it: a case
costs about 400 times an ideal-plant case (RK4 substeps of the dynamics in Python;
``python benchmarks/bench_drivetrain.py``), so such a
study has its own budget (engine ``drivetrain``).

What it may vary: the controller's fields, the initial pose, a static target's pose, and the
sensing families when the scenario senses.  Refused, naming the parameter: the wheel layout
(the drivetrain's mass matrix, inertia and limits are those of the robot file's layout),
``wheel_speed_limit`` and ``motor_time_constant`` (the motors set the wheel limits and have
their own dynamics), and ``plant: physics`` (the motors are the plant).
"""

from __future__ import annotations

__all__ = ["refusal"]

#: The families a drivetrain study may vary besides the sensing families.
ALLOWED = ("controller", "initial_pose", "target")


def refusal(family: str, plant: str, sensing: bool) -> str | None:
    """Why a drivetrain study may not vary a parameter of ``family`` on ``plant`` (None: it
    may); ``sensing``: whether ``family`` is a sensing family.

    Parameters
    ----------
    family : str
        The parameter's family (``wheels``, ``controller``, ``wheel_speed_limit``, …).
    plant : str
        The study's ``plant:`` (``"ideal"`` or ``"physics"``).
    sensing : bool
        Whether the family is one of the sensing families.

    Returns
    -------
    str or None

    Examples
    --------
    >>> refusal("controller", "ideal", False) is None
    True
    >>> refusal("wheel_speed_limit", "ideal", False)
    'the robot has a drivetrain: its motors set the wheel limits (vary controller.*, initial_pose.*, target.* or the sensing keys)'
    """
    if plant != "ideal":  # study_from_mapping refuses it first, naming plant:
        return "the robot has a drivetrain: its motors are the plant (remove plant: physics)"
    if family in ALLOWED or sensing:
        return None
    if family == "wheels":
        return (
            "the robot has a drivetrain: its mass matrix, inertia and limits are those of the "
            "robot file's layout, which a study does not vary (vary controller.*, "
            "initial_pose.*, target.* or the sensing keys)"
        )
    what = {
        "wheel_speed_limit": "its motors set the wheel limits",
        "motor_time_constant": "its motors have their own dynamics",
    }.get(family, "not modelled with a drivetrain")
    return (
        f"the robot has a drivetrain: {what} (vary controller.*, initial_pose.*, target.* or "
        f"the sensing keys)"
    )
