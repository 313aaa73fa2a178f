"""The base of every part of the plan request."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class StrictSpec(BaseModel):
    """Unknown fields are refused rather than ignored: a misspelt "objectve" must not silently
    plan with the default objective. strict: nor is a value of another JSON type coerced ("4"
    for 4, 0 for false): the request must be what the OpenAPI document says."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True, strict=True)
