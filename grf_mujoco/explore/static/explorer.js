// The explorer's page: controls -> /api/run -> plots, metrics, animation.
// The server checks every value (as the CLI does) and keeps no state; this page
// holds the view: the state being shown, the pinned baseline, the toggles.
// Everything drawn comes from the server's numbers unchanged.
"use strict";
(() => {
  const $ = (id) => document.getElementById(id);
  const X = window.explorer = {
    schema: null, refs: null, state: {}, current: null, pinned: null, pinState: null,
    showRefs: { cavanagh: false, fukuchi: false }, runs: 0, errors: 0, latencies: [],
    error: null, frame: 0, busy: false, ready: false, timings: [],
  };
  const PLOT_CONFIG = { displaylogo: false, responsive: true };
  const SLIDERS = {
    speed: { label: "speed", unit: "km/h", min: 4, max: 30, step: 0.1,
             range: "> 0 km/h; plausible v0 0-45 km/h; sets omega0 = -v0/R3" },
    body_mass: { label: "mass", unit: "kg", min: 40, max: 120, step: 0.5,
                 range: "m1..m4 scaled together; plausible 20-250 kg" },
    ka: { min: 0, max: 40, step: 0.01 },
    kk: { min: 0, max: 40, step: 0.01 },
  };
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

  // ---- small helpers -------------------------------------------------------
  function el(tag, attrs = {}, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs)) {
      if (k === "class") node.className = v;
      else if (k === "text") node.textContent = v;
      else if (v !== undefined && v !== null) node.setAttribute(k, v);
    }
    for (const c of children) node.append(c);
    return node;
  }
  const query = (state) => new URLSearchParams(state).toString();
  const fmt = (v, scale, digits) => (v === null || v === undefined ? "none" : (v * scale).toFixed(digits));
  const info = (name) => X.schema.parameters.find((p) => p.name === name);
  const is4dof = () => (X.state.model || X.schema.default_model) === "4dof";

  // ---- errors: one line, the page keeps working ------------------------------
  function showError(message) {
    X.error = message;
    const box = $("error");
    box.textContent = message;
    box.title = message;
    box.hidden = false;
  }
  function clearError() {
    X.error = null;
    $("error").hidden = true;
  }

  // ---- controls --------------------------------------------------------------
  function row(key, label, unit, range, description, slider) {
    const r = el("div", { class: slider ? "row" : "row plain", "data-key": key });
    r.append(el("label", { for: `v-${key}`, title: description || label, text: label }));
    if (slider) {
      const s = el("input", { type: "range", id: `s-${key}`, min: slider.min, max: slider.max,
                              step: slider.step, "aria-label": `${label} slider` });
      s.addEventListener("input", () => { setValue(key, s.value); });
      r.append(s);
    }
    const box = el("input", { type: "text", id: `v-${key}`, inputmode: "decimal",
                              "aria-label": `${label} (${unit})`, autocomplete: "off" });
    box.addEventListener("change", () => setValue(key, box.value));
    box.addEventListener("keydown", (e) => { if (e.key === "Enter") setValue(key, box.value); });
    const reset = el("button", { type: "button", class: "reset", title: "back to the preset's value",
                                 text: "↺" });
    reset.addEventListener("click", () => setValue(key, ""));
    r.append(box, el("span", { class: "unit", text: unit, title: unit }), reset,
             el("small", { class: "range", text: range }));
    return r;
  }

  function paramRow(p) {
    const slider = SLIDERS[p.name];
    const range = `${p.rule}; plausible ${p.plausible[0]}..${p.plausible[1]} ${p.unit}`;
    return row(p.name, p.name, p.unit, range, p.description, slider);
  }

  function select(key, label, options) {
    const s = el("select", { id: `v-${key}`, "aria-label": label });
    for (const [value, text] of options) s.append(el("option", { value, text }));
    s.addEventListener("change", () => chooseOption(key, s.value));
    return el("div", { class: "row plain", "data-key": key }, el("label", { text: label }), s);
  }

  function buildControls() {
    const S = X.schema;
    const box = $("controls");
    box.append(el("h2", { text: "Model" }),
      select("model", "model", S.models.map((m) => [m.name, m.title])),
      select("preset", "preset", S.presets.map((p) => [p, p])),
      select("sole", "sole", S.soles[S.default_preset].map((s) => [s, s])));
    box.append(el("h2", { text: "Runner" }),
      row("speed", "speed", "km/h", SLIDERS.speed.range, "running speed (5-DOF)", SLIDERS.speed),
      row("body_mass", "mass", "kg", SLIDERS.body_mass.range, "body mass m1 + m2 + m3 + m4",
          SLIDERS.body_mass));
    S.parameters.filter((p) => p.group === "runner").forEach((p) => box.append(paramRow(p)));
    box.append(el("h2", { text: "Sole: Cole (1995) ground force" }));
    S.parameters.filter((p) => p.group === "sole").forEach((p) => box.append(paramRow(p)));
    const adv = el("details", { id: "advanced" }, el("summary", { text: "Advanced: every other parameter" }));
    S.parameters.filter((p) => p.group === "advanced").forEach((p) => adv.append(paramRow(p)));
    const w = S.work;
    adv.append(row("dt", "dt", "s", `time step, >= ${w.min_dt_s} s (default ${w.dt_s})`, "time step"),
      row("t_max", "t_max", "s", `end without liftoff, <= ${w.max_t_max_s} s (default ${w.t_max_s});`
          + ` at most ${w.max_steps} steps`, "end of the run without liftoff"));
    const unphysical = el("input", { type: "checkbox", id: "v-unphysical" });
    unphysical.addEventListener("change", () => setValue("unphysical", unphysical.checked ? "1" : ""));
    adv.append(el("label", { class: "check" }, unphysical,
                  " run values outside a running human's bounds (--allow-unphysical)"));
    box.append(adv);
    buildCompare(box);
  }

  function buildCompare(box) {
    const pin = el("button", { type: "button", id: "pin", text: "Pin as baseline" });
    pin.addEventListener("click", () => { if (X.current) pinCurrent(X.current); });
    const unpin = el("button", { type: "button", id: "unpin", text: "Clear pin" });
    unpin.addEventListener("click", () => { X.pinned = null; X.pinState = null; render(); updateURL(); });
    const reset = el("button", { type: "button", id: "reset-all", text: "Reset all" });
    reset.addEventListener("click", () => { X.state = {}; syncControls(); schedule(); });
    box.append(el("h2", { text: "Compare" }), el("div", { class: "buttons" }, pin, unpin, reset));
    for (const [key, text] of [["cavanagh", "Cavanagh & Lafortune (1980): peaks, mean ± SD"],
                               ["fukuchi", "Fukuchi et al. (2017): measured mean ± SD"]]) {
      const c = el("input", { type: "checkbox", id: `ref-${key}` });
      c.addEventListener("change", () => { X.showRefs[key] = c.checked; render(); updateURL(); });
      box.append(el("div", {}, el("label", {}, c, " " + text)));
    }
    const links = el("div", { class: "buttons", id: "downloads" });
    for (const name of X.schema.files) links.append(el("a", { id: `dl-${name.replace(".", "-")}`, download: name, text: name }));
    const copy = el("button", { type: "button", id: "copy-link", text: "Copy link" });
    copy.addEventListener("click", () => navigator.clipboard && navigator.clipboard.writeText(location.href));
    links.append(copy);
    box.append(el("h2", { text: "This run's files (as simulate --out writes them)" }), links);
  }

  function setValue(key, value) {
    value = String(value).trim();
    if (value === "") delete X.state[key]; else X.state[key] = value;
    syncControls();
    schedule();
  }

  function chooseOption(key, value) {
    const S = X.schema;
    const defaults = { model: S.default_model, preset: S.default_preset, sole: S.default_sole };
    if (value === defaults[key]) delete X.state[key]; else X.state[key] = value;
    if (key === "model" && value === "4dof") {
      for (const p of S.parameters) if (p.five_dof_only) delete X.state[p.name];
      delete X.state.speed;
    }
    syncControls();
    schedule();
  }

  // the value a control shows when the state leaves it to the preset
  function effective(key) {
    const c = X.current;
    if (!c) return "";
    if (key === "speed") return c.kind === "5dof" ? String(+c.speed_kmh.toFixed(3)) : "";
    if (key === "body_mass") return String(+c.body_mass_kg.toFixed(3));
    if (key === "dt") return String(c.dt);
    if (key === "t_max") return String(c.t_max);
    const v = c.params[key];
    return v === null || v === undefined ? "" : String(+v.toPrecision(6));
  }

  function syncControls() {
    const S = X.schema;
    const four = is4dof();
    $("v-model").value = X.state.model || S.default_model;
    $("v-preset").value = X.state.preset || S.default_preset;
    const soles = S.soles[$("v-preset").value] || [];
    const sole = $("v-sole");
    if ([...sole.options].map((o) => o.value).join() !== soles.join()) {
      sole.replaceChildren(...soles.map((s) => el("option", { value: s, text: s })));
    }
    sole.value = X.state.sole || S.default_sole;
    $("v-unphysical").checked = X.state.unphysical === "1";
    for (const r of document.querySelectorAll(".row[data-key]")) {
      const key = r.dataset.key;
      const box = $(`v-${key}`);
      if (!box || box.tagName !== "INPUT") continue;
      const given = X.state[key];
      const shown = effective(key);
      const off = four && (key === "speed" || (info(key) || {}).five_dof_only);
      r.classList.toggle("disabled", off);
      r.classList.toggle("set", given !== undefined);
      box.disabled = off;
      if (document.activeElement !== box) box.value = given === undefined ? "" : given;
      box.placeholder = shown;
      const s = $(`s-${key}`);
      if (s) {
        s.disabled = off;
        if (document.activeElement !== s) s.value = given !== undefined ? given : (shown || s.min);
      }
    }
  }

  // ---- runs: the latest state wins; at most one request in flight ----------------
  let pending = null;
  function schedule() {
    pending = { state: { ...X.state }, t0: performance.now() };
    updateURL();
    if (!X.busy) pump();
  }

  async function fetchRun(state) {
    const response = await fetch(`api/run?${query(state)}`);
    const body = await response.json();
    if (!response.ok) throw new Error(body.error || `HTTP ${response.status}`);
    return body;
  }

  async function pump() {
    X.busy = true;
    while (pending) {
      const job = pending;
      pending = null;
      try {
        const body = await fetchRun(job.state);
        const fetched = performance.now();
        X.current = body;
        clearError();
        await render();
        X.runs += 1;
        X.latencies.push(performance.now() - job.t0);
        X.timings.push({ fetch: fetched - job.t0, draw: performance.now() - fetched });
      } catch (exc) {
        X.errors += 1;
        showError(exc instanceof TypeError ? `the explorer's server does not answer (${exc.message})`
          : exc.message);
      }
    }
    X.busy = false;
    syncControls();
  }

  function pinCurrent(run) {
    X.pinned = run;
    X.pinState = { ...run.state };
    render();
    updateURL();
  }

  // ---- the URL holds the view ------------------------------------------------------
  function updateURL() {
    const params = new URLSearchParams(X.state);
    if (X.pinState) params.set("pin", query(X.pinState) || "-");
    const refs = Object.keys(X.showRefs).filter((k) => X.showRefs[k]);
    if (refs.length) params.set("refs", refs.join(","));
    const q = params.toString();
    history.replaceState(null, "", q ? `?${q}` : location.pathname);
  }

  function readURL() {
    const state = {};
    let pin = null;
    for (const [key, value] of new URLSearchParams(location.search)) {
      if (key === "pin") pin = value === "-" ? {} : Object.fromEntries(new URLSearchParams(value));
      else if (key === "refs") value.split(",").forEach((k) => { if (k in X.showRefs) X.showRefs[k] = true; });
      else state[key] = value;
    }
    return { state, pin };
  }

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

  function unloadedShapes(run) {
    const low = X.schema.friction_min_load_bw;
    const shapes = [];
    let start = null;
    run.t_s.forEach((t, i) => {
      const under = run.grf_bw[i] < low;
      if (under && start === null) start = t;
      if ((!under || i === run.t_s.length - 1) && start !== null) {
        shapes.push({ type: "rect", x0: start * 1000, x1: t * 1000, yref: "paper", y0: 0, y1: 1,
                      fillcolor: "rgba(0,0,0,0.07)", line: { width: 0 } });
        start = null;
      }
    });
    return shapes;
  }

  async function renderHorizontal() {
    const runs = [[X.pinned, "pinned"], [X.current, "current"]].filter(([r]) => r && r.grf_x_bw);
    const div = $("grf-x");
    div.hidden = runs.length === 0;
    if (div.hidden) { Plotly.purge(div); return; }
    const traces = runs.map(([r, w]) => ({ x: r.t_s.map((v) => v * 1000), y: r.grf_x_bw, mode: "lines", meta: w,
      name: `${w}: ${r.label}`, line: { color: COLORS[w], dash: w === "pinned" ? "dash" : "solid" } }));
    const shapes = X.current && X.current.grf_x_bw ? unloadedShapes(X.current) : [];
    const layout = {
      title: { text: X.schema.horizontal_caveat.replace(/\n/g, "<br>"), font: { size: 11 } },
      xaxis: { title: { text: "time since touchdown (ms)" } }, uirevision: "grf-x",
      yaxis: { title: { text: "horizontal GRF (BW, +forward)" } }, shapes, showlegend: false,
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
      rows.push(el("tr", { "data-key": key }, el("td", { text: label }), el("td", { text: unit }),
        el("td", { class: "current", "data-key": key, "data-value": JSON.stringify(cv), text: fmt(cv, scale, digits) }),
        el("td", { class: "pinned", "data-value": JSON.stringify(pv), text: p ? fmt(pv, scale, digits) : "" }),
        el("td", { class: "change", text: diff })));
    }
    $("metrics").replaceChildren(...rows);
  }

  function renderStatus() {
    const c = X.current;
    if (!c) return;
    const last = X.latencies.length ? ` · last change drawn in ${X.latencies[X.latencies.length - 1].toFixed(0)} ms` : "";
    $("status").textContent = `${c.label}: ${c.message}${last}`;
    for (const name of X.schema.files) $(`dl-${name.replace(".", "-")}`).href = `api/file/${name}?${query(c.state)}`;
  }

  async function render() {
    await renderVertical();
    await renderHorizontal();
    renderMetrics();
    renderStatus();
    setupAnimation();
  }

  // ---- the animation: the run's own states, drawn on a canvas ------------------------------
  let playing = null;
  function setupAnimation() {
    const f = X.current.frames;
    const scrub = $("scrub");
    scrub.max = String(f.t_s.length - 1);
    X.frame = Math.min(X.frame, f.t_s.length - 1);
    scrub.value = String(X.frame);
    drawFrame();
  }

  function moveCursor() {
    const shapes = (($("grf").layout || {}).shapes || []).length;
    if (!shapes) return;
    const s = cursorShape();
    Plotly.relayout("grf", { [`shapes[${shapes - 1}].x0`]: s.x0, [`shapes[${shapes - 1}].x1`]: s.x1 });
  }

  function showFrame(i) {
    X.frame = i;
    $("scrub").value = String(i);
    drawFrame();
    moveCursor();
  }

  function play() {
    if (playing) { clearInterval(playing); playing = null; $("play").textContent = "▶"; return; }
    const f = X.current && X.current.frames;
    if (!f) return;
    if (X.frame >= f.t_s.length - 1) X.frame = 0;
    $("play").textContent = "⏸";
    playing = setInterval(() => {
      const n = X.current.frames.t_s.length;
      if (X.frame >= n - 1) { play(); return; }
      showFrame(X.frame + 1);
    }, 25);
  }

  function zigzag(ctx, a, b, offset, turns = 7) {
    const dx = b[0] - a[0], dy = b[1] - a[1];
    const len = Math.hypot(dx, dy) || 1;
    const nx = -dy / len, ny = dx / len;
    ctx.beginPath();
    ctx.moveTo(a[0] + nx * offset, a[1] + ny * offset);
    for (let i = 1; i < 2 * turns; i++) {
      const s = i / (2 * turns), w = (i % 2 ? 5 : -5) + offset;
      ctx.lineTo(a[0] + dx * s + nx * w, a[1] + dy * s + ny * w);
    }
    ctx.lineTo(b[0] + nx * offset, b[1] + ny * offset);
    ctx.stroke();
  }

  function arrow(ctx, x, y, dx, dy, color) {
    if (Math.hypot(dx, dy) < 2) return;
    ctx.strokeStyle = ctx.fillStyle = color;
    ctx.lineWidth = 3;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + dx, y + dy); ctx.stroke();
    const a = Math.atan2(dy, dx);
    ctx.beginPath();
    ctx.moveTo(x + dx, y + dy);
    ctx.lineTo(x + dx - 10 * Math.cos(a - 0.4), y + dy - 10 * Math.sin(a - 0.4));
    ctx.lineTo(x + dx - 10 * Math.cos(a + 0.4), y + dy - 10 * Math.sin(a + 0.4));
    ctx.fill();
  }

  function drawFrame() {
    const c = X.current;
    const canvas = $("stage"), ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height;
    ctx.clearRect(0, 0, W, H);
    if (!c) return;
    const f = c.frames, i = Math.min(X.frame, f.t_s.length - 1);
    const scale = (H - 70) / 1.25;  // px per m: 1.25 m of height
    const P = ([x, z]) => [W * 0.55 + x * scale, H - 40 - z * scale];
    ctx.fillStyle = "#e9e4d8"; ctx.fillRect(0, H - 40, W, 40);
    ctx.strokeStyle = "#8a7f68"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(0, H - 40); ctx.lineTo(W, H - 40); ctx.stroke();
    const pts = f.pos[i].map(P);
    ctx.strokeStyle = "#bbb"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(...pts[0]); ctx.lineTo(...pts[3]); ctx.stroke();  // the leg's axis
    ctx.lineWidth = 1.5;
    const springs = [[0, 2, -16, "#4a7ab5", "k1"], [0, 1, 12, "#7a5ab5", "k2"], [1, 2, 12, "#5a9a6a", "k3"],
                     [2, 3, 12, "#b5794a", "k4, k5"]];
    ctx.font = "11px sans-serif";
    for (const [a, b, off, color, name] of springs) {
      ctx.strokeStyle = color;
      zigzag(ctx, pts[a], pts[b], off);
      ctx.fillStyle = color;
      const mid = [(pts[a][0] + pts[b][0]) / 2, (pts[a][1] + pts[b][1]) / 2];
      ctx.fillText(name, mid[0] + (off < 0 ? -40 : 20), mid[1]);
    }
    c.masses_kg.forEach((m, k) => {
      const r = 5 + 2.2 * Math.sqrt(m);
      ctx.fillStyle = k % 2 ? "#f2c14e" : "#24415f";
      ctx.beginPath(); ctx.arc(pts[k][0], pts[k][1], r, 0, 2 * Math.PI); ctx.fill();
      ctx.fillStyle = "#222";
      const left = k === 2;  // m3 and m4 start at one point when R4 = 0: labels on both sides
      const text = `m${k + 1} ${m.toFixed(1)} kg`;
      ctx.fillText(text, left ? pts[k][0] - r - 4 - ctx.measureText(text).width : pts[k][0] + r + 4,
                   pts[k][1] + (left ? 14 : 4));
    });
    const foot = P([0, 0]);
    arrow(ctx, foot[0], H - 40, 0, -f.grf_bw[i] * 45, "#c0392b");
    if (f.grf_x_bw) arrow(ctx, foot[0], H - 40, f.grf_x_bw[i] * 45, 0, "#e67e22");
    ctx.fillStyle = "#222"; ctx.font = "12px monospace";
    const gx = f.grf_x_bw ? `, horizontal ${f.grf_x_bw[i].toFixed(2)} BW` : "";
    ctx.fillText(`GRF (red arrow): vertical ${f.grf_bw[i].toFixed(2)} BW${gx}`, 8, 16);
    ctx.fillText("true scale; the arrows: 45 px per BW", 8, 32);
    $("frame-t").textContent = `t = ${(f.t_s[i] * 1000).toFixed(1)} ms`;
  }

  // ---- start ----------------------------------------------------------------------------
  async function start() {
    const [schema, refs] = await Promise.all([fetch("api/schema").then((r) => r.json()),
                                              fetch("api/references").then((r) => r.json())]);
    X.schema = schema;
    X.refs = refs;
    buildControls();
    const { state, pin } = readURL();
    X.state = state;
    for (const key of Object.keys(X.showRefs)) $(`ref-${key}`).checked = X.showRefs[key];
    $("scrub").addEventListener("input", () => showFrame(Number($("scrub").value)));
    $("play").addEventListener("click", play);
    syncControls();
    if (pin) {
      try { X.pinned = await fetchRun(pin); X.pinState = pin; } catch (exc) { showError(`pin: ${exc.message}`); }
    }
    schedule();
    while (X.busy) await new Promise((r) => setTimeout(r, 10));
    X.ready = true;
  }
  start().catch((exc) => showError(`the page could not start: ${exc.message}`));
})();
