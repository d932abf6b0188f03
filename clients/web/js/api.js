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
