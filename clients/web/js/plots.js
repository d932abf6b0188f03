// uPlot helpers (served offline from node_modules/uplot/dist). Dark theme, numeric x axes.
import uPlot from "../node_modules/uplot/dist/uPlot.esm.js";

export { uPlot };

const AXIS = { stroke: "#8da2c0", grid: { stroke: "#22304d", width: 1 }, ticks: { stroke: "#22304d" } };
export const COLORS = { ref: "#60a5fa", meas: "#f97316", err: "#ef4444", rms: "#e2e8f0", thr: "#f59e0b",
  x: "#a78bfa", u: "#22c55e", dp: "#06b6d4", coh: "#22c55e" };

// Tick labels: engineering-friendly; exponents where fixed notation would print 0 or 10,000,000.
function tick(v) {
  if (v === null || v === undefined) return "";
  const a = Math.abs(v);
  if (a !== 0 && (a >= 1e4 || a < 1e-2)) return v.toExponential(0).replace("e+", "e");
  return String(Number(v.toPrecision(3)));
}
const ticks = (u, splits) => splits.map(tick);

function widthOf(el) { return Math.max(300, (el.clientWidth || el.parentElement?.clientWidth || 800) - 4); }

/** A line plot. series: [{label, stroke, ...}], options: {height, xLabel, yLabel, logX, logY, sync}. */
export function linePlot(el, series, data, o = {}) {
  const opts = {
    width: widthOf(el),
    height: o.height || 220,
    pxAlign: 0,
    cursor: o.sync ? { sync: { key: o.sync } } : {},
    scales: {
      x: { time: false, distr: o.logX ? 3 : 1, ...(o.xRange ? { range: o.xRange } : {}) },
      y: { distr: o.logY ? 3 : 1, ...(o.yRange ? { range: o.yRange } : {}) },
    },
    axes: [{ ...AXIS, label: o.xLabel || "", labelSize: 20 }, { ...AXIS, label: o.yLabel || "", labelSize: 20, size: 64, values: ticks }],
    series: [{ label: o.xLabel || "x" }, ...series.map((s) => ({ width: 1.25, points: { show: false }, ...s }))],
    legend: { show: o.legend !== false },
  };
  const u = new uPlot(opts, data, el);
  const ro = new ResizeObserver(() => u.setSize({ width: widthOf(el), height: opts.height }));
  ro.observe(el);
  u._ro = ro;
  return u;
}

export function destroy(u) {
  if (!u) return;
  if (u._ro) u._ro.disconnect();
  u.destroy();
}

/** Magnitude (log-log) and phase (deg, log x) of a complex spectrum {re, im} on freq. */
export function bode(elMag, elPh, freq, spectra, o = {}) {
  const keep = freq.map((f, i) => (f > 0 ? i : -1)).filter((i) => i >= 0);
  const f = keep.map((i) => freq[i]);
  const mags = spectra.map((s) => keep.map((i) => Math.hypot(s.re[i], s.im[i]) || null));
  // exact zeros are bins outside the identified band (the IF is band-limited): left out
  const phs = spectra.map((s) => keep.map((i) => (s.re[i] === 0 && s.im[i] === 0 ? null : (Math.atan2(s.im[i], s.re[i]) * 180) / Math.PI)));
  const series = spectra.map((s) => ({ label: s.label, stroke: s.stroke }));
  const m = linePlot(elMag, series, [f, ...mags], { logX: true, logY: true, xLabel: "Hz", yLabel: o.magLabel || "|H|", sync: o.sync, height: o.height });
  const p = linePlot(elPh, series, [f, ...phs], { logX: true, xLabel: "Hz", yLabel: "phase (°)", sync: o.sync, yRange: [-180, 180], height: o.height });
  return [m, p];
}
