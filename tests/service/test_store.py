"""The plan store, on SQLite and on PostgreSQL alike: what is stored comes back whole, in order,
across restarts, crashes and concurrent writers; and the API on top behaves the same on both."""

from __future__ import annotations

import itertools
import json
import signal
import sqlite3
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from datetime import UTC, datetime, timedelta

import psycopg
import pytest

from service.schemas import PlanRequest, paper_example
from service.store import SCHEMA_VERSION, PlanStore, StoreError, StoreUnavailableError
from service.store import postgres as postgres_backend
from service.store import sqlite as sqlite_backend
from service.store.batch_records import BatchLine
from service.store.migrations import MIGRATIONS
from tests.postgres_server import free_port

#: What the service answers with its 503 ``store-unavailable`` problem, on either backend.
STORE_FAILURE = (sqlite3.Error, StoreUnavailableError)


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


def is_postgres(database: str) -> bool:
    return database.startswith("postgresql://")


@pytest.fixture
def sql(database: str) -> Callable[..., list[tuple]]:
    """``sql(statement)``: run one statement on the test's database from outside the store
    (as an operator would), and give its rows."""

    def run(statement: str) -> list[tuple]:
        if is_postgres(database):
            with psycopg.connect(database, autocommit=True) as connection:
                cursor = connection.execute(statement)
                return cursor.fetchall() if cursor.description else []
        with sqlite3.connect(database, isolation_level=None) as connection:
            return connection.execute(statement).fetchall()

    return run


def ids(page) -> list[str]:
    return [item["id"] for item in page.items]


def test_add_returns_the_document_with_id_and_creation_time_first(database):
    with PlanStore(database, new_id=counting_ids(), clock=ticking_clock()) as store:
        stored = store.add(request(), document(7))
        assert store.get_json("plan-1").startswith('{"id":"plan-1","created_at":')
    assert list(stored)[:2] == ["id", "created_at"]
    assert stored["id"] == "plan-1"
    assert stored["created_at"] == "2024-05-01T12:00:00Z"
    assert {k: v for k, v in stored.items() if k not in ("id", "created_at")} == document(7)


def test_fractions_of_a_second_read_back_as_they_were_written(database):
    moment = datetime(2024, 5, 1, 12, 0, 0, 250001, tzinfo=UTC)
    with PlanStore(database, clock=lambda: moment) as store:
        stored = store.add(request(), document())
        (item,) = store.page(1).items
    assert stored["created_at"] == item["created_at"] == "2024-05-01T12:00:00.250001Z"


def test_a_plan_and_its_request_survive_reopening_the_store(database):
    with PlanStore(database) as store:
        stored = store.add(request(objective="time"), document(3))
    with PlanStore(database) as store:
        assert store.get(stored["id"]) == stored
        again = PlanRequest.model_validate(store.get_request(stored["id"]))
    assert again == request(objective="time")


def test_the_stored_request_spells_fields_as_the_request_json_does(store):
    stored = store.add(request(), document())
    edge = store.get_request(stored["id"])["weights"]["edges"][0]
    assert edge == paper_example()["weights"]["edges"][0] | {"from": 1}
    assert "from_" not in edge


def test_unknown_ids_read_as_none_and_delete_as_false(store):
    assert store.get("nope") is None
    assert store.get_request("nope") is None
    assert store.exists("nope") is False
    assert store.delete("nope") is False


def test_delete_removes_the_plan_and_its_request(store, sql):
    kept = store.add(request(), document(1))
    gone = store.add(request(), document(2))
    assert store.delete(gone["id"]) is True
    assert store.get(gone["id"]) is None
    assert store.get_request(gone["id"]) is None
    assert store.exists(gone["id"]) is False
    assert store.get(kept["id"]) == kept
    assert store.count() == 1
    assert sql("SELECT count(*) FROM plan_requests") == [(1,)]


def test_pages_list_every_plan_once_newest_first(database):
    with PlanStore(database, new_id=counting_ids()) as store:
        for n in range(7):
            store.add(request(), document(n))
        seen, cursor = [], None
        while True:
            page = store.page(3, cursor)
            assert page.total == 7
            seen += ids(page)
            if page.next_cursor is None:
                break
            assert page.next_cursor.isdigit()  # what the API's cursor parameter admits
            cursor = page.next_cursor
    assert seen == [f"plan-{n}" for n in range(7, 0, -1)]


