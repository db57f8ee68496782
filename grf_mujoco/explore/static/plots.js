// The explorer's plots and metrics table (plotly.js): the server's numbers, drawn unchanged.
"use strict";
(() => {
  const X = window.explorer;
  const { $, el, fmt } = X.helpers;
  const PLOT_CONFIG = { displaylogo: false, responsive: true };
  const METRICS = [
    ["impact_peak_bw", "impact peak", "BW", 1, 3], ["impact_peak_t_s", "  at", "ms", 1e3, 1],
    ["trough_bw", "trough", "BW", 1, 3], ["trough_t_s", "  at", "ms", 1e3, 1],
    ["active_peak_bw", "active peak", "BW", 1, 3], ["active_peak_t_s", "  at", "ms", 1e3, 1],
    ["loading_rate_bw_s", "loading rate", "BW/s", 1, 1],
    ["max_loading_rate_bw_s", "max loading rate", "BW/s", 1, 1],
    ["stance_end_t_s", "stance end", "ms", 1e3, 1], ["liftoff_t_s", "liftoff", "ms", 1e3, 1],
    ["impulse_bw_s", "impulse", "BW*s", 1, 4], ["peak_bw", "highest GRF", "BW", 1, 3],
    ["min_grf_x_bw", "horizontal min", "BW", 1, 3], ["max_grf_x_bw", "horizontal max", "BW", 1, 3],
    ["required_friction", "required friction", "1", 1, 3], ["body_mass_kg", "body mass", "kg", 1, 2],
  ];


  // ---- drawing ----------------------------------------------------------------------
  const COLORS = { current: "#1f5fbf", pinned: "#888", fukuchi: "#2a9d44", cavanagh: "#b5179e" };

  function curveTraces(run, which) {
    const t = run.t_s.map((v) => v * 1000);
    const m = run.metrics;
    const color = COLORS[which];
    const line = { x: t, y: run.grf_bw, mode: "lines", name: `${which}: ${run.label}`, meta: which,
                   line: { color, width: which === "current" ? 2.2 : 1.6, dash: which === "pinned" ? "dash" : "solid" } };
    const px = [], py = [], text = [], symbols = [];
    for (const [key, label, sym] of [["impact_peak", "impact", "triangle-down"], ["trough", "trough", "triangle-up"],
                                     ["active_peak", "active", "triangle-down"]]) {
      if (m[`${key}_bw`] !== null && m[`${key}_t_s`] !== null) {
        px.push(m[`${key}_t_s`] * 1000); py.push(m[`${key}_bw`]);
        text.push(`${label} ${m[`${key}_bw`].toFixed(2)} BW`); symbols.push(sym);
      }
    }
    const labelled = which === "current";  // the pinned run's markers only: two sets of labels collide
    const peaks = { x: px, y: py, text, mode: labelled ? "markers+text" : "markers", textposition: "top center",
                    meta: `${which}-peaks`,
                    marker: { color, size: 10, symbol: symbols }, showlegend: false, hoverinfo: "text",
                    textfont: { size: 10, color } };
    return [line, peaks];
  }

  function referenceTraces() {
    const out = [];
    const f = X.refs && X.refs.fukuchi;
    if (X.showRefs.fukuchi && f) {
      const up = f.mean_bw.map((v, i) => v + f.sd_bw[i]);
      const lo = f.mean_bw.map((v, i) => v - f.sd_bw[i]);
      out.push({ x: f.t_ms, y: up, mode: "lines", line: { width: 0 }, showlegend: false, hoverinfo: "skip",
                 meta: "fukuchi-upper" },
               { x: f.t_ms, y: lo, mode: "lines", line: { width: 0 }, fill: "tonexty", meta: "fukuchi-lower",
                 fillcolor: "rgba(42,157,68,0.18)", showlegend: false, hoverinfo: "skip" },
               { x: f.t_ms, y: f.mean_bw, mode: "lines", meta: "fukuchi", line: { color: COLORS.fukuchi, width: 1.6 },
                 name: `measured: Fukuchi et al. 2017, mean ± SD of ${f.n_steps} stances (3.5 m/s)` });
    }
    const c = X.refs && X.refs.cavanagh_lafortune;
    if (X.showRefs.cavanagh && c) {
      out.push({ x: [c.impact_peak_t_ms.mean, c.active_peak_t_ms.mean, c.contact_time_ms.mean],
                 y: [c.impact_peak_bw.mean, c.active_peak_bw.mean, 0], mode: "markers", meta: "cavanagh",
                 marker: { color: COLORS.cavanagh, size: 9, symbol: "diamond" },
                 error_y: { type: "data", array: [c.impact_peak_bw.sd, c.active_peak_bw.sd, 0], color: COLORS.cavanagh },
                 error_x: { type: "data", array: [c.impact_peak_t_ms.sd || 0, c.active_peak_t_ms.sd, c.contact_time_ms.sd],
                            color: COLORS.cavanagh },
                 name: `measured: Cavanagh & Lafortune 1980, peaks and contact time (${c.speed_kmh.toFixed(1)} km/h)` });
    }
    return out;
  }

  function endLine(run, which) {
    const end = run.metrics.stance_end_t_s;
    return end === null ? [] : [{ type: "line", x0: end * 1000, x1: end * 1000, yref: "paper", y0: 0, y1: 1,
                                  line: { color: COLORS[which], width: 1, dash: "dot" } }];
  }

  function cursorShape() {
    const f = X.current && X.current.frames;
    const t = f && f.t_s.length ? f.t_s[Math.min(X.frame, f.t_s.length - 1)] * 1000 : 0;
    return { type: "line", x0: t, x1: t, yref: "paper", y0: 0, y1: 1, line: { color: "#c2410c", width: 1 } };
  }

  async function renderVertical() {
    const runs = [[X.pinned, "pinned"], [X.current, "current"]].filter(([r]) => r);
    const traces = [...referenceTraces(), ...runs.flatMap(([r, w]) => curveTraces(r, w))];
    const shapes = [...runs.flatMap(([r, w]) => endLine(r, w)), cursorShape()];
    const layout = {
      title: { text: `Vertical GRF: ${X.current ? X.current.title : ""}`, font: { size: 14 } },
      xaxis: { title: { text: "time since touchdown (ms)" }, zeroline: false },
      yaxis: { title: { text: "vertical GRF (BW)" } }, shapes, uirevision: "grf",
      legend: { x: 1, xanchor: "right", y: 1, font: { size: 10 }, bgcolor: "rgba(255,255,255,0.7)" },
      margin: { l: 55, r: 10, t: 36, b: 45 },
    };
    await Plotly.react("grf", traces, layout, PLOT_CONFIG);
  }

  async function renderHorizontal() {
    const runs = [[X.pinned, "pinned"], [X.current, "current"]].filter(([r]) => r && r.grf_x_bw);
    const div = $("grf-x");
    div.hidden = runs.length === 0;
    if (div.hidden) { Plotly.purge(div); return; }
    const traces = runs.map(([r, w]) => ({ x: r.t_s.map((v) => v * 1000), y: r.grf_x_bw, mode: "lines", meta: w,
      name: `${w}: ${r.label}`, line: { color: COLORS[w], dash: w === "pinned" ? "dash" : "solid" } }));
    const layout = {
      title: { text: X.schema.horizontal_caveat.replace(/\n/g, "<br>"), font: { size: 11 } },
      xaxis: { title: { text: "time since touchdown (ms)" } }, uirevision: "grf-x",
      yaxis: { title: { text: "horizontal GRF (BW, +forward)" } }, showlegend: false,
      margin: { l: 55, r: 10, t: 48, b: 40 },
    };
    await Plotly.react(div, traces, layout, PLOT_CONFIG);
  }

  function renderMetrics() {
    const c = X.current && X.current.metrics, p = X.pinned && X.pinned.metrics;
    const head = el("tr", {}, el("th", { text: "metric" }), el("th", { text: "unit" }),
                    el("th", { text: "current" }), el("th", { text: "pinned" }), el("th", { text: "change" }));
    const rows = [head];
    for (const [key, label, unit, scale, digits] of METRICS) {
      const cv = c ? c[key] : null, pv = p ? p[key] : null;
      if (cv === null && pv === null && key.includes("grf_x")) continue;
      const diff = cv !== null && pv !== null && p ? fmt(cv - pv, scale, digits) : "";
      const note = X.schema.metric_notes[key];  // e.g. what required friction is, and is not
      rows.push(el("tr", { "data-key": key }, el("td", { text: note ? `${label} (${note})` : label }),
        el("td", { text: unit }),
        el("td", { class: "current", "data-key": key, "data-value": JSON.stringify(cv), text: fmt(cv, scale, digits) }),
        el("td", { class: "pinned", "data-value": JSON.stringify(pv), text: p ? fmt(pv, scale, digits) : "" }),
        el("td", { class: "change", text: diff })));
    }
    $("metrics").replaceChildren(...rows);
  }


  X.plots = { renderVertical, renderHorizontal, renderMetrics, cursorShape };
})();
