"""Wheels, robots and their kinematics (paper Sec III)."""

from .robot import Robot
from .wheel import Wheel

__all__ = ["Robot", "Wheel"]