def test_an_empty_store_lists_an_empty_last_page(store):
    page = store.page(5)
    assert (page.items, page.next_cursor, page.total) == ([], None, 0)


def test_a_cursor_neither_repeats_nor_skips_when_plans_come_and_go_between_pages(database):
    with PlanStore(database, new_id=counting_ids()) as store:
        for n in range(6):
            store.add(request(), document(n))
        first = store.page(2)
        assert ids(first) == ["plan-6", "plan-5"]
        store.add(request(), document(99))  # newer than the listing: not on later pages
        store.delete("plan-3")  # gone before its page was read
        rest = store.page(10, first.next_cursor)
    assert ids(rest) == ["plan-4", "plan-2", "plan-1"]
    assert rest.next_cursor is None


def test_a_deleted_newest_plans_position_is_never_reused(database):
    with PlanStore(database, new_id=counting_ids()) as store:
        store.add(request(), document(1))
        store.add(request(), document(2))
        store.delete("plan-2")
        store.add(request(), document(3))
        assert ids(store.page(10)) == ["plan-3", "plan-1"]
    with PlanStore(database, new_id=lambda: "plan-4") as store:  # nor after reopening
        store.add(request(), document(4))
        assert ids(store.page(10)) == ["plan-4", "plan-3", "plan-1"]


def test_a_listing_under_concurrent_inserts_and_deletes_shows_each_older_plan_once(database):
    with PlanStore(database) as store:
        older = [store.add(request(), document(n))["id"] for n in range(40)]
        first = store.page(5)
        doomed = set(older[::3])
        new: list[str] = []
        turns = threading.Semaphore(0)  # the listing lets two writes go per page it reads

        def churn(worker: int) -> None:
            for n in range(15):
                turns.acquire()
                new.append(store.add(request(), document(1000 * worker + n))["id"])
                if doomed:
                    store.delete(doomed.pop())

        seen, cursor = ids(first), first.next_cursor
        with ThreadPoolExecutor(4) as pool:
            writers = [pool.submit(churn, w) for w in range(4)]
            while cursor is not None:
                turns.release(2)  # these writes race the next page's read
                page = store.page(5, cursor)
                seen += ids(page)
                cursor = page.next_cursor
            turns.release(60)
            for writer in writers:
                writer.result()
        deleted = set(older[::3])
    assert len(seen) == len(set(seen))  # nothing repeats
    assert not set(seen) & set(new)  # plans newer than the listing are not on its later pages
    assert set(older) - deleted <= set(seen)  # and every older plan still there is listed
    assert seen == sorted(seen, key=older.index)[::-1]  # newest first


def test_summaries_show_grid_objective_method_and_cost(database):
    with PlanStore(database, new_id=counting_ids(), clock=ticking_clock()) as store:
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


#: A trigger that makes the second insert of a plan fail inside the database itself.
REFUSE_REQUESTS = {
    "sqlite": (
        "CREATE TRIGGER refuse BEFORE INSERT ON plan_requests "
        "BEGIN SELECT RAISE(ABORT, 'injected failure'); END",
    ),
    "postgres": (
        "CREATE FUNCTION refuse() RETURNS trigger LANGUAGE plpgsql AS "
        "$$ BEGIN RAISE EXCEPTION 'injected failure'; END $$",
        "CREATE TRIGGER refuse BEFORE INSERT ON plan_requests "
        "FOR EACH ROW EXECUTE FUNCTION refuse()",
    ),
}
ALLOW_REQUESTS = {
    "sqlite": ("DROP TRIGGER refuse",),
    "postgres": ("DROP TRIGGER refuse ON plan_requests", "DROP FUNCTION refuse"),
}


def test_a_failure_between_the_two_inserts_leaves_no_half_plan(database, sql):
    backend = "postgres" if is_postgres(database) else "sqlite"
    with PlanStore(database) as store:
        kept = store.add(request(), document(1))
        for statement in REFUSE_REQUESTS[backend]:
            sql(statement)
        with pytest.raises(STORE_FAILURE, match="injected failure"):
            store.add(request(), document(2))
        assert store.count() == 1
        assert ids(store.page(10)) == [kept["id"]]
        for statement in ALLOW_REQUESTS[backend]:
            sql(statement)
        store.add(request(), document(3))  # and the store takes the next plan as usual
        assert store.count() == 2
    assert sql("SELECT count(*) FROM plan_requests") == [(2,)]


