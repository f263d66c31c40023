"""A battery as an open-circuit voltage behind an internal resistance (voltage sag)."""

from __future__ import annotations

from dataclasses import dataclass

from .._checks import number
from ..errors import ConfigError

__all__ = ["Battery"]


@dataclass(frozen=True, slots=True)
class Battery:
    """Open-circuit voltage V₀ [V] behind an internal resistance R_b [Ω]: the bus voltage at a
    total draw I is V₀ − R_b·I.

    The defaults are the motors' nominal 12 V and 0.015 Ω, a typical 12 V 18 Ah lead-acid FRC
    battery with its wiring (measured values range from about 0.011 to 0.025 Ω).

    Examples
    --------
    >>> Battery(12.6, 0.02).bus_voltage(100.0)
    10.6
    """

    voltage: float = 12.0
    resistance: float = 0.015

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "voltage",
            number("battery.voltage", self.voltage, low=0.0, high=1000.0, error=ConfigError),
        )
        object.__setattr__(
            self,
            "resistance",
            number(
                "battery.resistance",
                self.resistance,
                low=0.0,
                high=10.0,
                low_open=False,
                error=ConfigError,
            ),
        )

    def bus_voltage(self, current):
        """V₀ − R_b·I [V] for a total draw ``current`` [A] (negative: charging)."""
        return self.voltage - self.resistance * current
