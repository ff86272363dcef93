/* rockdem run viewer: draws one snapshot of a lab test on a canvas (balls, cracks, walls) and
   the test's curves (uPlot) with a cursor at that snapshot. Data: the JSON in #rockdem-data
   (see rockdem/plot/viewer.py); lengths in mm, stresses in MPa. No network. */
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("rockdem-data").textContent);
  const TYPES = { float32: Float32Array, int16: Int16Array, int32: Int32Array, uint8: Uint8Array };

  function decode(enc) {
    if (!enc) return null;
    const bin = atob(enc.b64);
    const u8 = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u8[i] = bin.charCodeAt(i);
    return new TYPES[enc.dtype](u8.buffer);
  }

  const N = D.n_balls, S = D.n_snapshots, snaps = D.snapshots;
  const R = decode(D.radius), POS = decode(D.positions), FRAG = decode(D.fragment);
  const GRIP = decode(D.grip);
  const SIG = { sigma_1: decode(D.sigma_1), sigma_3: decode(D.sigma_3) };
  const C = D.cracks, NC = C.count;
  const CX = decode(C.x), CY = decode(C.y), CA = decode(C.angle), CL = decode(C.length);
  const CM = decode(C.mode), CS = decode(C.step);
  const ser = {};
  for (const k in D.series) ser[k] = decode(D.series[k]);

  // crack end points (fixed: where the element broke)
  const CE = new Float32Array(4 * NC);
  for (let i = 0; i < NC; i++) {
    const a = CA[i] * Math.PI / 180, h = 0.5 * CL[i], dx = Math.cos(a) * h, dy = Math.sin(a) * h;
    CE[4 * i] = CX[i] - dx; CE[4 * i + 1] = CY[i] - dy; CE[4 * i + 2] = CX[i] + dx; CE[4 * i + 3] = CY[i] + dy;
  }
  // cracks shown at snapshot k: those with step < the snapshot's step (a crack at step s happened in step s + 1)
  function cracksBefore(step) {
    let lo = 0, hi = NC;
    while (lo < hi) { const m = (lo + hi) >> 1; if (CS[m] < step) lo = m + 1; else hi = m; }
    return lo;
  }

  // ---------------------------------------------------------------- elements
  const canvas = document.getElementById("specimen"), ctx = canvas.getContext("2d");
  const scrub = document.getElementById("scrub"), label = document.getElementById("snap-label");
  const playBtn = document.getElementById("play"), colourSel = document.getElementById("colour");
  const showCracks = document.getElementById("show-cracks"), fpsSel = document.getElementById("fps");
  const legend = document.getElementById("legend"), tip = document.getElementById("tip");
  scrub.max = String(S - 1);
  for (const k of ["sigma_1", "sigma_3"]) {
    if (!SIG[k]) continue;
    const o = document.createElement("option");
    o.value = k; o.textContent = (k === "sigma_1" ? "\u03c3\u2081" : "\u03c3\u2083") + " (MPa, compression +)";
    colourSel.appendChild(o);
  }

  // ---------------------------------------------------------------- view (world mm -> css px)
  let bx0 = Infinity, bx1 = -Infinity, by0 = Infinity, by1 = -Infinity;
  for (let k = 0; k < S; k++) {
    const off = 2 * N * k;
    for (let i = 0; i < N; i++) {
      const x = POS[off + 2 * i], y = POS[off + 2 * i + 1], r = R[i];
      if (x - r < bx0) bx0 = x - r; if (x + r > bx1) bx1 = x + r;
      if (y - r < by0) by0 = y - r; if (y + r > by1) by1 = y + r;
    }
    for (const w of D.walls[k]) { by0 = Math.min(by0, w[1], w[3]); by1 = Math.max(by1, w[1], w[3]); }
  }
  const pad = 0.03 * Math.max(bx1 - bx0, by1 - by0);
  bx0 -= pad; bx1 += pad; by0 -= pad; by1 += pad;
  let view = null, cssW = 0, cssH = 0;
  function fitView() {
    const s = Math.min(cssW / (bx1 - bx0), cssH / (by1 - by0));
    view = { s: s, cx: 0.5 * (bx0 + bx1), cy: 0.5 * (by0 + by1) };
  }
  const sx = (x) => (x - view.cx) * view.s + 0.5 * cssW;
  const sy = (y) => 0.5 * cssH - (y - view.cy) * view.s;
  const wx = (px) => (px - 0.5 * cssW) / view.s + view.cx;
  const wy = (py) => view.cy - (py - 0.5 * cssH) / view.s;

  function resize() {
    // as tall as the window allows, as wide as the specimen's aspect needs (at most the page's width)
    const aspect = (by1 - by0) / (bx1 - bx0);
    const maxW = Math.max(240, Math.floor(document.body.clientWidth * 0.6));
    cssH = Math.max(240, Math.floor(window.innerHeight * 0.8));
    cssW = Math.max(240, Math.min(maxW, Math.ceil(cssH / aspect)));
    if (cssW === maxW) cssH = Math.max(240, Math.min(cssH, Math.ceil(cssW * aspect)));
    const dpr = window.devicePixelRatio || 1;
    canvas.style.width = cssW + "px"; canvas.style.height = cssH + "px";
    canvas.width = Math.round(cssW * dpr); canvas.height = Math.round(cssH * dpr);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    fitView();
  }

  // ---------------------------------------------------------------- colours
  const PLAIN = "#d9d9d9", GRIPC = "#9a9a9a";
  function stressBucket(scale, v) {
    let t;
    if (scale.center !== null) t = v < 0 ? 0.5 * (v - scale.lo) / (0 - scale.lo) : 0.5 + 0.5 * v / scale.hi;
    else t = (v - scale.lo) / (scale.hi - scale.lo);
    if (!(t >= 0)) t = 0; if (t > 1) t = 1;
    return Math.min(scale.colors.length - 1, Math.floor(t * scale.colors.length));
  }
  // per ball: an index into a colour list; balls are drawn in one path per colour
  function ballColours(k, mode) {
    const idx = new Uint16Array(N);
    let colours;
    if (mode === "fragment") {
      colours = D.fragment_colors.concat([D.fragment_never]);
      const nf = D.fragment_colors.length;
      for (let i = 0; i < N; i++) { const f = FRAG[N * k + i]; idx[i] = f < 0 ? nf : f % nf; }
    } else if (mode === "sigma_1" || mode === "sigma_3") {
      const sc = D[mode + "_scale"], v = SIG[mode];
      colours = sc.colors;
      for (let i = 0; i < N; i++) idx[i] = stressBucket(sc, v[N * k + i]);
    } else {
      colours = [PLAIN, GRIPC];
      if (GRIP) for (let i = 0; i < N; i++) idx[i] = GRIP[i];
    }
    return { idx: idx, colours: colours };
  }

  // ---------------------------------------------------------------- drawing
  let cur = 0;
  function draw() {
    const k = cur, off = 2 * N * k, mode = colourSel.value;
    ctx.clearRect(0, 0, cssW, cssH);
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, cssW, cssH);
    const bc = ballColours(k, mode), nb = bc.colours.length;
    const lists = Array.from({ length: nb }, () => []);
    for (let i = 0; i < N; i++) lists[bc.idx[i]].push(i);
    const outline = view.s * 0.3 > 2.5 && mode === "plain";
    for (let c = 0; c < nb; c++) {
      const L = lists[c];
      if (!L.length) continue;
      ctx.beginPath();
      for (const i of L) {
        const x = sx(POS[off + 2 * i]), y = sy(POS[off + 2 * i + 1]), r = Math.max(0.6, R[i] * view.s);
        ctx.moveTo(x + r, y); ctx.arc(x, y, r, 0, 2 * Math.PI);
      }
      ctx.fillStyle = bc.colours[c]; ctx.fill();
      if (outline) { ctx.strokeStyle = "#b5b5b5"; ctx.lineWidth = 0.5; ctx.stroke(); }
    }
    // walls (platens)
    ctx.strokeStyle = "#555555"; ctx.lineWidth = 4; ctx.beginPath();
    for (const w of D.walls[k]) { ctx.moveTo(sx(w[0]), sy(w[1])); ctx.lineTo(sx(w[2]), sy(w[3])); }
    ctx.stroke();
    const nshow = cracksBefore(snaps[k].step);
    let nt = 0, ns = 0;
    for (let i = 0; i < nshow; i++) { if (CM[i] === 1) nt++; else ns++; }
    if (showCracks.checked && nshow) {
      const lw = Math.max(1.2, Math.min(3, view.s * 0.06));
      for (const m of [1, 2]) {
        ctx.beginPath();
        for (let i = 0; i < nshow; i++) {
          if (CM[i] !== m) continue;
          ctx.moveTo(sx(CE[4 * i]), sy(CE[4 * i + 1])); ctx.lineTo(sx(CE[4 * i + 2]), sy(CE[4 * i + 3]));
        }
        if (mode !== "plain") { ctx.strokeStyle = "rgba(255,255,255,0.9)"; ctx.lineWidth = lw + 2; ctx.stroke(); }
        ctx.strokeStyle = D.mode_colors[String(m)] || "#888"; ctx.lineWidth = lw; ctx.stroke();
      }
    }
    // scale bar (mm), on a white box
    const target = 80 / view.s, p10 = Math.pow(10, Math.floor(Math.log10(target)));
    const bar = [1, 2, 5, 10].map((m) => m * p10).filter((v) => v <= target).pop() || p10;
    ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(6, cssH - 40, Math.max(60, bar * view.s + 12), 34);
    ctx.fillStyle = "#222"; ctx.fillRect(12, cssH - 14, bar * view.s, 4);
    ctx.font = "12px system-ui, sans-serif"; ctx.fillText(fmt(bar, 3) + " mm", 12, cssH - 20);
    canvas.dataset.index = String(k); canvas.dataset.step = String(snaps[k].step);
    canvas.dataset.cracks = String(nshow);
    updateLegend(k, mode, nt, ns);
  }

  function swatch(colour, text) {
    return '<span class="sw" style="background:' + colour + '"></span>' + text;
  }
  function updateLegend(k, mode, nt, ns) {
    const parts = [swatch(D.mode_colors["1"], "tension cracks " + nt), swatch(D.mode_colors["2"], "shear cracks " + ns)];
    if (mode === "fragment") {
      const seen = new Set();
      for (let i = 0; i < N; i++) { const f = FRAG[N * k + i]; if (f >= 0) seen.add(f); }
      parts.push(seen.size + (seen.size === 1 ? " fragment" : " fragments") + " (colours repeat after " +
        D.fragment_colors.length + ")");
    } else if (mode === "sigma_1" || mode === "sigma_3") {
      const sc = D[mode + "_scale"], cols = sc.colors;
      const grad = "linear-gradient(to right," + cols.filter((_, i) => i % 8 === 0).concat([cols[cols.length - 1]]).join(",") + ")";
      parts.push(fmt(sc.lo) + ' <span class="bar" style="background:' + grad + '"></span> ' + fmt(sc.hi) +
        " MPa (1st-99th percentile of all snapshots; red compression)");
    } else if (GRIP) {
      parts.push(swatch(GRIPC, "grips"));
    }
    legend.innerHTML = parts.join(" &nbsp; ");
  }

  function fmt(v, d) {
    if (v === null || v === undefined || !isFinite(v)) return "n/a";
    return Number(v).toPrecision(d || 4).replace(/\.?0+$/, "").replace(/\.?0+e/, "e");
  }

  function setSnapshot(k) {
    cur = Math.max(0, Math.min(S - 1, k | 0));
    scrub.value = String(cur);
    const m = snaps[cur];
    const text = "snapshot " + (cur + 1) + " / " + S + " \u00b7 " + m.label + " \u00b7 step " + m.step +
      " \u00b7 strain " + fmt(m.strain_pct) + " % \u00b7 stress " + fmt(m.stress_mpa) + " MPa \u00b7 " +
      cracksBefore(m.step) + " cracks";
    label.textContent = text; label.dataset.step = String(m.step);
    draw();
    for (const u of charts) u.redraw(false, false);
    hideTip();
  }

  // ---------------------------------------------------------------- hover
  function hideTip() { tip.hidden = true; }
  function showTip(px, py, html) {
    tip.innerHTML = html; tip.hidden = false;
    const w = tip.offsetWidth, h = tip.offsetHeight;
    tip.style.left = Math.min(px + 14, cssW - w - 4) + "px";
    tip.style.top = Math.max(4, Math.min(py + 14, cssH - h - 4)) + "px";
  }
  function segDist2(px, py, x0, y0, x1, y1) {
    const dx = x1 - x0, dy = y1 - y0, L = dx * dx + dy * dy;
    let t = L > 0 ? ((px - x0) * dx + (py - y0) * dy) / L : 0;
    t = Math.max(0, Math.min(1, t));
    const ex = x0 + t * dx - px, ey = y0 + t * dy - py;
    return ex * ex + ey * ey;
  }
  function hover(px, py) {
    const x = wx(px), y = wy(py), k = cur, off = 2 * N * k;
    if (showCracks.checked) {
      const nshow = cracksBefore(snaps[k].step), tol = 4 / view.s;
      let best = -1, bd = tol * tol;
      for (let i = 0; i < nshow; i++) {
        const d2 = segDist2(x, y, CE[4 * i], CE[4 * i + 1], CE[4 * i + 2], CE[4 * i + 3]);
        if (d2 < bd) { bd = d2; best = i; }
      }
      if (best >= 0) {
        const i = best;
        showTip(px, py, "<b>crack</b> (" + (CM[i] === 1 ? "tension" : "shear") + ")<br>formed in step " + (CS[i] + 1) +
          "<br>at x = " + fmt(CX[i]) + " mm, y = " + fmt(CY[i]) + " mm<br>angle " + fmt(CA[i], 3) +
          "\u00b0, length " + fmt(CL[i], 3) + " mm");
        return;
      }
    }
    for (let i = 0; i < N; i++) {
      const dx = x - POS[off + 2 * i], dy = y - POS[off + 2 * i + 1];
      if (dx * dx + dy * dy <= R[i] * R[i]) {
        let t = "<b>ball " + i + "</b><br>radius " + fmt(R[i], 3) + " mm<br>x = " + fmt(POS[off + 2 * i]) +
          " mm, y = " + fmt(POS[off + 2 * i + 1]) + " mm<br>fragment " + (FRAG[N * k + i] < 0 ? "none (never bonded)" : FRAG[N * k + i]);
        if (SIG.sigma_1) t += "<br>\u03c3\u2081 = " + fmt(SIG.sigma_1[N * k + i]) + " MPa, \u03c3\u2083 = " +
          fmt(SIG.sigma_3[N * k + i]) + " MPa<br>(compression positive)";
        if (GRIP && GRIP[i]) t += "<br>grip ball";
        showTip(px, py, t);
        return;
      }
    }
    hideTip();
  }

  // ---------------------------------------------------------------- pan and zoom
  let drag = null;
  canvas.addEventListener("mousedown", (e) => { drag = { x: e.offsetX, y: e.offsetY, cx: view.cx, cy: view.cy }; });
  window.addEventListener("mouseup", () => { drag = null; });
  canvas.addEventListener("mousemove", (e) => {
    if (drag && (e.buttons & 1)) {
      view.cx = drag.cx - (e.offsetX - drag.x) / view.s; view.cy = drag.cy + (e.offsetY - drag.y) / view.s;
      draw(); hideTip(); return;
    }
    hover(e.offsetX, e.offsetY);
  });
  canvas.addEventListener("mouseleave", hideTip);
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const x = wx(e.offsetX), y = wy(e.offsetY), f = Math.exp(-e.deltaY * 0.0015);
    view.s *= f; view.cx = x - (x - view.cx) / f; view.cy = y - (y - view.cy) / f;
    draw();
  }, { passive: false });
  canvas.addEventListener("dblclick", () => { fitView(); draw(); });

  // ---------------------------------------------------------------- playing
  let timer = null;
  function stop() { if (timer) clearInterval(timer); timer = null; playBtn.innerHTML = "&#9654; play"; }
  function play() {
    if (cur >= S - 1) setSnapshot(0);
    playBtn.innerHTML = "&#10074;&#10074; pause";
    timer = setInterval(() => { setSnapshot(cur + 1); if (cur >= S - 1) stop(); }, 1000 / Number(fpsSel.value));
  }
  playBtn.addEventListener("click", () => (timer ? stop() : play()));
  fpsSel.addEventListener("change", () => { if (timer) { stop(); play(); } });
  scrub.addEventListener("input", () => { stop(); setSnapshot(Number(scrub.value)); });
  colourSel.addEventListener("change", draw);
  showCracks.addEventListener("change", draw);
  document.addEventListener("keydown", (e) => {
    if (e.target && e.target.tagName === "SELECT") return;
    if (e.key === "ArrowRight") { stop(); setSnapshot(cur + 1); e.preventDefault(); }
    else if (e.key === "ArrowLeft") { stop(); setSnapshot(cur - 1); e.preventDefault(); }
    else if (e.key === " ") { timer ? stop() : play(); e.preventDefault(); }
  });

  // ---------------------------------------------------------------- curves (uPlot)
  const charts = [];
  function cursorPlugin(yKey) {
    return { hooks: { draw: [(u) => {
      const m = snaps[cur];
      if (m.strain_pct === null) return;
      const c = u.ctx, x = u.valToPos(m.strain_pct, "x", true);
      c.save(); c.strokeStyle = "#1565c0"; c.lineWidth = 1.5 * devicePixelRatio; c.setLineDash([5, 4]);
      c.beginPath(); c.moveTo(x, u.bbox.top); c.lineTo(x, u.bbox.top + u.bbox.height); c.stroke();
      c.setLineDash([]);
      const yv = yKey === "stress" ? m.stress_mpa : (m.sample >= 0 && ser.cracks_total ? ser.cracks_total[m.sample] : null);
      if (yv !== null && yv !== undefined) {
        const y = u.valToPos(yv, "y", true);
        c.fillStyle = "#1565c0"; c.beginPath(); c.arc(x, y, 4.5 * devicePixelRatio, 0, 2 * Math.PI); c.fill();
      }
      c.restore();
    }] } };
  }
  function nearestSnapshot(sample) {
    let best = 0, bd = Infinity;
    for (let k = 0; k < S; k++) { const d = Math.abs(snaps[k].sample - sample); if (d < bd) { bd = d; best = k; } }
    return best;
  }
  function chartWidth(el) { return Math.max(320, Math.min(760, Math.floor(el.getBoundingClientRect().width))); }
  function makeChart(el, title, series, data, yKey, ylabel) {
    const u = new uPlot({
      title: title, width: chartWidth(el), height: 260, plugins: [cursorPlugin(yKey)],
      scales: { x: { time: false } }, legend: { live: true },
      axes: [{ label: "axial strain [%]" }, { label: ylabel, size: 64 }],
      series: [{ label: "strain [%]", value: (u, v) => (v === null ? "--" : fmt(v)) }].concat(series),
    }, data, el);
    u.over.addEventListener("click", () => { if (u.cursor.idx !== null && u.cursor.idx !== undefined) { stop(); setSnapshot(nearestSnapshot(u.cursor.idx)); } });
    charts.push(u);
    return u;
  }
  function buildCharts() {
    if (!ser.strain_pct) return;
    const x = Array.from(ser.strain_pct);
    makeChart(document.getElementById("chart-stress"), "stress against strain",
      [{ label: D.stress_label, stroke: "#111", width: 1.5, value: (u, v) => (v === null ? "--" : fmt(v)) }],
      [x, Array.from(ser.stress_mpa)], "stress", "stress [MPa]");
    if (ser.cracks_total) {
      const s = [{ label: "cracks (all)", stroke: "#1f77b4", width: 1.5 }];
      const data = [x, Array.from(ser.cracks_total)];
      if (ser.cracks_tension) { s.push({ label: "tension", stroke: D.mode_colors["1"], width: 1, dash: [6, 3] }); data.push(Array.from(ser.cracks_tension)); }
      if (ser.cracks_shear) { s.push({ label: "shear", stroke: D.mode_colors["2"], width: 1, dash: [2, 3] }); data.push(Array.from(ser.cracks_shear)); }
      makeChart(document.getElementById("chart-cracks"), "cumulative crack count against strain", s, data, "cracks",
        "cumulative crack count");
    }
  }

  resize();
  buildCharts();
  window.addEventListener("resize", () => {
    resize(); draw();
    for (const u of charts) u.setSize({ width: chartWidth(u.root.parentElement), height: 260 });
  });
  setSnapshot(0);
  // for scripts and tests: show a snapshot; where ball i / crack j is drawn (css px within the canvas)
  window.rockdemViewer = {
    show: setSnapshot, index: () => cur, snapshots: snaps,
    ballScreen: (i) => [sx(POS[2 * N * cur + 2 * i]), sy(POS[2 * N * cur + 2 * i + 1])],
    crackScreen: (j) => [sx(CX[j]), sy(CY[j])],
  };
  document.body.dataset.ready = "1";
})();
