// Live view: table state, current job, scrolling reference/measured/error plots from the
// telemetry WebSocket, running RMS error against the spec's threshold, loop figures, events.
import { get, post, hasRole, telemetryUrl, fmt, esc, when } from "./api.js";
import { viewRoot } from "./api.js";
import { linePlot, destroy, COLORS } from "./plots.js";

const WINDOW_S = 10;        // scrolling window of the time plots
const RMS_WINDOW_S = 60;    // history of the running RMS plot
const DRAW_HZ = 25;

export const liveStats = { frames: 0, samples: 0, dropped: 0, draws: 0, lastRms: null, events: [], connected: false,
  lastFrame: null };

function flatten(obj, prefix = "", out = []) {
  for (const [k, v] of Object.entries(obj || {})) {
    const key = prefix ? `${prefix}.${k}` : k;
    if (v && typeof v === "object" && !Array.isArray(v)) flatten(v, key, out);
    else out.push([key, v]);
  }
  return out;
}

export function mountLive(main) {
  main = viewRoot(main); // a detached root stays valid for late async updates
  main.innerHTML = `
  <div class="grid">
    <div class="card stat"><div class="label">Table</div><div class="value" id="live-state">–</div>
      <div class="muted" id="live-plant"></div></div>
    <div class="card stat"><div class="label">Current job</div><div class="value" id="live-job">none</div>
      <div class="progress"><div id="live-progress"></div></div>
      <button class="danger" id="live-abort" hidden>Abort</button></div>
    <div class="card stat"><div class="label">Running RMS error</div>
      <div class="value"><span id="live-rms">–</span> <span class="muted" style="font-size:13px">m/s²</span></div>
      <div class="muted" id="live-thr">no threshold</div>
      <div class="rms-bar" id="live-rmsbar"><div class="fill"></div><div class="thr" style="left:66%"></div></div></div>
    <div class="card stat"><div class="label">Telemetry</div><div class="value" id="live-conn">connecting…</div>
      <div class="row muted"><span id="live-counts">0 frames</span>
        <label>rate <select id="live-rate"><option>100</option><option selected>200</option><option>500</option><option>1000</option></select> Hz</label></div></div>
  </div>
  <div class="card" id="live-fault" hidden><h3 class="state-fault">Fault</h3><div id="live-fault-text"></div>
    <button class="danger" id="live-reset" hidden>Reset table</button></div>
  <div class="card"><h3>Acceleration: reference vs measured</h3><div class="plot" id="plot-acc"></div>
    <h3>Error a_ref − a</h3><div class="plot" id="plot-err"></div>
    <h3>Running RMS error vs acceptance threshold</h3><div class="plot" id="plot-rms"></div></div>
  <div class="grid">
    <div class="card"><h3>Events</h3><div class="events" id="live-events"><div class="muted">none yet</div></div></div>
    <div class="card"><h3>Loop figures</h3><dl class="kv" id="live-loop"></dl>
      <div class="muted">approved identification: <span id="live-approved">–</span></div></div>
  </div>`;

  const $ = (id) => main.querySelector("#" + id);
  let ws = null, stopped = false, retry = null, pollTimer = null, drawPending = false, lastDraw = 0;
  let rate = Number($("live-rate").value);
  let buf = { t: [], aref: [], a: [], err: [] };
  let rmsBuf = { t: [], rms: [] };
  let liveJob = null;
  let jobKey = null, threshold = null, thresholdFor = null, startWall = performance.now();

  const accPlot = linePlot($("plot-acc"), [{ label: "a_ref", stroke: COLORS.ref, width: 3 }, { label: "a", stroke: COLORS.meas, width: 1 }],
    [[], [], []], { xLabel: "t (s)", yLabel: "m/s²", sync: "live" });
  const errPlot = linePlot($("plot-err"), [{ label: "error", stroke: COLORS.err }], [[], []],
    { xLabel: "t (s)", yLabel: "m/s²", sync: "live", height: 160 });
  const rmsPlot = linePlot($("plot-rms"), [{ label: "running RMS", stroke: COLORS.rms, width: 1.5 },
    { label: "threshold", stroke: COLORS.thr, dash: [6, 4] }], [[], [], []],
  { xLabel: "wall time (s)", yLabel: "m/s²", height: 160 });

  function resetBuffers() {
    buf = { t: [], aref: [], a: [], err: [] };
  }

  function scheduleDraw() {
    if (drawPending) return;
    drawPending = true;
    const wait = Math.max(0, 1000 / DRAW_HZ - (performance.now() - lastDraw));
    setTimeout(() => requestAnimationFrame(draw), wait);
  }

  function draw() {
    drawPending = false;
    if (stopped) return;
    lastDraw = performance.now();
    accPlot.setData([buf.t, buf.aref, buf.a]);
    errPlot.setData([buf.t, buf.err]);
    const thr = rmsBuf.t.map(() => threshold);
    rmsPlot.setData([rmsBuf.t, rmsBuf.rms, thr]);
    liveStats.draws++;
    liveStats.pointsDrawn = buf.t.length;
  }

  async function thresholdOf(job) {
    const key = job ? `${job.type}:${job.id}` : null;
    if (key === thresholdFor) return;
    thresholdFor = key;
    threshold = null;
    $("live-thr").textContent = "no threshold";
    if (!job || job.type !== "run") return;
    try {
      const run = await get(`/api/v1/runs/${job.id}`);
      const spec = await get(`/api/v1/specs/${run.spec_id}`);
      const acc = (spec.spec || {}).acceptance || {};
      threshold = acc.accel_error_rms_m_s2 ?? null;
      $("live-thr").textContent = threshold === null ? "no threshold" :
        `acceptance ${fmt(threshold)} m/s² · spec ${esc(spec.name)}`;
    } catch (e) { $("live-thr").textContent = `threshold unknown (${e.message})`; }
  }

  function showRms(rms) {
    liveStats.lastRms = rms;
    $("live-rms").textContent = fmt(rms);
    const bar = $("live-rmsbar");
    const full = Math.max(threshold ? threshold * 1.5 : 1, rms || 0);
    bar.querySelector(".fill").style.width = `${Math.min(100, (100 * (rms || 0)) / full)}%`;
    bar.querySelector(".thr").style.left = threshold ? `${(100 * threshold) / full}%` : "200%";
    bar.classList.toggle("over", threshold !== null && rms > threshold);
  }

  function onFrame(m) {
    liveStats.frames++;
    liveStats.lastFrame = { seq: m.seq, t0_s: m.t0_s, n: (m.samples?.a || []).length, job: m.job };
    if (m.dropped) liveStats.dropped += m.dropped; // frames lost since the previous one
    const s = m.samples || {};
    const n = (s.a || []).length;
    const key = m.job ? `${m.job.type}:${m.job.id}` : "idle";
    if (key !== jobKey) { jobKey = key; resetBuffers(); thresholdOf(m.job); }
    const t0 = m.t0_s || 0, dt = m.dt_s || 1 / rate;
    if (buf.t.length && t0 < buf.t[buf.t.length - 1] - 1e-9) resetBuffers(); // time base restarted
    for (let k = 0; k < n; k++) {
      buf.t.push(t0 + k * dt);
      buf.aref.push(s.aref ? s.aref[k] : null);
      buf.a.push(s.a[k]);
      buf.err.push(s.err ? s.err[k] : s.aref ? s.aref[k] - s.a[k] : null); // err = aref − a
    }
    liveStats.samples += n;
    if (buf.t.length) {
      const tmin = buf.t[buf.t.length - 1] - WINDOW_S;
      let cut = 0;
      while (cut < buf.t.length && buf.t[cut] < tmin) cut++;
      if (cut) for (const k of Object.keys(buf)) buf[k].splice(0, cut);
    }
    if (m.rms_error_m_s2 !== undefined && m.rms_error_m_s2 !== null) {
      const tw = (performance.now() - startWall) / 1000;
      rmsBuf.t.push(tw);
      rmsBuf.rms.push(m.rms_error_m_s2);
      while (rmsBuf.t.length && rmsBuf.t[0] < tw - RMS_WINDOW_S) { rmsBuf.t.shift(); rmsBuf.rms.shift(); }
      showRms(m.rms_error_m_s2);
    }
    if (m.state) setState(m.state);
    $("live-counts").textContent = `${liveStats.frames} frames · ${liveStats.dropped} dropped`;
    scheduleDraw();
  }

  function setState(state) {
    const el = $("live-state");
    el.textContent = state;
    el.className = `value state-${state}`;
  }

  function logEvent(m, record = true) {
    const box = $("live-events");
    if (!box.dataset.used) { box.innerHTML = ""; box.dataset.used = "1"; }
    if (record) liveStats.events.push(m);
    const div = document.createElement("div");
    const job = m.job ? `${m.job.type} ${m.job.id}` : "";
    div.className = m.event === "interlock_trip" ? "trip" : m.event;
    m.received = m.received || new Date().toLocaleTimeString();
    div.textContent = `${m.received}  ${m.event}  ${job}` +
      (m.reason ? `  ${m.reason}` : "") + (m.detail ? ` — ${m.detail}` : "") +
      (m.t_s !== undefined && m.t_s !== null ? `  (t=${fmt(m.t_s)} s)` : "");
    box.prepend(div);
    while (box.childElementCount > 200) box.lastChild.remove();
  }

  function connect() {
    if (stopped) return;
    $("live-conn").textContent = "connecting…";
    ws = new WebSocket(telemetryUrl(rate));
    ws.onopen = () => { liveStats.connected = true; $("live-conn").textContent = "connected"; };
    ws.onmessage = (ev) => {
      let m;
      try { m = JSON.parse(ev.data); } catch { return; }
      if (m.type === "frame") onFrame(m);
      else if (m.type === "hello") { $("live-conn").textContent = `connected · ${m.frame_rate_hz} frames/s · ${m.rate_hz} Hz`; }
      else if (m.type === "state") { setState(m.state); poll(); }
      else if (m.type === "event") { logEvent(m); poll(); }
    };
    ws.onclose = () => {
      liveStats.connected = false;
      if (stopped) return;
      $("live-conn").textContent = "disconnected — retrying";
      retry = setTimeout(connect, 2000);
    };
    ws.onerror = () => { /* onclose follows */ };
  }

  async function poll() {
    try {
      const t = await get("/api/v1/table");
      setState(t.state);
      $("live-plant").textContent = `${t.plant || ""} · pace ${t.pace || "?"}`;
      const j = t.current_job;
      $("live-job").innerHTML = j ? `<a href="#/${j.type === "run" ? "runs" : "identifications"}/${j.id}">${esc(j.type)} ${j.id}</a>` : "none";
      $("live-progress").style.width = `${j ? Math.round(100 * (j.progress || 0)) : 0}%`;
      if (j) thresholdOf(j);
      liveJob = j;
      $("live-abort").hidden = !(j && hasRole("operator"));
      $("live-approved").innerHTML = t.approved_identification_id ?
        `<a href="#/identifications/${t.approved_identification_id}">${t.approved_identification_id}</a>` : "none";
      const loop = flatten(t.loop).slice(0, 24);
      $("live-loop").innerHTML = loop.length ? loop.map(([k, v]) => `<dt>${esc(k)}</dt><dd>${esc(fmt(v))}</dd>`).join("")
        : `<dt>–</dt><dd class="muted">no figures</dd>`;
      const f = t.fault;
      $("live-fault").hidden = !f && t.state !== "fault";
      if (f || t.state === "fault") {
        $("live-fault-text").textContent = f ? `${f.reason}: ${f.detail || ""} (${when(f.at)})` : "fault";
        $("live-reset").hidden = !hasRole("operator");
      }
    } catch (e) {
      $("live-plant").textContent = `table: ${e.message}`;
    }
  }

  $("live-rate").onchange = () => {
    rate = Number($("live-rate").value);
    resetBuffers();
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify({ rate_hz: rate }));
  };
  // Abort of the current job (operator and above): the server stops the table safely.
  $("live-abort").onclick = async () => {
    const j = liveJob;
    if (!j) return;
    const kind = j.type === "run" ? "runs" : "identifications";
    if (!confirm(`Abort ${j.type} ${j.id}? The table is brought to rest and the job ends aborted.`)) return;
    try { await post(`/api/v1/${kind}/${j.id}/abort`); poll(); }
    catch (e) { $("live-plant").textContent = `abort: ${e.message}`; }
  };
  $("live-reset").onclick = async () => {
    try { await post("/api/v1/table/reset"); poll(); } catch (e) { alert(e.message); }
  };

  // events seen before this view was (re)opened, oldest first so the newest ends on top
  liveStats.events.slice(-200).forEach((m) => logEvent(m, false));
  connect();
  poll();
  pollTimer = setInterval(poll, 1000);

  return () => {
    stopped = true;
    clearInterval(pollTimer);
    clearTimeout(retry);
    if (ws) ws.close();
    [accPlot, errPlot, rmsPlot].forEach(destroy);
  };
}
