"""The energy a multirotor spends on each edge of the voxel lattice: a third objective.

Flying an edge of length :math:`\\ell` at cruise speed :math:`v` takes :math:`\\ell / v` seconds
at cruise power :math:`P`; climbing :math:`\\Delta z` lifts the mass :math:`m` against gravity,
through a drivetrain of efficiency :math:`\\eta`:

.. math::

    E = P \\, \\frac{\\ell}{v} + \\frac{m \\, g \\, \\max(\\Delta z, 0)}{\\eta},
    \\qquad \\ell = \\sqrt{(s \\, |(\\Delta r, \\Delta c)|)^2 + (h \\, \\Delta l)^2},
    \\qquad \\Delta z = h \\, \\Delta l

joules, with :math:`s` the cell size, :math:`h` the layer height and :math:`g` standard gravity.

Descent is credited nothing: a multirotor does not get energy back coming down (it still spends
cruise power; ArduPilot and PX4 vehicles do not descend regeneratively), and a negative term
would let a planner "earn" energy by zig-zagging up and down.

>>> model = EnergyModel(mass_kg=2.0, cruise_power_w=200.0, speed_mps=10.0, efficiency=0.5)
>>> model.edge_energy((1, 0, 0), cell_size_m=10.0, layer_height_m=5.0)  # up: 0.5 s, 5 m
296.133
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planner.checks import check_positive
from planner.errors import GridError

#: Standard gravity, m/s^2 (the conventional value, exact by definition).
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class EnergyModel:
    """A vehicle's energy figures (module docstring), each checked: finite and > 0, the
    efficiency in (0, 1]; :class:`GridError` naming ``energy.<field>``."""

    mass_kg: float
    cruise_power_w: float
    speed_mps: float
    efficiency: float

    def __post_init__(self) -> None:
        for name in ("mass_kg", "cruise_power_w", "speed_mps", "efficiency"):
            value = check_positive(f"energy.{name}", getattr(self, name), GridError)
            object.__setattr__(self, name, value)
        if self.efficiency > 1.0:
            raise GridError("energy.efficiency", "must lie in (0, 1] (the fraction of the power "
                            f"that lifts the vehicle), got {self.efficiency!r}")

    def edge_energy(self, delta: tuple[int, int, int], cell_size_m: float,
                    layer_height_m: float) -> float:
        """Joules of one edge with step ``delta = (dlayer, drow, dcol)`` (module docstring)."""
        dlayer, drow, dcol = delta
        climb = dlayer * layer_height_m
        length = math.hypot(cell_size_m * math.hypot(drow, dcol), climb)
        lift = self.mass_kg * STANDARD_GRAVITY * max(climb, 0.0) / self.efficiency
        return self.cruise_power_w * length / self.speed_mps + lift
