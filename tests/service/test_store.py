"""The SQLite plan store: what is stored comes back whole, in order, across restarts and crashes."""

from __future__ import annotations

import itertools
import json
import sqlite3
import subprocess
import sys
import textwrap
import threading
from datetime import UTC, datetime, timedelta

import pytest

from service.schemas import PlanRequest, paper_example
from service.store import SCHEMA_VERSION, PlanStore, StoreError


def request(**changes) -> PlanRequest:
    return PlanRequest.model_validate(paper_example() | changes)


def document(n: int = 0) -> dict:
    """A plan document of the pipeline's shape; ``n`` makes each one different."""
    path = {"nodes": [1, 2, 6, 10, 11, 15, 16], "moves": "WNNWNW", "costs": {"distance": n}}
    return {
        "path": path,
        "ties": [path],
        "tie_count": 1,
        "objective": "combined",
        "method": "permutation",
    }


def counting_ids():
    counter = itertools.count(1)
    return lambda: f"plan-{next(counter)}"


def ticking_clock(start=datetime(2024, 5, 1, 12, 0, tzinfo=UTC)):
    ticks = itertools.count()
    return lambda: start + timedelta(seconds=next(ticks))


def rows(path, table: str) -> int:
    with sqlite3.connect(path) as connection:
        return connection.execute(f"SELECT count(*) FROM {table}").fetchone()[0]


@pytest.fixture
def db(tmp_path):
    return tmp_path / "plans.sqlite3"


def test_add_returns_the_document_with_id_and_creation_time_first(db):
    with PlanStore(db, new_id=counting_ids(), clock=ticking_clock()) as store:
        stored = store.add(request(), document(7))
    assert list(stored)[:2] == ["id", "created_at"]
    assert stored["id"] == "plan-1"
    assert stored["created_at"] == "2024-05-01T12:00:00Z"
    assert {k: v for k, v in stored.items() if k not in ("id", "created_at")} == document(7)


def test_a_plan_and_its_request_survive_reopening_the_file(db):
    with PlanStore(db) as store:
        stored = store.add(request(objective="time"), document(3))
    with PlanStore(db) as store:
        assert store.get(stored["id"]) == stored
        again = PlanRequest.model_validate(store.get_request(stored["id"]))
    assert again == request(objective="time")


def test_the_stored_request_spells_fields_as_the_request_json_does(db):
    with PlanStore(db) as store:
        stored = store.add(request(), document())
        edge = store.get_request(stored["id"])["weights"]["edges"][0]
    assert edge == paper_example()["weights"]["edges"][0] | {"from": 1}
    assert "from_" not in edge


def test_unknown_ids_read_as_none_and_delete_as_false(db):
    with PlanStore(db) as store:
        assert store.get("nope") is None
        assert store.get_request("nope") is None
        assert store.delete("nope") is False


def test_delete_removes_the_plan_and_its_request(db):
    with PlanStore(db) as store:
        kept = store.add(request(), document(1))
        gone = store.add(request(), document(2))
        assert store.delete(gone["id"]) is True
        assert store.get(gone["id"]) is None
        assert store.get_request(gone["id"]) is None
        assert store.get(kept["id"]) == kept
        assert store.count() == 1
    assert rows(db, "plan_requests") == 1


def test_pages_list_every_plan_once_newest_first(db):
    with PlanStore(db, new_id=counting_ids()) as store:
        for n in range(7):
            store.add(request(), document(n))
        seen, cursor = [], None
        while True:
            page = store.page(3, cursor)
            assert page.total == 7
            seen += [item["id"] for item in page.items]
            if page.next_cursor is None:
                break
            cursor = page.next_cursor
    assert seen == [f"plan-{n}" for n in range(7, 0, -1)]


def test_a_cursor_neither_repeats_nor_skips_when_plans_come_and_go_between_pages(db):
    with PlanStore(db, new_id=counting_ids()) as store:
        for n in range(6):
            store.add(request(), document(n))
        first = store.page(2)
        assert [item["id"] for item in first.items] == ["plan-6", "plan-5"]
        store.add(request(), document(99))  # newer than the listing: not on later pages
        store.delete("plan-3")  # gone before its page was read
        rest = store.page(10, first.next_cursor)
    assert [item["id"] for item in rest.items] == ["plan-4", "plan-2", "plan-1"]
    assert rest.next_cursor is None


def test_a_deleted_newest_plans_position_is_never_reused(db):
    with PlanStore(db, new_id=counting_ids()) as store:
        store.add(request(), document(1))
        store.add(request(), document(2))
        store.delete("plan-2")
        store.add(request(), document(3))
        assert [item["id"] for item in store.page(10).items] == ["plan-3", "plan-1"]


def test_summaries_show_grid_objective_method_and_cost(db):
    with PlanStore(db, new_id=counting_ids(), clock=ticking_clock()) as store:
        store.add(request(), document(5))
        (item,) = store.page(1).items
    assert item == {
        "id": "plan-1",
        "created_at": "2024-05-01T12:00:00Z",
        "grid": {"rows": 4, "cols": 4},
        "objective": "combined",
        "method": "permutation",
        "costs": {"distance": 5},
        "path_nodes": 7,
        "tie_count": 1,
    }


