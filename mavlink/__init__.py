"""Everything that speaks or writes MAVLink, in four parts that import one way
(``mission`` <- ``protocol`` <- ``gcs`` and ``mock``; :mod:`mavlink.errors` below them all):

- :mod:`mavlink.mission`: mission data. The item, the mission and its builder, WGS84
  geo-referencing, the wire encoding of an item, and the mission files.
- :mod:`mavlink.protocol`: what both ends of a link share. Links and their URLs, the in-memory
  link and its faults, clocks, and the mission protocol's timeouts.
- :mod:`mavlink.gcs`: the ground station. The mission client, its transfers, and the vehicles it
  talks to, one link each.
- :mod:`mavlink.mock`: curveplan's mock autopilot, the vehicle end of the mission protocol.

This package takes waypoints as plain arrays and knows nothing of how a path was planned.
"""
