"""The wire's float32: MISSION_ITEM_INT carries params 1-4 and z as float32, so every value an
item holds is rounded to one (:func:`as_float32`), and files and JSON show it as the shortest
decimal that reads back as the same float32 (:func:`compact_float32`).
"""

from __future__ import annotations

import math
import struct

import numpy as np

__all__ = ["as_float32", "compact_float32", "float32_text"]

_FLOAT32 = struct.Struct("<f")


def as_float32(value: float) -> float:
    """``value`` rounded to the nearest float32 (as the wire carries it), as a Python float.
    Raises ``OverflowError`` if it is finite but beyond the float32 range.

    >>> as_float32(0.1)
    0.10000000149011612
    """
    return _FLOAT32.unpack(_FLOAT32.pack(float(value)))[0]


def float32_text(value: float) -> str:
    """The shortest decimal that reads back as the same float32 as ``value``: ``"0.1"`` for
    0.10000000149011612, ``"-0.0"``, ``"nan"``.

    >>> float32_text(0.10000000149011612), float32_text(30.0), float32_text(1e10)
    ('0.1', '30.0', '1e+10')
    """
    return str(np.float32(value))


def compact_float32(value: float) -> float | None:
    """The shortest decimal that reads back as the same float32, as a float; ``None`` for NaN.

    Files and JSON then show ``0.1`` rather than ``0.10000000149011612`` and still round-trip
    exactly through a mission item, which rounds to float32 on construction.

    >>> compact_float32(0.10000000149011612), compact_float32(float("nan"))
    (0.1, None)
    """
    return None if math.isnan(value) else float(float32_text(value))
