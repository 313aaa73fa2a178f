"""curveplan's mock autopilot (:mod:`~mavlink.mock.autopilot`): the vehicle end of the mission
protocol (:mod:`~mavlink.mock.mission_server`) over the missions it keeps
(:mod:`~mavlink.mock.store`)."""
