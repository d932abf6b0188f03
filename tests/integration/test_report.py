"""GET /api/v1/runs/{id}/report (issue 15): one self-contained HTML page with the test
conditions, the server's own verdict and the plots; names are shown as text; runs without
spectral criteria, aborted runs, deleted signals and unknown ids are answered as the other run
routes answer them."""

import re

from conftest import assert_problem, random_spec

HOSTILE = "<script>alert('x')</script> & \"quoted\" <img src=http://evil.example/x.png>"


def spectral_spec(name):
    s = random_spec(name=name, duration_s=4.0, peak=5.0, band=(1.0, 40.0))
    s["acceptance"]["response_spectrum"] = {"damping_ratio": 0.05, "band_hz": [2, 30],
                                            "lower_tolerance": -0.1, "upper_tolerance": 0.3,
                                            "required": "reference"}
    s["acceptance"]["psd"] = {"band_hz": [2, 30], "tolerance_db": 3, "resolution_hz": 1.0}
    return s


def report(lab, run_id, role="viewer"):
    r = lab.get(f"/api/v1/runs/{run_id}/report", role=role)
    assert r.status_code == 200, r.text
    assert r.headers["Content-Type"] == "text/html; charset=utf-8"
    assert "default-src 'none'" in r.headers["Content-Security-Policy"]
    return r.text


def plots(html):
    return set(re.findall(r'<svg [^>]*class="plot" id="([\w-]+)"', html))


def test_report_of_a_run_with_spectral_criteria_escapes_its_name(lab):
    spec = lab.create_spec(spectral_spec(HOSTILE))
    run = lab.run(spec["id"], level_db=-3)
    assert run["status"] == "completed", run
    html = report(lab, run["id"])
    # The name is text: no element or attribute of it reaches the page, and nothing is loaded.
    assert "<script" not in html.lower() and "<img" not in html.lower()
    assert "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;quoted&quot;" in html
    assert not re.search(r"<[a-z][^<>]*\s(src|href|xlink:href)\s*=", html, re.I)
    assert "<link" not in html and "@import" not in html and "url(http" not in html
    assert plots(html) == {"plot-accel", "plot-error-time", "plot-displacement", "plot-trs",
                           "plot-psd", "plot-error"}
    # Every plot draws data: a series path with points in each.
    for pid in plots(html):
        svg = html[html.index(f'id="{pid}"'):]
        svg = svg[:svg.index("</svg>")]
        counts = [int(n) for n in re.findall(r'class="series" data-points="(\d+)"', svg)]
        assert counts and min(counts) > 10, (pid, counts)
    # The verdict is the server's own, with the run view's reasons.
    m = run["metrics"]
    word = "PASS" if m["acceptance_passed"] else "FAIL"
    assert f'id="verdict-word">{word}<' in html
    for reason in m["acceptance"]["reasons"]:
        assert reason.replace("'", "&#39;") in html
    # The conditions: level, identification and estimator, controller gains, simulation.
    assert "-3 dB" in html and f"id {run['identification_id']}" in html and "estimator h1" in html
    assert "kd 1, kv 0.5" in html.replace("ka 0.25, ", "")
    assert "noise false, seed 1" in html


def test_report_without_spectral_criteria_says_so(lab):
    spec = lab.create_spec(random_spec(name="plain report", duration_s=2.0))
    run = lab.run(spec["id"])
    html = report(lab, run["id"])
    assert "the spec has no response-spectrum criterion" in html
    assert "the spec has no PSD criterion" in html
    assert plots(html) == {"plot-accel", "plot-error-time", "plot-displacement", "plot-error"}


def test_report_of_an_aborted_run_never_passes(lab):
    # An abort threshold the loop cannot meet: the rms-error interlock stops the run.
    s = random_spec(name="aborted report", duration_s=4.0, acceptance=1e-4, abort=1e-4)
    run = lab.run(lab.create_spec(s)["id"])
    assert run["status"] == "aborted", run
    assert lab.post("/api/v1/table/reset", role="operator").status_code == 200  # the trip's fault
    html = report(lab, run["id"])
    assert 'id="verdict-word">INCOMPLETE<' in html
    assert run["abort_reason"] in html
    for reason in run["metrics"]["acceptance"]["reasons"]:
        assert reason.replace("'", "&#39;") in html
    assert "the recording includes the stop" in html


def test_report_of_deleted_signals_is_gone_and_unknown_ids_are_not_found(lab):
    spec = lab.create_spec(random_spec(name="deleted report", duration_s=2.0))
    run = lab.run(spec["id"])
    assert lab.delete(f"/api/v1/runs/{run['id']}", role="engineer").status_code == 204
    assert_problem(lab.get(f"/api/v1/runs/{run['id']}/report"), 410, "gone")
    assert_problem(lab.get("/api/v1/runs/987654/report"), 404, "not-found")
    assert_problem(lab.get("/api/v1/runs/0/report"), 404, "not-found")
    assert lab.request("GET", f"/api/v1/runs/{run['id']}/report", token="").status_code == 401
    assert_problem(lab.get(f"/api/v1/runs/{run['id']}/report?x=1"), 422, "validation", "query.x")
