"""Two servers, two tables, one PostgreSQL archive (issue 16): jobs on both at once, listings of
this table by default and of the fleet on request, another table's records read-only, one live
server per table name, and recovery of only the killed server's jobs.

Needs the scratch PostgreSQL that scripts/test starts (SHAKELAB_TEST_PG_URL, PGPASSFILE); each
test gets a schema of its own."""

import os
import shutil
import subprocess
import threading
import time
import uuid

import pytest

from conftest import Server, binary, random_spec

PG_URL = os.environ.get("SHAKELAB_TEST_PG_URL", "")
pytestmark = pytest.mark.skipif(not PG_URL or not shutil.which("psql"),
                                reason="no scratch PostgreSQL (scripts/test starts one)")


def psql(sql):
    subprocess.run(["psql", "-X", "-q", "-v", "ON_ERROR_STOP=1", PG_URL, "-c", sql], check=True)


@pytest.fixture
def archive_url():
    schema = "it_" + uuid.uuid4().hex[:12]
    psql(f"CREATE SCHEMA {schema}")
    yield f"{PG_URL}?options=-csearch_path%3D{schema}"
    psql(f"DROP SCHEMA {schema} CASCADE")


class TableServer(Server):
    """A server of table `name` on the shared archive; tokens are the lab's, shared by all."""

    def __init__(self, data_dir, url, name, tokens):
        super().__init__(data_dir, config={"server": {"archive": url, "data_dir": str(data_dir)},
                                           "table": {"name": name}})
        self.name = name
        self.tokens = tokens

    def start(self, timeout_s=30.0):
        token_file = self.data_dir / "engineer.token"
        if "engineer" not in self.tokens and token_file.exists():
            token_file.unlink()
        saved = dict(self.tokens)
        if "engineer" not in saved:
            super().start(timeout_s)  # the archive's first server creates the engineer token
        else:
            # Later servers find tokens in the archive and create none: reuse the lab's.
            token_file.write_text(saved["engineer"] + "\n")
            super().start(timeout_s)
        self.tokens.update({k: v for k, v in saved.items()})
        self.tokens.setdefault("engineer", token_file.read_text().strip())
        return self

    def token(self, role):
        if role not in self.tokens:
            out = subprocess.run([str(binary()), "token", "create", "--role", role, "--name",
                                  f"test-{role}", "--config", str(self.config_file)],
                                 check=True, capture_output=True, text=True)
            self.tokens[role] = out.stdout.strip().splitlines()[-1]
        return self.tokens[role]


@pytest.fixture
def fleet(tmp_path, archive_url):
    tokens = {}
    servers = []

    def make(name, subdir=None):
        s = TableServer(tmp_path / (subdir or name), archive_url, name, tokens)
        servers.append(s)
        return s

    yield make
    for s in servers:
        s.stop()


