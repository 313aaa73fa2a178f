"""The ground-station side: the mission client (:mod:`~mavlink.gcs.client`), the transfers it runs
over a link, and the vehicles it talks to, one link each (:mod:`~mavlink.gcs.vehicles`)."""
