// ShakeLab monitor: sign-in with a token kept in sessionStorage, hash routing between views.
import { session, get, ProblemError, esc, fleet } from "./api.js";
import { mountLive, liveStats } from "./live.js";
import { mountRuns, mountRun } from "./runs.js";
import { mountIdentifications, mountIdentification } from "./identifications.js";
import { mountSpecs } from "./specs.js";

// Read-only hook for the browser test and for debugging from the console.
window.__shakelab = { live: liveStats, view: null };

const main = document.getElementById("main");
let unmount = null;

async function whoami() {
  try {
    return await get("/api/v1/whoami");
  } catch (e) {
    if (e instanceof ProblemError && (e.status === 401 || e.status === 403)) throw e;
    // A server without /whoami still tells a valid token by answering /table.
    await get("/api/v1/table");
    return { name: "?", role: "viewer" };
  }
}

async function signIn(token) {
  session.token = token;
  try {
    session.who = await whoami();
    fleet.own = (await get("/api/v1/table")).table_name || null;
  } catch (e) {
    session.token = null;
    session.who = null;
    throw e;
  }
}

function showLogin(message = "") {
  document.getElementById("login").hidden = false;
  main.hidden = true;
  document.getElementById("nav").hidden = true;
  document.getElementById("login-error").textContent = message;
  document.getElementById("who").innerHTML = "";
  document.getElementById("table-name").textContent = "";
  document.getElementById("token-input").focus();
}

function showApp() {
  document.getElementById("login").hidden = true;
  main.hidden = false;
  document.getElementById("nav").hidden = false;
  const w = session.who || {};
  document.getElementById("table-name").textContent = fleet.own ? `table ${fleet.own}` : "";
  document.title = fleet.own ? `ShakeLab · ${fleet.own}` : "ShakeLab monitor";
  document.getElementById("who").innerHTML =
    `<span id="who-name">${esc(w.name)}</span> <span class="pill" id="who-role">${esc(w.role)}</span> <button id="sign-out">sign out</button>`;
  document.getElementById("sign-out").onclick = () => { session.token = null; session.who = null; route(); };
  route();
}

function route() {
  if (unmount) { unmount(); unmount = null; }
  if (!session.token || !session.who) return showLogin();
  const parts = (location.hash.replace(/^#\/?/, "") || "live").split("/");
  const [view, id] = parts;
  for (const a of document.querySelectorAll("nav a")) a.classList.toggle("active", a.dataset.view === view);
  window.__shakelab.view = view + (id ? `/${id}` : "");
  main.innerHTML = "";
  if (view === "runs" && id) unmount = mountRun(main, Number(id));
  else if (view === "runs") unmount = mountRuns(main);
  else if (view === "identifications" && id) unmount = mountIdentification(main, Number(id));
  else if (view === "identifications") unmount = mountIdentifications(main);
  else if (view === "specs") unmount = mountSpecs(main);
  else unmount = mountLive(main);
}

document.getElementById("login-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const token = document.getElementById("token-input").value.trim();
  try {
    await signIn(token);
    document.getElementById("token-input").value = "";
    showApp();
  } catch (e) {
    showLogin(e.status === 401 ? "That token is not valid." : e.message);
  }
});
window.addEventListener("hashchange", () => { if (session.who) route(); });

(async () => {
  try {
    const h = await get("/api/v1/health");
    document.getElementById("footer").textContent = `ShakeLab ${h.version} · plant ${h.plant}`;
  } catch (e) {
    document.getElementById("footer").textContent = `server unreachable: ${e.message}`;
  }
  if (session.token) {
    try { await signIn(session.token); return showApp(); } catch { /* fall through to login */ }
  }
  showLogin();
})();
