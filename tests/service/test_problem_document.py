"""The problem document: every error answer has its one shape, its media type, and keeps the
headers its problem carries."""

from __future__ import annotations

import json

from service.problems.document import FieldError, Problem, ProblemError, problem_answer


def retry_problem() -> ProblemError:
    return ProblemError(
        503, "store-unavailable", "Plan store unavailable", "try again shortly",
        errors=[FieldError(field="plan_id", in_="path", reason="no plan has this id")],
        headers={"Retry-After": "1"},
    )


def test_a_problem_answers_with_its_document_for_the_request_path():
    answer = problem_answer(retry_problem(), "/plans/x")
    assert answer.status_code == 503
    assert answer.media_type == "application/problem+json"
    assert json.loads(answer.body) == {
        "type": "urn:curveplan:problem:store-unavailable",
        "title": "Plan store unavailable",
        "status": 503,
        "detail": "try again shortly",
        "instance": "/plans/x",
        "errors": [{"field": "plan_id", "in": "path", "reason": "no plan has this id"}],
    }


def test_every_document_is_a_problem_as_the_openapi_document_describes_it():
    document = retry_problem().document("/plans/x")
    assert Problem.model_validate(document).model_dump(by_alias=True) == document


def test_a_problem_whose_status_says_it_all_is_about_blank():
    document = ProblemError(405, None, "Method Not Allowed", "Method Not Allowed").document("/")
    assert document["type"] == "about:blank"
    assert document["errors"] == []


def test_the_answer_keeps_the_problems_headers_and_closes_only_when_asked():
    kept = problem_answer(retry_problem(), "/plan")
    assert kept.headers["retry-after"] == "1"
    assert "connection" not in kept.headers
    closing = problem_answer(retry_problem(), "/plan", close=True)
    assert closing.headers["retry-after"] == "1"
    assert closing.headers["connection"] == "close"