def in_parallel(*fns):
    out = [None] * len(fns)
    errors = []

    def call(i, f):
        try:
            out[i] = f()
        except BaseException as e:  # noqa: BLE001 - re-raised below
            errors.append(e)

    threads = [threading.Thread(target=call, args=(i, f)) for i, f in enumerate(fns)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return out


def test_two_tables_share_one_archive(fleet):
    east = fleet("east").start()
    west = fleet("west").start()
    assert east.get("/api/v1/table").json()["table_name"] == "east"

    # Identify, approve and run on both tables at once.
    ie, iw = in_parallel(east.identify, west.identify)
    se = east.create_spec(random_spec(name="east-spec"))
    sw = west.create_spec(random_spec(name="west-spec", seed=2))
    re, rw = in_parallel(lambda: east.run(se["id"]), lambda: west.run(sw["id"]))
    assert re["status"] == "completed" and rw["status"] == "completed"
    assert re["table_name"] == "east" and rw["table_name"] == "west"
    assert re["id"] != rw["id"]

    # Listings: this table by default, the fleet with ?table=*, one table by name.
    for path, own_e, own_w in (("/api/v1/runs", re, rw), ("/api/v1/specs", se, sw),
                               ("/api/v1/identifications", ie, iw)):
        mine = east.get(path).json()
        assert [x["id"] for x in mine["items"]] == [own_e["id"]], path
        assert mine["total"] == 1
        every = east.get(path + "?table=*").json()
        assert {x["id"] for x in every["items"]} == {own_e["id"], own_w["id"]}, path
        assert every["total"] == 2
        theirs = east.get(path + "?table=west").json()
        assert [x["id"] for x in theirs["items"]] == [own_w["id"]], path
        assert all(x["table_name"] == "west" for x in theirs["items"])
    assert east.get("/api/v1/runs?table=bad%20name").status_code == 400

    # Another table's records: readable, not writable.
    assert east.get(f"/api/v1/runs/{rw['id']}").json()["table_name"] == "west"
    assert east.get(f"/api/v1/runs/{rw['id']}/signals?names=a").status_code == 200
    for method, path, body in (
            ("POST", f"/api/v1/identifications/{iw['id']}/approve", None),
            ("DELETE", f"/api/v1/specs/{sw['id']}", None),
            ("DELETE", f"/api/v1/runs/{rw['id']}", None),
            ("POST", "/api/v1/runs", {"spec_id": sw["id"]})):
        r = east.request(method, path, json=body)
        assert r.status_code == 409, (method, path, r.text)
        assert "west" in r.json()["detail"], r.text
    assert west.get(f"/api/v1/runs/{rw['id']}/signals?names=a").status_code == 200

    # A second live server under a name in use is refused at start-up.
    twin = fleet("east", subdir="east-twin")
    with pytest.raises(RuntimeError, match="already served"):
        twin.start(timeout_s=15)


def test_killing_one_server_recovers_only_its_jobs(fleet):
    east = fleet("east").start()
    west = fleet("west").start()
    in_parallel(east.identify, west.identify)
    se = east.create_spec(random_spec(name="e", duration_s=2.0))
    sw = west.create_spec(random_spec(name="w", duration_s=30.0))
    done = east.run(se["id"])
    # West runs at wall-clock pace, so that it is still running when its server dies.
    running = west.run(sw["id"], wait=False, pace="realtime")
    west.wait_status(f"/api/v1/runs/{running['id']}", {"running"})
    east_running = east.run(se["id"], wait=False, pace="realtime")
    east.wait_status(f"/api/v1/runs/{east_running['id']}", {"running"})
    west.crash()

    # East keeps serving; west's run is still marked running in the archive.
    assert east.get(f"/api/v1/runs/{running['id']}").json()["status"] == "running"
    west.start()
    recovered = west.get(f"/api/v1/runs/{running['id']}").json()
    assert recovered["status"] == "interrupted"
    # East's jobs were not touched by west's recovery.
    assert east.get(f"/api/v1/runs/{done['id']}").json()["status"] == "completed"
    assert east.wait_status(f"/api/v1/runs/{east_running['id']}",
                            {"completed", "aborted"})["status"] == "completed"


def test_tokens_are_the_archives_and_a_joining_server_says_how_to_get_one(fleet, archive_url,
                                                                          tmp_path):
    east = fleet("east").start()
    # West's controller PC has no token file: west creates none (the archive has tokens) and
    # its log names the command that makes one.
    west = TableServer(tmp_path / "west-pc", archive_url, "west", {})
    west.data_dir.mkdir(parents=True, exist_ok=True)
    port_file = west.data_dir / "port"
    log = west.data_dir / "server.log"
    proc = subprocess.Popen([str(binary()), "serve", "--port", "0", "--port-file", str(port_file),
                             "--config", str(west.config_file), "--log-level", "info"],
                            stdout=open(log, "wb"), stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 30
        while "listening" not in (log.read_text() if log.exists() else "") \
                and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.1)
        text = log.read_text()
        assert "shakelab token create --role engineer --name NAME --archive " + archive_url in text
        assert not (west.data_dir / "engineer.token").exists()
        west.port = int(port_file.read_text())
        # The token made that way works on both tables; so does east's first-start token.
        out = subprocess.run([str(binary()), "token", "create", "--role", "operator", "--name",
                              "west-operator", "--archive", archive_url, "--table-name", "west"],
                             check=True, capture_output=True, text=True)
        token = out.stdout.strip().splitlines()[-1]
        assert "valid on every table" in out.stderr
        for server in (east, west):
            r = server.request("GET", "/api/v1/whoami", token=token)
            assert r.json() == {"name": "west-operator", "role": "operator"}, r.text
        assert west.request("GET", "/api/v1/whoami", token=east.token("engineer")).status_code == 200
        tables = east.get("/api/v1/tables").json()
        assert tables["this_table"] == "east"
        assert [(t["name"], t["this_server"]) for t in tables["items"]] == [("east", True)]
    finally:
        proc.terminate()
        proc.wait(timeout=15)
