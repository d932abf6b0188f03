"""The memory budget of a job (issue 11): a job whose estimated memory exceeds
server.job_memory_budget_bytes is refused before it starts with a 422 that names the field, the
estimate and the budget, and changes nothing."""

from conftest import assert_problem, random_spec
from test_errors import counts


def test_identification_over_the_default_budget_422(lab):
    # Inside the parser's limits, but 11 GiB of recording and post-processing (it grew the
    # process past 8 GB before this check).
    before = counts(lab)
    r = lab.post("/api/v1/identifications", {"blocks": 64, "block_duration_s": 120},
                 role="operator")
    p = assert_problem(r, 422, "validation", field="/blocks")
    assert "server.job_memory_budget_bytes = 1.00 GiB" in p["detail"], p
    assert "64 blocks of 120 s" in p["detail"] and "GiB" in p["detail"], p
    assert counts(lab) == before
    assert lab.get("/api/v1/table").json()["state"] == "idle"


def test_budget_follows_the_config(make_server):
    s = make_server(config={"server": {"job_memory_budget_bytes": 64 << 20}})
    before = counts(s)
    # 4 x 5 s fits 64 MiB; 16 x 20 s (about 0.5 GiB) does not.
    assert_problem(s.post("/api/v1/identifications", {"blocks": 16, "block_duration_s": 20},
                          role="operator"), 422, "validation", field="/blocks")
    # A spec no run could play under the budget is refused at creation, naming the reference.
    p = assert_problem(s.post("/api/v1/specs", random_spec(duration_s=60.0), role="operator"),
                       422, "validation", field="/reference")
    assert "needs an estimated" in p["detail"] and "= 64 MiB" in p["detail"], p
    assert counts(s) == before
    # Below it, the same kinds of job are accepted and run.
    s.identify()
    spec = s.create_spec(random_spec(duration_s=2.0))
    assert s.run(spec["id"])["status"] == "completed"

