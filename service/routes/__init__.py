"""The REST API's routers, one per resource: plans, the autopilot, health."""
