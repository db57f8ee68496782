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
  const SLIDERS = {
    speed: { label: "speed", unit: "km/h", min: 4, max: 30, step: 0.1,
             range: "> 0 km/h; plausible v0 0-45 km/h; sets omega0 = -v0/R3" },
    body_mass: { label: "mass", unit: "kg", min: 40, max: 120, step: 0.5,
                 range: "m1..m4 scaled together; plausible 20-250 kg" },
    ka: { min: 0, max: 40, step: 0.01 },
    kk: { min: 0, max: 40, step: 0.01 },
  };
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

  X.helpers = { $, el, fmt };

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

  // one click to the values Andrade et al. (2015) ran
  function chips(key, values) {
    const box = el("div", { class: "chips", "data-chips": key }, el("span", { text: "paper:" }));
    for (const v of values) {
      const b = el("button", { type: "button", "data-value": String(v), text: String(v) });
      b.addEventListener("click", () => setValue(key, String(v)));
      box.append(b);
    }
    return box;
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
      chips("speed", S.paper.speed_kmh),
      row("body_mass", "mass", "kg", SLIDERS.body_mass.range, "body mass m1 + m2 + m3 + m4",
          SLIDERS.body_mass));
    S.parameters.filter((p) => p.group === "runner").forEach((p) => box.append(paramRow(p),
                                                                                chips(p.name, S.paper[p.name])));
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
    if (key === "dt") return c.dt === null ? "" : String(c.dt);  // null: the engine chose its steps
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
      for (const b of document.querySelectorAll(`[data-chips='${key}'] button`)) b.disabled = off;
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
    const timing = /run;dur=([\d.]+)/.exec(response.headers.get("Server-Timing") || "");
    body.server_run_ms = timing ? Number(timing[1]) : null;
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
        X.timings.push({ fetch: fetched - job.t0, draw: performance.now() - fetched, run: body.server_run_ms });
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

  function renderStatus() {
    const c = X.current;
    if (!c) return;
    const last = X.latencies.length ? ` · last change drawn in ${X.latencies[X.latencies.length - 1].toFixed(0)} ms` : "";
    $("status").textContent = `${c.label}: ${c.message}${last}`;
    $("status").title = c.summary;
    for (const name of X.schema.files) $(`dl-${name.replace(".", "-")}`).href = `api/file/${name}?${query(c.state)}`;
  }

  async function render() {
    await X.plots.renderVertical();
    await X.plots.renderHorizontal();
    X.plots.renderMetrics();
    renderStatus();
    X.stage.setupAnimation();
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
    $("scrub").addEventListener("input", () => X.stage.showFrame(Number($("scrub").value)));
    $("play").addEventListener("click", X.stage.play);
    syncControls();
    if (pin) {
      try { X.pinned = await fetchRun(pin); X.pinState = pin; } catch (exc) { showError(`pin: ${exc.message}`); }
    }
    schedule();
    while (X.busy) await new Promise((r) => setTimeout(r, 10));
    X.ready = true;
  }
  // after plots.js and stage.js, which add to window.explorer
  document.addEventListener("DOMContentLoaded", () => {
    start().catch((exc) => showError(`the page could not start: ${exc.message}`));
  });
})();
