"""What both ends of a MAVLink link share: links and their URLs (:mod:`~mavlink.protocol.link`),
the in-memory link pair and its seeded faults, the clocks, and the mission protocol's timeouts."""
