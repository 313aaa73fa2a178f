"""The ground-station side of the mission protocol, one module per operation over one shared
exchange with the vehicle:

- :mod:`~mavlink.gcs.transfer.exchange`: a transfer's hold on the link, and the waits, resends,
  heartbeats and cancel checks every operation shares;
- :mod:`~mavlink.gcs.transfer.upload`: upload, and the read-back that settles a lost ACK;
- :mod:`~mavlink.gcs.transfer.download`: download;
- :mod:`~mavlink.gcs.transfer.commands`: clear, set the current item, commands, the
  vehicle's heartbeat and version.

A transfer owns the link for its duration (the client's lock sees to that) and polls it: each
wait lasts until the deadline of the message that awaits an answer (:mod:`mavlink.protocol.timing`),
sending the GCS heartbeat when due and noticing a cancel request between polls. A transfer
gives up only when the vehicle has said nothing of it for ``Timing.patience`` seconds, however
many messages it had to send again before: each answer that moves the transfer on (or asks
for a lost message again) starts the silence anew.

Choices where the devguide leaves room (MAVSDK's client makes the same ones unless noted):

* A request repeated for an item already sent is answered again (the item was lost); a request
  *ahead* of the next unsent item, or past the end, is ignored: the vehicle will ask again.
* While the vehicle drives the upload (between its requests) the client waits the full
  ``timeout`` before sending its last item again to prompt it: resending early would give a
  vehicle that does not check sequence numbers (MAVSDK's server) a duplicate item.
* An ACK ACCEPTED after some but not all items is a :class:`~mavlink.errors.ProtocolError`; one
  before any item was requested is ignored as a late duplicate from an earlier upload. An error
  ACK ends the upload with the typed error; OPERATION_CANCELLED from the vehicle means it gave
  up waiting for us, a :class:`~mavlink.errors.TransferTimeout`.
* After the last item the client waits for the ACK at the adaptive pace, resending the last
  item (a vehicle that already completed answers it with ACCEPTED again). If no ACK comes
  within the patience, it downloads the mission to learn what the vehicle holds: the same
  items, and the upload is reported done (``acknowledged=False``); anything else, or nothing
  readable, is a timeout saying so. A success is never reported for a mission the vehicle
  does not hold.
* ``cancel()`` takes effect before the last item is sent (the client sends MISSION_ACK
  OPERATION_CANCELLED and raises :class:`~mavlink.errors.TransferCancelled`). Once the last
  item is out the vehicle may have taken the mission, so the upload runs to its end and reports
  the truth.
"""