def test_a_failure_between_the_two_inserts_leaves_no_half_plan(db):
    with PlanStore(db) as store:
        kept = store.add(request(), document(1))
    # Make the second statement of the next add fail inside SQLite itself.
    with sqlite3.connect(db) as connection:
        connection.execute(
            "CREATE TRIGGER refuse BEFORE INSERT ON plan_requests "
            "BEGIN SELECT RAISE(ABORT, 'injected failure'); END"
        )
    with PlanStore(db) as store:
        with pytest.raises(sqlite3.IntegrityError, match="injected failure"):
            store.add(request(), document(2))
        assert store.count() == 1
        assert [item["id"] for item in store.page(10).items] == [kept["id"]]
    with sqlite3.connect(db) as connection:
        connection.execute("DROP TRIGGER refuse")
    with PlanStore(db) as store:  # and the store takes the next plan as usual
        store.add(request(), document(3))
        assert store.count() == 2


KILLED_WRITER = textwrap.dedent(
    """
    import json, os, signal, sqlite3, sys
    from service.schemas import PlanRequest, paper_example
    from service.store import PlanStore

    def die_before_the_request_insert(statement):
        # The plans row is written, the transaction is open: the process dies here.
        if statement.startswith("INSERT INTO plan_requests"):
            os.kill(os.getpid(), signal.SIGKILL)

    def traced_connect(*args, **kwargs):
        connection = connect(*args, **kwargs)
        connection.set_trace_callback(die_before_the_request_insert)
        return connection

    # Every connection the store opens is traced: it is watched from outside, not opened up.
    connect, sqlite3.connect = sqlite3.connect, traced_connect
    store = PlanStore(sys.argv[1])
    store.add(PlanRequest.model_validate(paper_example()), json.loads(sys.argv[2]))
    print("the writer was not killed")
    """
)


def test_a_writer_killed_mid_write_leaves_no_half_plan(db):
    with PlanStore(db) as store:
        kept = store.add(request(), document(1))
    done = subprocess.run(
        [sys.executable, "-c", KILLED_WRITER, str(db), json.dumps(document(2))],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert done.returncode == -9, done.stdout + done.stderr
    with sqlite3.connect(db) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    assert rows(db, "plans") == 1
    assert rows(db, "plan_requests") == 1
    with PlanStore(db) as store:
        assert store.get(kept["id"]) == kept


def test_threads_writing_at_once_store_every_plan_whole(db):
    with PlanStore(db) as store:
        stored: list[dict] = []
        lock = threading.Lock()

        def write(worker: int) -> None:
            for n in range(20):
                plan = store.add(request(), document(worker * 100 + n))
                assert store.get(plan["id"]) == plan
                with lock:
                    stored.append(plan)

        threads = [threading.Thread(target=write, args=(w,)) for w in range(6)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        assert len({plan["id"] for plan in stored}) == 120
        assert store.count() == 120
        for plan in stored:
            assert store.get(plan["id"]) == plan


def test_the_file_is_in_wal_mode(db):
    PlanStore(db).close()
    with sqlite3.connect(db) as connection:
        assert connection.execute("PRAGMA journal_mode").fetchone() == ("wal",)


def test_a_store_written_by_a_newer_version_is_refused_naming_the_file(db):
    PlanStore(db).close()
    with sqlite3.connect(db) as connection:
        connection.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    with pytest.raises(StoreError, match=f"{db}.*version {SCHEMA_VERSION + 1}"):
        PlanStore(db)


def test_a_file_that_is_not_a_database_is_refused_naming_it(db):
    db.write_bytes(b"these are not the pages you are looking for" * 100)
    with pytest.raises(StoreError, match=str(db)):
        PlanStore(db)


def test_a_store_in_a_missing_folder_is_refused_naming_it(tmp_path):
    missing = tmp_path / "no" / "such" / "plans.sqlite3"
    with pytest.raises(StoreError, match=str(missing)):
        PlanStore(missing)


def test_a_document_holding_nan_or_infinity_is_refused_and_nothing_stored(db):
    with PlanStore(db) as store:
        for bad in (float("nan"), float("inf"), -float("inf")):
            broken = document() | {"curve": {"length_m": bad}}
            with pytest.raises(ValueError, match="JSON compliant"):
                store.add(request(), broken)
        assert store.count() == 0


def test_the_word_nan_inside_a_string_is_stored_as_it_is(db):
    with PlanStore(db) as store:
        stored = store.add(request(), document() | {"note": "NaN and Infinity are not JSON"})
        assert store.get(stored["id"])["note"] == "NaN and Infinity are not JSON"


def test_the_stored_json_text_is_the_stored_document(db):
    with PlanStore(db) as store:
        inserted = store.insert(request(), document(4) | {"label": "näive ✓"})
        assert json.loads(inserted.json) == inserted.document
        assert store.get_json(inserted.document["id"]) == inserted.json
        request_text = store.get_request_json(inserted.document["id"])
        assert json.loads(request_text) == store.get_request(inserted.document["id"])
        assert store.get_json("nope") is None
        assert store.get_request_json("nope") is None