KILLED_SQLITE_WRITER = textwrap.dedent(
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

#: A writer that adds one plan; the test holds it inside the second insert and kills it there.
POSTGRES_WRITER = textwrap.dedent(
    """
    import json, sys
    from service.schemas import PlanRequest, paper_example
    from service.store import PlanStore

    store = PlanStore(sys.argv[1])
    store.add(PlanRequest.model_validate(paper_example()), json.loads(sys.argv[2]))
    print("the writer was not killed")
    """
)

#: The second insert of a plan waits for an advisory lock the test holds.
HOLD_REQUESTS = (
    "CREATE FUNCTION hold() RETURNS trigger LANGUAGE plpgsql AS "
    "$$ BEGIN PERFORM pg_advisory_lock(4242); RETURN NEW; END $$",
    "CREATE TRIGGER hold BEFORE INSERT ON plan_requests FOR EACH ROW EXECUTE FUNCTION hold()",
)


def wait_for(condition: Callable[[], bool], what: str, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


def kill_a_postgres_writer_mid_write(database: str, sql) -> subprocess.CompletedProcess:
    for statement in HOLD_REQUESTS:
        sql(statement)
    writer_url = f"{database}?application_name=killed-writer"
    with psycopg.connect(database, autocommit=True) as holder:
        holder.execute("SELECT pg_advisory_lock(4242)")
        writer = subprocess.Popen(
            [sys.executable, "-c", POSTGRES_WRITER, writer_url, json.dumps(document(2))],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        try:
            # The plans row is written, the transaction is open, the trigger waits: kill it.
            wait_for(
                lambda: sql(
                    "SELECT count(*) FROM pg_stat_activity WHERE "
                    "application_name = 'killed-writer' AND wait_event_type = 'Lock'"
                ) == [(1,)],
                "the writer to wait inside its second insert",
            )
            writer.send_signal(signal.SIGKILL)
            out, err = writer.communicate(timeout=30)
        finally:
            if writer.poll() is None:
                writer.kill()
                writer.wait()
        holder.execute("SELECT pg_advisory_unlock(4242)")
    # Its server process then finds the client gone and rolls the transaction back.
    wait_for(
        lambda: sql(
            "SELECT count(*) FROM pg_stat_activity WHERE application_name = 'killed-writer'"
        ) == [(0,)],
        "the killed writer's session to end",
    )
    return subprocess.CompletedProcess(writer.args, writer.returncode, out, err)


def test_a_writer_killed_mid_write_leaves_no_half_plan(database, sql):
    with PlanStore(database) as store:
        kept = store.add(request(), document(1))
    if is_postgres(database):
        done = kill_a_postgres_writer_mid_write(database, sql)
    else:
        done = subprocess.run(
            [sys.executable, "-c", KILLED_SQLITE_WRITER, database, json.dumps(document(2))],
            capture_output=True, text=True, check=False, timeout=60,
        )
        assert sql("PRAGMA integrity_check") == [("ok",)]
    assert done.returncode == -signal.SIGKILL, done.stdout + done.stderr
    assert sql("SELECT count(*) FROM plans") == [(1,)]
    assert sql("SELECT count(*) FROM plan_requests") == [(1,)]
    with PlanStore(database) as store:
        assert store.get(kept["id"]) == kept
        assert store.count() == 1


def test_threads_writing_at_once_store_every_plan_whole(store):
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


def test_opening_records_each_schema_step_once(database, sql):
    PlanStore(database).close()
    PlanStore(database).close()  # opening again migrates nothing
    versions = sql("SELECT version, description FROM schema_version ORDER BY version")
    assert versions == [(step.version, step.description) for step in MIGRATIONS]
    assert versions[-1][0] == SCHEMA_VERSION


def test_replicas_opening_a_new_store_at_once_all_open_it_and_migrate_it_once(database, sql):
    start = threading.Barrier(6)

    def open_and_add(n: int) -> str:
        start.wait()
        with PlanStore(database) as store:
            return store.add(request(), document(n))["id"]

    with ThreadPoolExecutor(6) as pool:
        added = list(pool.map(open_and_add, range(6)))
    assert sql("SELECT count(*) FROM schema_version") == [(len(MIGRATIONS),)]
    with PlanStore(database) as store:
        assert sorted(ids(store.page(10))) == sorted(added)


def test_a_store_written_by_a_newer_version_is_refused_naming_it(database, sql):
    PlanStore(database).close()
    sql(f"INSERT INTO schema_version (version, description) VALUES ({SCHEMA_VERSION + 1}, 'x')")
    shown = database.split("?")[0]
    with pytest.raises(StoreError, match=f"{shown}.*version {SCHEMA_VERSION + 1}"):
        PlanStore(database)


def test_a_sqlite_file_an_older_curveplan_marked_newer_is_refused(tmp_path):
    path = tmp_path / "plans.sqlite3"
    PlanStore(path).close()
    with sqlite3.connect(path) as connection:
        connection.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    with pytest.raises(StoreError, match=f"{path}.*version {SCHEMA_VERSION + 1}"):
        PlanStore(path)


def test_a_sqlite_file_from_before_the_schema_table_is_adopted_with_its_plans(tmp_path):
    path = tmp_path / "plans.sqlite3"
    with sqlite3.connect(path) as connection:  # as curveplan wrote it before schema_version
        for statement in MIGRATIONS[0].sqlite:
            connection.execute(statement)
        connection.execute(
            "INSERT INTO plans (id, created_at, summary, document) "
            "VALUES ('old', '2024-01-01T00:00:00Z', '{}', '{\"id\": \"old\"}')"
        )
        connection.execute("PRAGMA user_version = 1")
    with PlanStore(path) as store:
        assert store.get("old") == {"id": "old"}
    with sqlite3.connect(path) as connection:
        versions = connection.execute("SELECT version FROM schema_version").fetchall()
    assert versions == [(step.version,) for step in MIGRATIONS]  # 1 adopted, the rest applied


def test_a_store_of_the_previous_version_gains_the_batches_and_keeps_its_plans(database, sql):
    # The store as the curveplan before batches were stored wrote it: schema version 1.
    backend = "postgres" if is_postgres(database) else "sqlite"
    module = postgres_backend if backend == "postgres" else sqlite_backend
    sql(module._SCHEMA_VERSION_TABLE)
    for statement in getattr(MIGRATIONS[0], backend):
        sql(statement)
    sql(f"INSERT INTO schema_version (version, description) "
        f"VALUES (1, '{MIGRATIONS[0].description}')")
    sql("INSERT INTO plans (id, created_at, summary, document) "
        "VALUES ('old', '2024-01-01T00:00:00Z', '{}', '{\"id\": \"old\"}')")
    if backend == "sqlite":
        sql("PRAGMA user_version = 1")

    with PlanStore(database) as store:
        assert store.get("old") == {"id": "old"}
        assert store.count() == 1
        batch = store.create_batch(1, owner="replica-a")
        store.record_batch_lines(batch.id, [BatchLine(1, plan_id="old")])
        assert store.get_batch(batch.id).lines == (BatchLine(1, plan_id="old"),)
    versions = sql("SELECT version FROM schema_version ORDER BY version")
    assert versions == [(step.version,) for step in MIGRATIONS]


def test_the_sqlite_file_is_in_wal_mode(tmp_path):
    path = tmp_path / "plans.sqlite3"
    PlanStore(path).close()
    with sqlite3.connect(path) as connection:
        assert connection.execute("PRAGMA journal_mode").fetchone() == ("wal",)


def test_a_file_that_is_not_a_database_is_refused_naming_it(tmp_path):
    path = tmp_path / "plans.sqlite3"
    path.write_bytes(b"these are not the pages you are looking for" * 100)
    with pytest.raises(StoreError, match=str(path)):
        PlanStore(path)


def test_a_store_in_a_missing_folder_is_refused_naming_it(tmp_path):
    missing = tmp_path / "no" / "such" / "plans.sqlite3"
    with pytest.raises(StoreError, match=str(missing)):
        PlanStore(missing)


def test_a_sqlite_url_names_the_same_file_as_its_path(tmp_path):
    path = tmp_path / "plans.sqlite3"
    with PlanStore(f"sqlite:///{path}") as store:
        stored = store.add(request(), document())
    with PlanStore(path) as store:
        assert store.get(stored["id"]) == stored


def test_an_unreachable_postgres_server_is_refused_naming_it_but_not_its_password():
    url = f"postgresql://planner:hunter2@127.0.0.1:{free_port()}/plans"
    with pytest.raises(StoreError, match=r"postgresql://planner:\*\*\*@127\.0\.0\.1") as refused:
        PlanStore(url)
    assert "hunter2" not in str(refused.value)


def test_a_missing_postgres_database_is_refused_naming_it(postgres_url):
    missing = postgres_url.rsplit("/", 1)[0] + "/no_such_plans"
    with pytest.raises(StoreError, match=f"{missing}.*no_such_plans"):
        PlanStore(missing)


def test_a_document_holding_nan_or_infinity_is_refused_and_nothing_stored(store):
    for bad in (float("nan"), float("inf"), -float("inf")):
        broken = document() | {"curve": {"length_m": bad}}
        with pytest.raises(ValueError, match="JSON compliant"):
            store.add(request(), broken)
    assert store.count() == 0


def test_the_word_nan_inside_a_string_is_stored_as_it_is(store):
    stored = store.add(request(), document() | {"note": "NaN and Infinity are not JSON"})
    assert store.get(stored["id"])["note"] == "NaN and Infinity are not JSON"


def test_the_stored_json_text_is_the_stored_document(store):
    inserted = store.insert(request(), document(4) | {"label": "näive ✓ \u0000"})
    assert json.loads(inserted.json) == inserted.document
    assert store.get_json(inserted.document["id"]) == inserted.json
    request_text = store.get_request_json(inserted.document["id"])
    assert json.loads(request_text) == store.get_request(inserted.document["id"])
    assert store.get_json("nope") is None
    assert store.get_request_json("nope") is None


def test_a_closed_store_fails_as_the_service_answers_with_a_503(database):
    store = PlanStore(database)
    store.close()
    with pytest.raises(STORE_FAILURE):
        store.add(request(), document())
    with pytest.raises(STORE_FAILURE):
        store.page(5)


# Through the API: the same answers whichever backend CURVEPLAN_DATABASE chose.


def test_the_api_creates_reads_lists_and_deletes_plans_on_either_backend(make_client, database):
    client = make_client(database=database)
    created = [client.post("/plan", json=paper_example()) for _ in range(3)]
    assert [response.status_code for response in created] == [201] * 3
    plans = [response.json() for response in created]
    for plan in plans:
        assert client.get(f"/plans/{plan['id']}").json() == plan
        assert client.get(f"/plans/{plan['id']}/request").json()["grid"]["rows"] == 4

    first = client.get("/plans", params={"limit": 2}).json()
    assert [item["id"] for item in first["items"]] == [plans[2]["id"], plans[1]["id"]]
    assert first["total"] == 3
    assert first["items"][0]["created_at"] == plans[2]["created_at"]
    rest = client.get("/plans", params={"limit": 2, "cursor": first["next_cursor"]}).json()
    assert [item["id"] for item in rest["items"]] == [plans[0]["id"]]
    assert rest["next_cursor"] is None

    assert client.delete(f"/plans/{plans[1]['id']}").status_code == 204
    assert client.get(f"/plans/{plans[1]['id']}").status_code == 404
    assert client.get(f"/plans/{plans[1]['id']}/request").status_code == 404
    assert client.delete(f"/plans/{plans[1]['id']}").status_code == 404
    listed = client.get("/plans").json()
    assert [item["id"] for item in listed["items"]] == [plans[2]["id"], plans[0]["id"]]


def test_plans_outlive_the_app_on_either_backend(make_client, database):
    first = make_client(database=database)
    plan = first.post("/plan", json=paper_example()).json()
    first.__exit__(None, None, None)  # the app shuts down: the store closes
    second = make_client(database=database)
    assert second.get(f"/plans/{plan['id']}").json() == plan


def test_concurrent_creates_through_the_api_each_store_one_plan(make_client, database):
    client = make_client(database=database)
    with ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(lambda _: client.post("/plan", json=paper_example()), range(32)))
    assert [answer.status_code for answer in answers] == [201] * 32
    created = {answer.json()["id"] for answer in answers}
    listed, cursor = [], None
    while True:
        page = client.get("/plans", params={"limit": 10} | ({"cursor": cursor} if cursor else {}))
        listed += [item["id"] for item in page.json()["items"]]
        if (cursor := page.json()["next_cursor"]) is None:
            break
    assert len(listed) == 32
    assert set(listed) == created


def test_a_failing_store_is_a_503_asking_to_retry_on_either_backend(
    make_client, database, assert_problem
):
    client = make_client(database=database)
    client.app.state.store.close()  # as if the database had gone away
    response = client.post("/plan", json=paper_example())
    problem = assert_problem(response, 503)
    assert problem["type"] == "urn:curveplan:problem:store-unavailable"
    assert response.headers["retry-after"] == "1"
    assert_problem(client.get("/plans"), 503)


def test_a_bad_database_setting_is_refused_naming_the_variable(monkeypatch):
    from pydantic import ValidationError

    from service.settings import Settings

    for bad, reason in (
        ("mysql://planner@db/plans", "unknown store scheme 'mysql'"),
        ("postgresql://planner:hunter2@db:port/plans", "port"),
        ("   ", "empty"),
    ):
        monkeypatch.setenv("CURVEPLAN_DATABASE", bad)
        with pytest.raises(ValidationError, match=f"CURVEPLAN_DATABASE.*{reason}") as refused:
            Settings()
        assert "hunter2" not in str(refused.value)


def test_the_database_setting_keeps_sqlite_the_default_and_hides_a_password(monkeypatch):
    from service.settings import Settings

    assert Settings().database == "curveplan.sqlite3"
    monkeypatch.setenv("CURVEPLAN_DATABASE", "postgresql://planner:hunter2@db:5432/plans")
    settings = Settings()
    assert settings.database == "postgresql://planner:hunter2@db:5432/plans"
    assert "hunter2" not in repr(settings)



# Batches: their progress in the store, read alike by every replica and after a restart.


def test_a_batchs_outcomes_read_back_in_line_order_and_survive_reopening(database):
    with PlanStore(database, clock=ticking_clock()) as store:
        batch = store.create_batch(4, owner="replica-a")
        assert (batch.state, batch.total, batch.lines) == ("running", 4, ())
        store.record_batch_lines(batch.id, [BatchLine(3, plan_id="plan-3")])
        store.record_batch_lines(batch.id, [BatchLine(2, field="goal", reason="unreachable"),
                                            BatchLine(1, plan_id="plan-1")])
        store.finish_batch(batch.id)
    with PlanStore(database) as store:
        read = store.get_batch(batch.id)
    assert read.lines == (BatchLine(1, plan_id="plan-1"),
                          BatchLine(2, field="goal", reason="unreachable"),
                          BatchLine(3, plan_id="plan-3"))
    assert (read.state, read.total, read.failed, read.owner) == ("done", 4, 1, "replica-a")
    assert read.created_at == "2024-05-01T12:00:00Z"
    assert read.updated_at == "2024-05-01T12:00:03Z"  # three writes after its creation


def test_a_line_recorded_twice_keeps_its_first_outcome(store):
    batch = store.create_batch(1, owner="replica-a")
    store.record_batch_lines(batch.id, [BatchLine(1, plan_id="first")])
    store.record_batch_lines(batch.id, [BatchLine(1, plan_id="second")])
    assert store.get_batch(batch.id).lines == (BatchLine(1, plan_id="first"),)


def test_an_unknown_batch_reads_as_none(store):
    assert store.get_batch("no-such-batch") is None


def test_the_heartbeat_moves_only_the_running_batches_named(database):
    with PlanStore(database, clock=ticking_clock()) as store:
        running, other, finished = (store.create_batch(1, owner="a") for _ in range(3))
        store.finish_batch(finished.id)  # at 12:00:03
        assert store.heartbeat_batches([running.id, finished.id]) == 1  # at 12:00:04
        assert store.heartbeat_batches([]) == 0
        assert store.get_batch(running.id).updated_at == "2024-05-01T12:00:04Z"
        assert store.get_batch(other.id).updated_at == "2024-05-01T12:00:01Z"
        assert store.get_batch(finished.id).updated_at == "2024-05-01T12:00:03Z"


def test_a_batchs_status_outlives_the_app_on_either_backend(make_client, database):
    first = make_client(database=database)
    accepted = first.post("/batches", json=[paper_example(),
                                             paper_example() | {"blocked": [2, 5]}]).json()
    deadline = time.monotonic() + 60
    while (status := first.get(accepted["status"]).json())["state"] != "done":
        assert time.monotonic() < deadline, status
        time.sleep(0.02)
    first.__exit__(None, None, None)  # the app shuts down: the store closes
    second = make_client(database=database)
    assert second.get(accepted["status"]).json() == status
    assert (status["done"], status["failed"], [p["line"] for p in status["plans"]]) == (2, 1, [1])
    assert second.get(f"/plans/{status['plans'][0]['id']}").status_code == 200
