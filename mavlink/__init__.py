"""Everything that speaks or writes MAVLink: mission items, geo-referencing, mission files,
the mission-protocol client and the mock autopilot.

This package takes waypoints as plain arrays and knows nothing of how a path was planned.
"""
