"""Reading the target ahead for the laws that look along it (the decoupled law's heading window,
MPC's horizon): the target is read once for :data:`BLOCK` steps more than a step needs, and the
block is kept in the law's state while the steps keep to its time grid.

A target read this way is evaluated once per :data:`BLOCK` steps instead of once per step (a
tangent-heading trajectory costs ~0.1 ms a call however many times it is asked for); a step that
leaves the grid (another dt, a jump in time) reads it afresh.

>>> import omnikin
>>> from omnikin.control import ControlStep
>>> line = omnikin.TrajectoryTarget.from_expressions("2*t", "0")
>>> s = ControlStep(3, 0.03, 0.01, None, None, None, None, line, None, None, None, None)
>>> poses, block = target_poses(s, None, -1, 3)            # steps 2, 3, 4
>>> poses[:, 0].round(12).tolist(), block[:2]
([0.04, 0.06, 0.08], (3, 0.03))
>>> s4 = s._replace(k=4, t=0.04)
>>> target_poses(s4, block, -1, 3)[1] is block              # kept: no new read
True
"""

from __future__ import annotations

import numpy as np

__all__ = ["BLOCK", "target_poses"]

#: How many steps beyond what a step needs the target is read at once.
BLOCK = 128


def target_poses(s, block, lead: int, count: int):
    """(poses, block): the target's poses (count, 3) at the steps k + lead … k + lead + count − 1
    of the step ``s`` (times t_k + j·dt), and the block to keep for the next step.

    ``block`` is the previous return (or ``None``): ``(k_b, t_b, dt_b, poses_b, lead_b)`` with
    ``poses_b[i]`` the pose at step k_b + lead_b + i, time t_b + (lead_b + i)·dt_b.  It is used
    while it covers the steps asked for and ``s`` is on its time grid; otherwise the target is read
    for the steps asked for and :data:`BLOCK` more.  The poses returned are a view of the block:
    copy them before changing them.
    """
    if block is not None:
        k_b, t_b, dt_b, poses, lead_b = block
        i = s.k + lead - (k_b + lead_b)
        if (
            dt_b == s.dt
            and i >= 0
            and i + count <= len(poses)
            and abs(s.t - (t_b + (s.k - k_b) * s.dt)) <= 1e-9 * (1.0 + abs(s.t))
        ):
            return poses[i : i + count], block
    pose, _ = s.target.evaluate(s.t + s.dt * np.arange(lead, lead + count + BLOCK))
    poses = np.array(pose, dtype=float)
    return poses[:count], (s.k, float(s.t), float(s.dt), poses, lead)
