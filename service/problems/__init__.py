"""One error shape for every failure the API answers: ``application/problem+json`` (RFC 9457).

::

    {"type": "urn:curveplan:problem:invalid-request", "title": "Invalid request",
     "status": 422, "detail": "weights.edges[3].cost.time: must be finite and >= 0, got nan",
     "instance": "/plan",
     "errors": [{"field": "weights.edges[3].cost.time", "in": "body",
                 "reason": "must be finite and >= 0, got nan"}]}

``field`` names a body field exactly as ``curveplan plan`` does
(:mod:`service.validation_messages`), whichever layer caught it: pydantic (the shape) or the
planner (the meaning). What maps to what:

======================================  ======  ==========================================
failure                                 status  type (``urn:curveplan:problem:...``)
======================================  ======  ==========================================
request shape (pydantic)                422     ``invalid-request``
planner: grid, weights, start/goal ...  422     ``invalid-request`` (also the curve, waypoints)
planner: more paths than allowed        422     ``too-many-paths``
unknown plan id                         404     ``plan-not-found``
body over ``max_body_bytes``            413     ``body-too-large``
body arriving too slowly                408     ``body-timeout`` (the connection is closed)
missing or wrong API key                401     ``unauthorized`` (before a body is read)
any other HTTP error (route, method)    4xx     ``about:blank`` (the status says it all)
plan without a mission, upload asked    409     ``no-mission``
another transfer holds the link         409     ``link-busy`` (also: its line stayed full)
an upload target the operator did not   403     ``target-not-allowed``
allow (``CURVEPLAN_AUTOPILOT_TARGETS``)
the plan is being uploaded already      409     ``upload-in-progress``
malformed upload target                 422     ``invalid-request`` (field ``target``)
the autopilot refused (MISSION_ACK)     502     ``mission-rejected`` (names MAV_MISSION_RESULT)
read-back differs, protocol broken      502     ``verification-failed``, ``protocol-error``
link cannot be opened or was lost       502     ``link-error``
the autopilot stopped answering         504     ``autopilot-timeout``
the plan store fails (SQLite error)     503     ``store-unavailable`` (with ``Retry-After``)
planning workers died on this request   503     ``planner-unavailable`` (with ``Retry-After``)
every transfer thread stayed busy       503     ``transfers-busy`` (with ``Retry-After``)
a bug                                   500     ``internal-error`` (no details leak out)
======================================  ======  ==========================================

Too large a grid or path count is a 422, not a 413: the request is small and well formed, it asks
for more work than this service allows, and the message names the field (``grid``, ``method``)
to change. 413 is kept for what the name says: a body too large to read.

One job per module: :mod:`.document` is the problem document (its models, and the
:class:`~.document.ProblemError` that answers with one); :mod:`.mapping` says which problem
answers which error, by its type and its ``field`` and ``reason``; :mod:`.handlers` makes every
error an app raises answered so; :mod:`.openapi` puts the document into the OpenAPI description.
The problems that only a request's guards answer (413, 408) are made beside them, in
:mod:`service.request_guards`; 401 in :mod:`service.security`, 403 in :mod:`service.targets`.
"""
