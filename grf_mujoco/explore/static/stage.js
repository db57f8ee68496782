// The explorer's animation: the run's own states (mass positions every millisecond) on a canvas.
"use strict";
(() => {
  const X = window.explorer;
  const { $ } = X.helpers;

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
    const s = X.plots.cursorShape();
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


  X.stage = { setupAnimation, showFrame, play };
})();
