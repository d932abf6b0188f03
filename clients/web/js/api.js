// REST access to the ShakeLab API v1 (api/CONTRACT.md) with the session's bearer token.
const KEY = "shakelab.token";

export const session = {
  get token() { return sessionStorage.getItem(KEY); },
  set token(t) { if (t) sessionStorage.setItem(KEY, t); else sessionStorage.removeItem(KEY); },
  who: null, // {name, role} from /api/v1/whoami
};

export class ProblemError extends Error {
  constructor(status, problem) {
    const p = problem || {};
    super(`${status} ${p.title || ""}${p.detail ? ": " + p.detail : ""}`);
    this.status = status;
    this.problem = p;
  }
}

export async function api(method, path, body) {
  const headers = { Accept: "application/json" };
  if (session.token) headers.Authorization = `Bearer ${session.token}`;
  if (body !== undefined) headers["Content-Type"] = "application/json";
  const res = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  if (res.status === 204) return null;
  const text = await res.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch { data = { detail: text.slice(0, 300) }; }
  if (!res.ok) throw new ProblemError(res.status, data);
  return data;
}

export const get = (p) => api("GET", p);

// The fleet: several tables (servers) may share one archive. `own` is this server's table
// (GET /api/v1/table); `selected` the listings' choice: "" this table, "*" all, or a name.
// Records of another table are shown read-only (the server would answer 409).
export const fleet = {
  own: null,
  get selected() { return sessionStorage.getItem("shakelab.table") || ""; },
  set selected(v) { if (v) sessionStorage.setItem("shakelab.table", v); else sessionStorage.removeItem("shakelab.table"); },
};
export const isForeign = (rec) => !!(rec && rec.table_name && fleet.own && rec.table_name !== fleet.own);
export const tableQuery = () => (fleet.selected ? `&table=${encodeURIComponent(fleet.selected)}` : "");

/** Fills a <select> with "this table", "all tables" and every other table of the archive;
 *  onChange runs after the choice is stored. The table element gets class "fleet" (showing
 *  its table column) whenever more than this table is listed. */
export async function tablePicker(select, tableEl, onChange) {
  let tables = [];
  try { tables = (await get("/api/v1/tables")).items || []; } catch { /* own table only */ }
  const cur = fleet.selected;
  const opts = [["", `this table (${fleet.own ?? "?"})`], ["*", "all tables"],
    ...tables.filter((t) => !t.this_server).map((t) => [t.name, `${t.name} (${t.runs} runs)`])];
  if (cur && !opts.some(([v]) => v === cur)) opts.push([cur, cur]);
  select.innerHTML = opts.map(([v, l]) => `<option value="${esc(v)}"${v === cur ? " selected" : ""}>${esc(l)}</option>`).join("");
  tableEl.classList.toggle("fleet", cur !== "");
  select.onchange = () => {
    fleet.selected = select.value;
    tableEl.classList.toggle("fleet", select.value !== "");
    onChange();
  };
}
/** The table column's cell of a listing row (hidden unless the listing is of the fleet). */
export function tableCell(rec) {
  return `<td class="col-table${isForeign(rec) ? " foreign" : ""}">${esc(rec.table_name || "")}</td>`;
}
export const post = (p, b = {}) => api("POST", p, b);

export const ROLES = ["viewer", "operator", "engineer"];
export function hasRole(role) {
  const mine = session.who && session.who.role;
  return mine ? ROLES.indexOf(mine) >= ROLES.indexOf(role) : false;
}

export function telemetryUrl(rateHz) {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const q = new URLSearchParams({ rate_hz: String(rateHz), token: session.token || "" });
  return `${proto}://${location.host}/api/v1/telemetry?${q}`;
}

// Small formatting helpers shared by the views.
export const fmt = (v, d = 3) => (v === null || v === undefined || Number.isNaN(v) ? "–" :
  typeof v === "number" ? (Number.isInteger(v) && Math.abs(v) < 1e9 ? String(v) : Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(d - 1) : v.toFixed(d)) : String(v));
export function esc(s) {
  return String(s ?? "").replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[c]));
}
export function pill(status) { return `<span class="pill ${esc(status)}">${esc(status)}</span>`; }
export function when(iso) { return iso ? esc(String(iso).replace("T", " ").replace("Z", "")) : "–"; }

/** A fresh container for one view inside main: async work finishing after the view is left
 *  updates the detached container instead of failing on missing elements. */
export function viewRoot(main) {
  const root = document.createElement("div");
  root.className = "view";
  main.append(root);
  return root;
}
