// vfreport: the interactive page of a vfmesh report. Plain JavaScript, no dependency; every
// byte of data comes from the script elements above (see crates/vfreport/src/embed.rs).
//
// Conventions (as the Rust side): cell [i, j] has index j*nx + i, row 0 at the bottom; a cell
// is kept at t iff its clamped fraction >= t; a feature is present iff birth >= t and
// (essential or t > death), compared in double precision; kept cells are 8-connected, void
// cells 4-connected, outside the grid is void. The threshold ranges of constant (b0, b1) are
// dualcomplex's VfDiagram::ranges(), read from the data (a partition of (0, 1], from the top
// down); targets and the arrow keys only choose among them.
'use strict';

(function () {
  const $ = (id) => document.getElementById(id);
  const SVGNS = 'http://www.w3.org/2000/svg';
  const NO_CELL = 0xffffffff;

  // Decoding and the colour map: assets/shared.js.
  const { loadArray, rgb, pack, viridis } = window.vfShared;
  const LUT = new Uint32Array(256);
  for (let k = 0; k < 256; k++) LUT[k] = pack(viridis(k / 255));
  const COL = {
    kept: pack(rgb('#3d4a5c')), void: pack(rgb('#f7f7f7')),
    h0: '#0072b2', h0l: '#56b4e9', h1: '#e69f00', h1l: '#f5d28a', h1ring: '#d55e00',
    above: pack(rgb('#e69f00')), below: pack(rgb('#56b4e9')),
  };

  // ---------------------------------------------------------------- state
  const S = {
    meta: null, nx: 0, ny: 0, n: 0,
    f: null, // clamped fractions per cell (exact mode)
    viewMax: null, viewMean: null, vw: 0, vh: 0, block: 1,
    defects: null,
    dim: null, birth: null, death: null, bcell: null, dcell: null, nf: 0,
    ranges: [], // dualcomplex's VfDiagram::ranges(): partition (0, 1] from the top down
    t: 0.5, b: [0, 0], rangeIndex: -1,
    axis: 'fraction', zoom: 1, win: { i0: 0, j0: 0, w: 1, h: 1 }, center: [0, 0],
    selected: -1, mask: null, highlight: null,
    renderQueued: false, renderedT: NaN, lastRenderMs: NaN, waiters: [],
  };

  const isEssential = (k) => Number.isNaN(S.death[k]);
  const alive = (k, t) => S.birth[k] >= t && (isEssential(k) || t > S.death[k]);
  const persistence = (k) => (isEssential(k) ? Infinity : S.birth[k] - S.death[k]);
  const fmt = (x) => (Number.isFinite(x) ? String(Number(x.toPrecision(6))) : String(x));
  const cellOf = (c) => [c % S.nx, Math.floor(c / S.nx)];
  const cellText = (c) => { const [i, j] = cellOf(c); return '[' + i + ', ' + j + ']'; };

  function bettiAt(t) {
    let b0 = 0, b1 = 0;
    for (let k = 0; k < S.nf; k++) {
      if (S.birth[k] >= t && (Number.isNaN(S.death[k]) || t > S.death[k])) {
        if (S.dim[k] === 0) b0++; else if (S.dim[k] === 1) b1++;
      }
    }
    return [b0, b1];
  }

  // The range holding t (above < t <= at_most), by bisection: the ranges are ordered from
  // the highest down and partition (0, 1], so every valid threshold has one.
  function rangeIndexAt(t) {
    const R = S.ranges;
    let lo = 0, hi = R.length;
    while (lo < hi) { const m = (lo + hi) >> 1; if (t > R[m].above) hi = m; else lo = m + 1; }
    return lo < R.length && t <= R[lo].at_most ? lo : -1;
  }

  // As dualcomplex::BettiRange::{representative_threshold, width}.
  const representative = (r) => 0.5 * (r.above + r.at_most);
  const width = (r) => r.at_most - r.above;
  const rangeText = (r, f = fmt) => '(' + f(r.above) + ', ' + f(r.at_most) + ']';

  // The widest range with (b0, b1); of equal widths the first (highest), as
  // dualcomplex::widest_with and vfmesh mesh --betti.
  function widest(b0, b1) {
    let best = null, bw = -Infinity;
    for (const r of S.ranges) {
      if (r.b0 !== b0 || r.b1 !== b1) continue;
      const w = width(r);
      if (best === null || w > bw) { best = r; bw = w; }
    }
    return best;
  }

  // ---------------------------------------------------------------- threshold
  function validThreshold(t) { return Number.isFinite(t) && t > 0 && t <= 1; }

  function setThreshold(t, source) {
    if (!validThreshold(t)) return false;
    S.t = t;
    S.b = bettiAt(t);
    S.rangeIndex = rangeIndexAt(t);
    $('live-b0').textContent = String(S.b[0]);
    $('live-b1').textContent = String(S.b[1]);
    const r = S.ranges[S.rangeIndex];
    $('live-range').textContent = r ? 'range ' + rangeText(r) : '';
    $('t-caption').textContent = String(t);
    if (source !== 'number') $('t-number').value = String(t);
    if (source !== 'slider') $('t-slider').value = String(t);
    $('t-slider').setAttribute('aria-valuetext', 't = ' + t + ', b0 = ' + S.b[0] + ', b1 = ' + S.b[1]);
    $('t-error').hidden = true;
    $('t-number').removeAttribute('aria-invalid');
    updateCommand();
    updateRangesTable();
    updateBarcodeState();
    drawDiagram();
    drawBettiMarker();
    updateFeatureText();
    scheduleRender();
    return true;
  }

  function scheduleRender() {
    if (S.renderQueued) return;
    S.renderQueued = true;
    requestAnimationFrame(() => {
      S.renderQueued = false;
      const t0 = performance.now();
      renderRetained();
      if (S.selected >= 0 && S.highlightT !== S.t) { computeHighlight(); updateFeatureText(); }
      drawRetainedOverlay();
      S.lastRenderMs = performance.now() - t0;
      S.renderedT = S.t;
      const w = S.waiters; S.waiters = [];
      w.forEach((f) => f());
    });
  }

  function updateCommand() {
    const c = S.meta.command;
    const text = c ? c.prefix + String(S.t) + c.suffix : 'vfmesh mesh INPUT [grid options] --threshold ' + String(S.t) + ' -o mesh.vtu';
    $('command').textContent = text;
  }

  // ---------------------------------------------------------------- views
  // Each view draws an offscreen image of one pixel per view cell (S.vw × S.vh, row 0 at the
  // top = grid row ny − 1) into a display canvas through the window S.win (in grid cells), so
  // that zooming is one drawImage; overlays map cells to display pixels through the same window.
  const views = {};

  function makeView(id) {
    const base = $(id), over = $(id + '-over');
    const src = document.createElement('canvas');
    src.width = S.vw; src.height = S.vh;
    const sctx = src.getContext('2d');
    const img = sctx.createImageData(S.vw, S.vh);
    return { base, over, src, sctx, ctx: base.getContext('2d'), img, px: new Uint32Array(img.data.buffer), octx: over.getContext('2d'), W: 0, H: 0 };
  }

  const cellX = (v, i) => (i - S.win.i0) * v.W / S.win.w;
  const cellY = (v, j) => v.H - (j - S.win.j0) * v.H / S.win.h;

  function blit(v) {
    if (!v.W) return;
    const b = S.block, win = S.win;
    const sw = win.w / b, sh = win.h / b;
    v.ctx.imageSmoothingEnabled = v.W < sw;
    v.ctx.imageSmoothingQuality = 'high';
    v.ctx.clearRect(0, 0, v.W, v.H);
    v.ctx.drawImage(v.src, win.i0 / b, S.vh - (win.j0 + win.h) / b, sw, sh, 0, 0, v.W, v.H);
  }

  // Display size: fit the figure's width and at most 640 px tall, keeping the grid's aspect.
  function layoutViews() {
    const fig = $('field-fig');
    const maxW = Math.max(200, Math.floor(fig.clientWidth - 2));
    const aspect = (S.ny / S.nx);
    let w = maxW, h = Math.round(w * aspect);
    if (h > 640) { h = 640; w = Math.round(h / aspect); }
    const dpr = window.devicePixelRatio || 1;
    for (const v of [views.field, views.retained]) {
      for (const c of [v.base, v.over]) {
        c.style.width = w + 'px'; c.style.height = h + 'px';
        c.width = Math.round(w * dpr); c.height = Math.round(h * dpr);
      }
      v.W = v.base.width; v.H = v.base.height; v.cssW = w; v.cssH = h;
      blit(v);
    }
    drawFieldOverlay();
    drawRetainedOverlay();
  }

  // Zoom z around cell (ci, cj): a window of nx/z × ny/z cells inside the grid.
  function setWindow(z, ci, cj) {
    const w = S.nx / z, h = S.ny / z;
    const i0 = Math.min(Math.max(ci - w / 2, 0), S.nx - w), j0 = Math.min(Math.max(cj - h / 2, 0), S.ny - h);
    S.zoom = z;
    S.win = { i0, j0, w, h };
    S.center = [i0 + w / 2, j0 + h / 2];
    blit(views.field); blit(views.retained);
    drawFieldOverlay(); drawRetainedOverlay();
  }

  function featureCenter(k) {
    const c = S.dim[k] === 1 && S.dcell[k] !== NO_CELL ? S.dcell[k] : S.bcell[k];
    const [i, j] = cellOf(c);
    return [i + 0.5, j + 0.5];
  }

  function renderField(showDefects) {
    const v = views.field, px = v.px, vw = S.vw, vh = S.vh, mean = S.viewMean, d = S.defects;
    for (let j = 0; j < vh; j++) {
      const row = (vh - 1 - j) * vw, src = j * vw;
      for (let i = 0; i < vw; i++) {
        const x = mean[src + i];
        if (showDefects && d) {
          const code = d[src + i];
          const g = 150 + Math.round(80 * x);
          px[row + i] = code & 1 ? COL.above : code & 2 ? COL.below : pack([g, g, g]);
        } else {
          px[row + i] = LUT[Math.round(x * 255)];
        }
      }
    }
    v.sctx.putImageData(v.img, 0, 0);
    blit(v);
  }

  function renderRetained() {
    const v = views.retained, px = v.px, vw = S.vw, vh = S.vh, val = S.viewMax, t = S.t;
    const on = COL.kept, off = COL.void;
    for (let j = 0; j < vh; j++) {
      const row = (vh - 1 - j) * vw, src = j * vw;
      for (let i = 0; i < vw; i++) px[row + i] = val[src + i] >= t ? on : off;
    }
    v.sctx.putImageData(v.img, 0, 0);
    blit(v);
  }

  function drawCurves(v) {
    const ctx = v.octx;
    const len = S.curveLen, xy = S.curveXy;
    const path = new Path2D();
    let p = 0;
    for (let k = 0; k < len.length; k++) {
      for (let m = 0; m < len[k]; m++, p++) {
        const x = cellX(v, xy[2 * p]), y = cellY(v, xy[2 * p + 1]);
        if (m === 0) path.moveTo(x, y); else path.lineTo(x, y);
      }
    }
    const dpr = window.devicePixelRatio || 1;
    ctx.lineJoin = 'round';
    ctx.strokeStyle = 'rgba(255,255,255,0.85)'; ctx.lineWidth = 3 * dpr; ctx.stroke(path);
    ctx.strokeStyle = '#111'; ctx.lineWidth = 1.1 * dpr; ctx.stroke(path);
  }

  function drawFieldOverlay() {
    const v = views.field;
    if (!v || !v.W) return;
    v.octx.clearRect(0, 0, v.W, v.H);
    if ($('show-curves').checked) drawCurves(v);
  }

  // The highlight at display resolution: hatched feature cells (blue: component, orange: hole
  // interior), solid vermilion cells around a hole, a black outline where the highlight ends,
  // and markers on the birth (circle) and death (square) cells.
  function drawRetainedOverlay() {
    const v = views.retained;
    if (!v || !v.W) return;
    const ctx = v.octx, W = v.W, H = v.H, win = S.win;
    ctx.clearRect(0, 0, W, H);
    if ($('show-curves-retained').checked) drawCurves(v);
    const k = S.selected;
    if (k < 0) return;
    const m = S.mask;
    if (m) {
      const img = ctx.getImageData(0, 0, W, H);
      const out = new Uint32Array(img.data.buffer);
      const lab = new Uint8Array(W * H);
      const col = new Int32Array(W);
      for (let x = 0; x < W; x++) col[x] = Math.min(S.nx - 1, Math.floor(win.i0 + (x + 0.5) * win.w / W));
      for (let y = 0; y < H; y++) {
        const j = Math.min(S.ny - 1, Math.floor(win.j0 + (H - y - 0.5) * win.h / H));
        const base = j * S.nx;
        for (let x = 0; x < W; x++) lab[y * W + x] = m[base + col[x]];
      }
      const dim = S.dim[k];
      const c1 = pack(rgb(dim === 0 ? COL.h0 : COL.h1)), c2 = pack(rgb(dim === 0 ? COL.h0l : COL.h1l));
      const ring = pack(rgb(COL.h1ring)), edge = pack([0, 0, 0]);
      for (let y = 0; y < H; y++) {
        for (let x = 0; x < W; x++) {
          const p = y * W + x, l = lab[p];
          if (!l) continue;
          const border = x === 0 || y === 0 || x === W - 1 || y === H - 1 ||
            lab[p - 1] !== l || lab[p + 1] !== l || lab[p - W] !== l || lab[p + W] !== l;
          if (border) out[p] = edge;
          else if (l === 2) out[p] = ring;
          else out[p] = ((x + y) >> 2) & 1 ? c1 : c2;
        }
      }
      ctx.putImageData(img, 0, 0);
    }
    marker(v, S.bcell[k], 'circle');
    if (S.dcell[k] !== NO_CELL) marker(v, S.dcell[k], 'square');
  }

  function marker(v, c, shape) {
    const ctx = v.octx, [i, j] = cellOf(c);
    const sx = v.W / S.win.w, sy = v.H / S.win.h, dpr = window.devicePixelRatio || 1;
    const x = cellX(v, i + 0.5), y = cellY(v, j + 0.5);
    const r = Math.max(7 * dpr, 0.7 * Math.max(sx, sy));
    ctx.beginPath();
    if (shape === 'circle') ctx.arc(x, y, r, 0, 2 * Math.PI); else ctx.rect(x - r, y - r, 2 * r, 2 * r);
    ctx.lineWidth = 4 * dpr; ctx.strokeStyle = '#fff'; ctx.stroke();
    ctx.lineWidth = 2 * dpr; ctx.strokeStyle = '#000'; ctx.stroke();
  }

  function eventCell(v, ev) {
    const rect = v.base.getBoundingClientRect();
    const i = Math.floor(S.win.i0 + (ev.clientX - rect.left) / rect.width * S.win.w);
    const j = Math.floor(S.win.j0 + (rect.bottom - ev.clientY) / rect.height * S.win.h);
    return [i, j];
  }

  function hoverCell(v, ev) {
    const [i, j] = eventCell(v, ev);
    if (i < 0 || j < 0 || i >= S.nx || j >= S.ny) { $('hover').textContent = '\u00a0'; return; }
    let text;
    if (S.f) {
      const c = j * S.nx + i, x = S.f[c];
      text = 'cell [' + i + ', ' + j + ']: fraction ' + x + (x >= S.t ? ' (kept at t)' : ' (not kept at t)');
      if (S.defects && S.block === 1) text += S.defects[c] & 1 ? '; raw fraction above 1 (overlap)' : S.defects[c] & 2 ? '; raw fraction below 0 (reversed)' : '';
    } else {
      const bi = Math.floor(i / S.block), bj = Math.floor(j / S.block), b = bj * S.vw + bi;
      text = 'block of cells near [' + i + ', ' + j + ']: max fraction ' + S.viewMax[b] + ', mean ' + fmt(S.viewMean[b]);
    }
    if (S.zoom > 1) text += ' · click to centre the zoom here';
    $('hover').textContent = text;
  }

  // ---------------------------------------------------------------- highlight (flood fill)
  // S.mask: 1 = the component's cells or the hole's void cells, 2 = kept cells around a hole.
  // Buffers are allocated once; the cell lists are read from the mask only when asked for.
  function computeHighlight() {
    const k = S.selected;
    S.highlight = null;
    S.highlightT = S.t;
    if (k < 0 || !S.f || !alive(k, S.t)) { S.mask = null; return; }
    const nx = S.nx, ny = S.ny, f = S.f, t = S.t, n = S.n;
    if (!S.hmask) { S.hmask = new Uint8Array(n); S.hstack = new Int32Array(n); S.hlist = new Int32Array(n); }
    const m = S.hmask, stack = S.hstack, list = S.hlist;
    m.fill(0);
    S.mask = m;
    let top = 0, count = 0;
    if (S.dim[k] === 0) {
      const seed = S.bcell[k];
      if (!(f[seed] >= t)) { S.mask = null; return; }
      m[seed] = 1; stack[top++] = seed;
      while (top > 0) {
        const c = stack[--top];
        count++;
        const i = c % nx, j = (c - i) / nx;
        const j0 = j > 0 ? j - 1 : 0, j1 = j < ny - 1 ? j + 1 : j, i0 = i > 0 ? i - 1 : 0, i1 = i < nx - 1 ? i + 1 : i;
        for (let jj = j0; jj <= j1; jj++) {
          for (let d = jj * nx + i0, e = jj * nx + i1; d <= e; d++) {
            if (m[d] === 0 && f[d] >= t) { m[d] = 1; stack[top++] = d; }
          }
        }
      }
      S.highlight = { kind: 'component', interior: count, boundary: 0 };
      return;
    }
    const seed = S.dcell[k];
    if (seed === NO_CELL || f[seed] >= t) { S.mask = null; return; }
    let border = false;
    m[seed] = 1; stack[top++] = seed;
    while (top > 0) {
      const c = stack[--top];
      list[count++] = c;
      const i = c % nx, j = (c - i) / nx;
      if (i === 0 || j === 0 || i === nx - 1 || j === ny - 1) border = true;
      if (i > 0 && m[c - 1] === 0 && f[c - 1] < t) { m[c - 1] = 1; stack[top++] = c - 1; }
      if (i < nx - 1 && m[c + 1] === 0 && f[c + 1] < t) { m[c + 1] = 1; stack[top++] = c + 1; }
      if (j > 0 && m[c - nx] === 0 && f[c - nx] < t) { m[c - nx] = 1; stack[top++] = c - nx; }
      if (j < ny - 1 && m[c + nx] === 0 && f[c + nx] < t) { m[c + nx] = 1; stack[top++] = c + nx; }
    }
    if (border) { S.mask = null; S.highlight = { kind: 'none', interior: 0, boundary: 0 }; return; }
    let around = 0;
    for (let q = 0; q < count; q++) {
      const c = list[q], i = c % nx, j = (c - i) / nx;
      const j0 = j > 0 ? j - 1 : 0, j1 = j < ny - 1 ? j + 1 : j, i0 = i > 0 ? i - 1 : 0, i1 = i < nx - 1 ? i + 1 : i;
      for (let jj = j0; jj <= j1; jj++) {
        for (let d = jj * nx + i0, e = jj * nx + i1; d <= e; d++) {
          if (m[d] === 0 && f[d] >= t) { m[d] = 2; around++; }
        }
      }
    }
    S.highlight = { kind: 'hole', interior: count, boundary: around };
  }

  // The highlighted cells as increasing index lists (for automation; O(cells)).
  function highlightLists() {
    if (!S.highlight) return null;
    const interior = [], boundary = [];
    if (S.mask) for (let c = 0; c < S.n; c++) { if (S.mask[c] === 1) interior.push(c); else if (S.mask[c] === 2) boundary.push(c); }
    return { kind: S.highlight.kind, t: S.highlightT, interior, boundary };
  }

  function select(k) {
    S.selected = k;
    computeHighlight();
    if (k >= 0 && S.zoom > 1) { const [ci, cj] = featureCenter(k); setWindow(S.zoom, ci, cj); }
    drawRetainedOverlay();
    drawDiagram();
    updateBarcodeState();
    updateFeatureText();
  }

  function featureName(k) { return S.dim[k] === 0 ? 'H0 component' : 'H1 hole'; }

  function updateFeatureText() {
    const k = S.selected;
    const go = $('feature-go'), clear = $('feature-clear');
    if (k < 0) {
      $('feature-text').textContent = 'Click a point of the diagram or a bar of the barcode (or focus a bar and press Enter).';
      go.hidden = true; clear.hidden = true;
      return;
    }
    clear.hidden = false;
    const ess = isEssential(k);
    let s = featureName(k) + ' #' + k + ': born at fraction ' + S.birth[k] + ' (cell ' + cellText(S.bcell[k]) + '), ' +
      (ess ? 'never dies (the essential component)' : 'dies at ' + S.death[k] + ' (cell ' + cellText(S.dcell[k]) + ')') +
      '; persistence ' + (ess ? '∞' : fmt(persistence(k))) + '. ';
    if (!alive(k, S.t)) {
      s += 'Not present at t = ' + S.t + ': it is present for ' + (ess ? '' : S.death[k] + ' < ') + 't ≤ ' + S.birth[k] + '.';
      go.hidden = false;
    } else {
      go.hidden = true;
      const h = S.highlight;
      if (!S.f) s += 'Present at t = ' + S.t + '. This report holds only block summaries of the grid: the birth (circle) and death (square) cells are marked, cells are not highlighted.';
      else if (h && h.kind === 'component') s += 'At t = ' + S.t + ': ' + h.interior + ' kept cells (hatched blue).';
      else if (h && h.kind === 'hole') s += 'At t = ' + S.t + ': ' + h.interior + ' void cells inside (hatched orange), ' + h.boundary + ' kept cells around them (vermilion).';
      else s += 'At t = ' + S.t + ' its void region reaches the border (no hole).';
    }
    $('feature-text').textContent = s;
  }

  // ---------------------------------------------------------------- plots
  const U = (v) => (S.axis === 'fraction' ? v : 1 - v);

  const D = { size: 380, L: 46, R: 12, T: 16, B: 40, strip: 24, bg: null, pts: null, xy: null };

  function diagramGeometry() {
    const dpr = window.devicePixelRatio || 1;
    const c = $('diagram');
    c.width = D.size * dpr; c.height = D.size * dpr;
    c.style.width = D.size + 'px'; c.style.height = D.size + 'px';
    D.dpr = dpr;
    // Plot square for u in [0, 1]; the strip for deaths that never come sits beyond it.
    D.x0 = D.L; D.x1 = D.size - D.R;
    const frac = S.axis === 'fraction';
    D.y0 = frac ? D.size - D.B - D.strip : D.size - D.B; // u = 0
    D.y1 = frac ? D.T : D.T + D.strip;                    // u = 1
    D.yNever = frac ? D.size - D.B - D.strip / 2 : D.T + D.strip / 2;
  }
  const DX = (u) => D.x0 + u * (D.x1 - D.x0);
  const DY = (u) => D.y0 + u * (D.y1 - D.y0);

  function pointXY(k) { return [DX(U(S.birth[k])), isEssential(k) ? D.yNever : DY(U(S.death[k]))]; }

  function buildDiagram() {
    diagramGeometry();
    const mk = () => { const c = document.createElement('canvas'); c.width = D.size * D.dpr; c.height = D.size * D.dpr; const x = c.getContext('2d'); x.scale(D.dpr, D.dpr); return [c, x]; };
    const [bg, b] = mk();
    b.fillStyle = '#fff'; b.fillRect(0, 0, D.size, D.size);
    b.fillStyle = '#f0f0f4';
    b.fillRect(D.x0, S.axis === 'fraction' ? D.y0 : D.T, D.x1 - D.x0, D.strip);
    b.strokeStyle = '#999'; b.lineWidth = 1;
    b.strokeRect(D.x0, Math.min(D.y0, D.y1), D.x1 - D.x0, Math.abs(D.y0 - D.y1));
    b.setLineDash([2, 3]); b.beginPath(); b.moveTo(DX(0), DY(0)); b.lineTo(DX(1), DY(1)); b.stroke(); b.setLineDash([]);
    b.fillStyle = '#5b5b63'; b.font = '11px sans-serif'; b.textAlign = 'center';
    for (let q = 0; q <= 4; q++) {
      const u = q / 4;
      b.fillText(String(u), DX(u), D.size - D.B + 14);
      b.textAlign = 'right'; b.fillText(String(u), D.x0 - 4, DY(u) + 4); b.textAlign = 'center';
    }
    const frac = S.axis === 'fraction';
    b.fillText(frac ? 'birth (fraction)' : 'birth: 1 − fraction', (D.x0 + D.x1) / 2, D.size - 6);
    b.save(); b.translate(12, (D.y0 + D.y1) / 2); b.rotate(-Math.PI / 2);
    b.fillText(frac ? 'death (fraction)' : 'death: 1 − fraction', 0, 0); b.restore();
    b.textAlign = 'right'; b.fillText('never', D.x0 - 4, D.yNever + 4);
    const [pts, p] = mk();
    D.xy = new Float64Array(2 * S.nf);
    // Less persistent first, so the persistent points are on top.
    const order = Array.from({ length: S.nf }, (_, k) => k).sort((a, b2) => persistence(a) - persistence(b2));
    const shown = [$('show-h0').checked, $('show-h1').checked];
    for (const k of order) {
      const [x, y] = pointXY(k);
      D.xy[2 * k] = x; D.xy[2 * k + 1] = y;
      if (!shown[S.dim[k]]) continue;
      p.beginPath();
      if (S.dim[k] === 0) p.arc(x, y, 3, 0, 2 * Math.PI);
      else { p.moveTo(x, y - 3.6); p.lineTo(x + 3.6, y); p.lineTo(x, y + 3.6); p.lineTo(x - 3.6, y); p.closePath(); }
      p.fillStyle = S.dim[k] === 0 ? COL.h0 : COL.h1; p.fill();
      p.lineWidth = 0.6; p.strokeStyle = 'rgba(0,0,0,0.55)'; p.stroke();
    }
    D.bg = bg; D.pts = pts;
  }

  function drawDiagram() {
    if (!D.bg) return;
    const c = $('diagram'), ctx = c.getContext('2d');
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(D.bg, 0, 0);
    ctx.scale(D.dpr, D.dpr);
    // Present features: birth >= t (toward u(1)), death < t (toward "never").
    const xt = DX(U(S.t)), yt = DY(U(S.t));
    const xb = DX(U(1)), yn = S.axis === 'fraction' ? D.y0 + D.strip : D.y1 - D.strip;
    ctx.fillStyle = 'rgba(255, 226, 120, 0.35)';
    ctx.fillRect(Math.min(xt, xb), Math.min(yt, yn), Math.abs(xb - xt), Math.abs(yn - yt));
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(D.pts, 0, 0);
    ctx.scale(D.dpr, D.dpr);
    ctx.strokeStyle = '#1d1d1f'; ctx.lineWidth = 1.2;
    ctx.beginPath(); ctx.moveTo(xt, Math.min(D.y0, D.y1) - (S.axis === 'fraction' ? 0 : D.strip)); ctx.lineTo(xt, Math.max(D.y0, D.y1) + (S.axis === 'fraction' ? D.strip : 0));
    ctx.moveTo(D.x0, yt); ctx.lineTo(D.x1, yt); ctx.stroke();
    ctx.fillStyle = '#1d1d1f'; ctx.font = '11px sans-serif'; ctx.textAlign = 'left';
    ctx.fillText('t = ' + fmt(S.t), Math.min(xt + 3, D.x1 - 60), D.T - 4 + (S.axis === 'fraction' ? 12 : 0));
    const k = S.selected;
    if (k >= 0) {
      const x = D.xy[2 * k], y = D.xy[2 * k + 1];
      ctx.beginPath(); ctx.arc(x, y, 8, 0, 2 * Math.PI);
      ctx.lineWidth = 3.5; ctx.strokeStyle = '#fff'; ctx.stroke();
      ctx.lineWidth = 2; ctx.strokeStyle = '#000'; ctx.stroke();
    }
  }

  // The feature a click at `ev` picks among the dimensions shown: of the points within 4 px the most persistent (points
  // of nearly equal birth and death overlap), else the nearest within `radius`.
  function nearestPoint(ev, radius) {
    const rect = $('diagram').getBoundingClientRect();
    const x = ev.clientX - rect.left, y = ev.clientY - rect.top;
    let best = -1, bd = radius * radius, close = -1;
    const shown = [$('show-h0').checked, $('show-h1').checked];
    for (let k = 0; k < S.nf; k++) {
      if (!shown[S.dim[k]]) continue;
      const dx = D.xy[2 * k] - x, dy = D.xy[2 * k + 1] - y, d = dx * dx + dy * dy;
      if (d <= 16 && (close < 0 || persistence(k) > persistence(close))) close = k;
      if (d < bd) { bd = d; best = k; }
    }
    return close >= 0 ? close : best;
  }

  function svg(tag, attrs, parent) {
    const e = document.createElementNS(SVGNS, tag);
    for (const [a, v] of Object.entries(attrs)) e.setAttribute(a, v);
    if (parent) parent.appendChild(e);
    return e;
  }

  const BC = { W: 380, L: 10, R: 12, T: 8, row: 6, gap: 18, bars: [] };

  function buildBarcode() {
    const root = $('barcode');
    root.replaceChildren();
    const n = S.meta.barcode_features;
    const byDim = [0, 1].map((d) => {
      const ks = [];
      for (let k = 0; k < S.nf; k++) if (S.dim[k] === d) ks.push(k);
      ks.sort((a, b) => persistence(b) - persistence(a) || a - b);
      return ks.slice(0, n);
    });
    const X = (u) => BC.L + u * (BC.W - BC.L - BC.R);
    let y = BC.T;
    BC.bars = [];
    const titles = ['H0: components', 'H1: holes'];
    for (const d of [0, 1]) {
      const total = S.dim.filter((x) => x === d).length;
      svg('text', { x: BC.L, y: y + 10 }, root).textContent = titles[d] + ' (' + byDim[d].length + ' most persistent of ' + total + ')';
      y += 16;
      for (const k of byDim[d]) {
        const g = svg('g', { class: 'bar', role: 'button', tabindex: '0', 'data-feature': String(k), 'data-dim': String(d) }, root);
        const ess = isEssential(k);
        g.setAttribute('aria-label', featureName(k) + ' #' + k + ': born at ' + fmt(S.birth[k]) + (ess ? ', never dies' : ', dies at ' + fmt(S.death[k])) + ', persistence ' + (ess ? 'infinite' : fmt(persistence(k))));
        svg('rect', { class: 'hit', x: 0, y: y - 1, width: BC.W, height: BC.row, fill: 'transparent' }, g);
        const ub = U(S.birth[k]);
        const ud = ess ? (S.axis === 'fraction' ? 0 : 1) : U(S.death[k]);
        const [a, b] = [Math.min(ub, ud), Math.max(ub, ud)];
        const seg = svg('rect', { class: 'seg', x: X(a), y: y, width: Math.max(1.5, X(b) - X(a)), height: BC.row - 2, fill: d === 0 ? COL.h0 : COL.h1 }, g);
        if (d === 1) seg.setAttribute('stroke', '#8a5a00'), seg.setAttribute('stroke-width', '0.5');
        if (ess) svg('text', { x: S.axis === 'fraction' ? X(0) + 1 : X(1) - 8, y: y + 5, style: 'font-size:8px;fill:#fff' }, g).textContent = '∞';
        svg('title', {}, g).textContent = g.getAttribute('aria-label');
        g.addEventListener('click', () => select(k));
        g.addEventListener('keydown', (ev) => { if (ev.key === 'Enter' || ev.key === ' ') { ev.preventDefault(); select(k); } });
        BC.bars.push({ k, g });
        y += BC.row;
      }
      y += BC.gap - BC.row;
    }
    const H = y + 20;
    root.setAttribute('height', String(H));
    root.setAttribute('viewBox', '0 0 ' + BC.W + ' ' + H);
    svg('line', { x1: X(0), x2: X(1), y1: H - 18, y2: H - 18, stroke: '#999' }, root);
    for (let q = 0; q <= 4; q++) svg('text', { x: X(q / 4), y: H - 5, 'text-anchor': 'middle' }, root).textContent = String(q / 4);
    BC.line = svg('line', { x1: 0, x2: 0, y1: BC.T, y2: H - 18, stroke: '#1d1d1f', 'stroke-width': 1.2, 'pointer-events': 'none' }, root);
    BC.X = X;
    updateBarcodeState();
  }

  function updateBarcodeState() {
    if (!BC.line) return;
    const x = BC.X(U(S.t));
    BC.line.setAttribute('x1', x); BC.line.setAttribute('x2', x);
    for (const { k, g } of BC.bars) {
      g.classList.toggle('dead', !alive(k, S.t));
      g.classList.toggle('selected', k === S.selected);
      g.setAttribute('aria-pressed', k === S.selected ? 'true' : 'false');
    }
  }

  const BT = { W: 380, H: 380, L: 40, R: 12, T: 14, B: 40 };

  function buildBetti() {
    const root = $('betti');
    root.replaceChildren();
    const X = (u) => BT.L + u * (BT.W - BT.L - BT.R);
    let bmax = 1;
    for (const r of S.ranges) bmax = Math.max(bmax, r.b0, r.b1);
    const Y = (b) => BT.H - BT.B - (b / bmax) * (BT.H - BT.B - BT.T);
    BT.X = X; BT.Y = Y;
    svg('rect', { x: BT.L, y: BT.T, width: BT.W - BT.L - BT.R, height: BT.H - BT.B - BT.T, fill: 'none', stroke: '#999' }, root);
    for (const [d, colour, dash] of [[0, COL.h0, ''], [1, COL.h1, '5 3']]) {
      // The ranges partition (0, 1] from the top down: one step each, from fraction 1 (the
      // first range's top) to 0 (the last range's bottom).
      if (!S.ranges.length) continue;
      const b = (r) => (d === 0 ? r.b0 : r.b1);
      let path = 'M' + X(U(S.ranges[0].at_most)).toFixed(2) + ',' + Y(b(S.ranges[0])).toFixed(2);
      for (const r of S.ranges) path += 'V' + Y(b(r)).toFixed(2) + 'H' + X(U(r.above)).toFixed(2);
      svg('path', { d: path, fill: 'none', stroke: colour, 'stroke-width': 1.6, 'stroke-dasharray': dash, 'data-dim': String(d) }, root);
    }
    for (let q = 0; q <= 4; q++) svg('text', { x: X(q / 4), y: BT.H - BT.B + 14, 'text-anchor': 'middle' }, root).textContent = String(q / 4);
    svg('text', { x: BT.L - 4, y: BT.T + 8, 'text-anchor': 'end' }, root).textContent = String(bmax);
    svg('text', { x: BT.L - 4, y: BT.H - BT.B + 3, 'text-anchor': 'end' }, root).textContent = '0';
    svg('text', { x: (BT.L + BT.W) / 2, y: BT.H - 8, 'text-anchor': 'middle' }, root).textContent =
      (S.axis === 'fraction' ? 'threshold t' : '1 − t') + ' · b0 solid blue, b1 dashed orange';
    BT.line = svg('line', { y1: BT.T, y2: BT.H - BT.B, stroke: '#1d1d1f', 'stroke-width': 1.2 }, root);
    BT.d0 = svg('circle', { r: 4, fill: COL.h0, stroke: '#000' }, root);
    BT.d1 = svg('rect', { width: 7, height: 7, fill: COL.h1, stroke: '#000' }, root);
    drawBettiMarker();
  }

  function drawBettiMarker() {
    if (!BT.line) return;
    const x = BT.X(U(S.t));
    BT.line.setAttribute('x1', x); BT.line.setAttribute('x2', x);
    BT.d0.setAttribute('cx', x); BT.d0.setAttribute('cy', BT.Y(S.b[0]));
    BT.d1.setAttribute('x', x - 3.5); BT.d1.setAttribute('y', BT.Y(S.b[1]) - 3.5);
  }

  function setAxis(axis) {
    S.axis = axis;
    document.querySelectorAll('.axis-name').forEach((e) => { e.textContent = axis === 'fraction' ? '(fraction)' : '(1 − fraction, as the note\u2019s figure 3)'; });
    buildDiagram(); buildBarcode(); buildBetti(); drawDiagram();
  }

  // ---------------------------------------------------------------- ranges table and targets
  // The table is virtual: only the rows in view (and a margin) are in the document, between
  // two spacer rows, so that thousands of ranges cost nothing per slider move.
  const ROW_H = 24, BOX_H = 300;

  function rangeRow(k) {
    const r = S.ranges[k];
    const tr = document.createElement('tr');
    tr.setAttribute('aria-rowindex', String(k + 2));
    if (k === S.rangeIndex) { tr.classList.add('current'); tr.setAttribute('aria-current', 'true'); }
    const cells = [fmt(r.above), fmt(r.at_most), fmt(width(r)), r.b0, r.b1];
    for (const c of cells) { const td = document.createElement('td'); td.textContent = String(c); tr.appendChild(td); }
    const td = document.createElement('td');
    const b = document.createElement('button');
    b.type = 'button'; b.textContent = 'use';
    b.setAttribute('aria-label', 'Use t = ' + representative(r) + ' (b0 = ' + r.b0 + ', b1 = ' + r.b1 + ')');
    b.addEventListener('click', () => setThreshold(representative(r), 'range'));
    td.appendChild(b);
    tr.appendChild(td);
    tr.title = 'above ' + r.above + ', at most ' + r.at_most;
    return tr;
  }

  function spacer(h) {
    const tr = document.createElement('tr');
    tr.className = 'spacer'; tr.setAttribute('aria-hidden', 'true');
    const td = document.createElement('td');
    td.colSpan = 6; td.style.height = h + 'px';
    tr.appendChild(td);
    return tr;
  }

  function renderRangeRows(force) {
    const box = $('ranges-scroll'), N = S.ranges.length;
    const first = Math.max(0, Math.min(N, Math.floor(box.scrollTop / ROW_H) - 8));
    const last = Math.min(N, first + Math.ceil(BOX_H / ROW_H) + 16);
    if (!force && first === S.rowFirst && last === S.rowLast) return;
    S.rowFirst = first; S.rowLast = last;
    const rows = [spacer(first * ROW_H)];
    for (let k = first; k < last; k++) rows.push(rangeRow(k));
    rows.push(spacer((N - last) * ROW_H));
    $('ranges').tBodies[0].replaceChildren(...rows);
  }

  function buildRanges() {
    $('ranges').setAttribute('aria-rowcount', String(S.ranges.length + 1));
    const box = $('ranges-scroll');
    box.style.height = Math.min(BOX_H, ROW_H * (S.ranges.length + 1) + 4) + 'px';
    box.addEventListener('scroll', () => renderRangeRows(false), { passive: true });
    S.shownRange = -2;
    renderRangeRows(true);
  }

  function updateRangesTable() {
    if (S.shownRange === S.rangeIndex) return;
    S.shownRange = S.rangeIndex;
    const box = $('ranges-scroll'), k = S.rangeIndex;
    if (k >= 0) {
      // Header row included: row k starts at (k + 1) * ROW_H.
      const top = (k + 1) * ROW_H;
      if (top < box.scrollTop + ROW_H || top + ROW_H > box.scrollTop + BOX_H) box.scrollTop = Math.max(0, top - BOX_H / 2);
    }
    renderRangeRows(true);
  }

  function buildTargets() {
    const pairs = new Map();
    for (const r of S.ranges) {
      const key = r.b0 + ',' + r.b1;
      if (!pairs.has(key)) pairs.set(key, widest(r.b0, r.b1));
    }
    // Widest first; equally wide pairs in the order of their first range (sort is stable).
    const list = [...pairs.entries()].sort((a, b) => width(b[1]) - width(a[1]));
    const sel = $('target');
    const first = document.createElement('option');
    first.value = ''; first.textContent = 'choose (' + list.length + ' achievable, widest first)';
    const opts = [first];
    for (const [key, r] of list) {
      const o = document.createElement('option');
      o.value = key;
      o.textContent = '(' + r.b0 + ', ' + r.b1 + '): ' + rangeText(r) + ', width ' + fmt(width(r));
      opts.push(o);
    }
    sel.replaceChildren(...opts);
  }

  function jumpTo(b0, b1) {
    const msg = $('target-msg');
    const r = widest(b0, b1);
    if (!r) { msg.textContent = 'No threshold gives b0 = ' + b0 + ', b1 = ' + b1 + ' (see the select for the achievable pairs).'; return false; }
    const t = representative(r);
    setThreshold(t, 'target');
    msg.textContent = 'Widest range with b0 = ' + b0 + ', b1 = ' + b1 + ': ' + rangeText(r, String) + ', t = ' + t + '.';
    $('target-b0').value = String(b0); $('target-b1').value = String(b1);
    return true;
  }

  // ---------------------------------------------------------------- wiring
  function wire() {
    window.vfShared.wireThreshold($, S, setThreshold, representative);
    $('target').addEventListener('change', (ev) => {
      const v = ev.target.value;
      if (!v) return;
      const [b0, b1] = v.split(',').map(Number);
      jumpTo(b0, b1);
    });
    $('target-go').addEventListener('click', () => {
      const b0 = Number($('target-b0').value), b1 = Number($('target-b1').value);
      if (!Number.isInteger(b0) || !Number.isInteger(b1) || b0 < 0 || b1 < 0 || $('target-b0').value === '' || $('target-b1').value === '') {
        $('target-msg').textContent = 'Give b0 and b1 as whole numbers ≥ 0.';
        return;
      }
      jumpTo(b0, b1);
    });
    window.vfShared.wireCopy($);
    $('show-curves').addEventListener('change', drawFieldOverlay);
    $('show-curves-retained').addEventListener('change', drawRetainedOverlay);
    $('show-defects').addEventListener('change', (ev) => { renderField(ev.target.checked); });
    $('axis').addEventListener('change', (ev) => setAxis(ev.target.value));
    for (const id of ['show-h0', 'show-h1']) $(id).addEventListener('change', () => { buildDiagram(); drawDiagram(); });
    $('diagram').addEventListener('click', (ev) => { const k = nearestPoint(ev, 8); if (k >= 0) select(k); });
    $('diagram').addEventListener('mousemove', (ev) => {
      const k = nearestPoint(ev, 8);
      $('diagram-hover').textContent = k < 0 ? '\u00a0' : featureName(k) + ' #' + k + ': birth ' + fmt(S.birth[k]) + ', death ' + (isEssential(k) ? 'never' : fmt(S.death[k])) + ', persistence ' + (isEssential(k) ? '∞' : fmt(persistence(k)));
    });
    $('feature-clear').addEventListener('click', () => select(-1));
    $('feature-go').addEventListener('click', () => {
      const k = S.selected;
      if (k < 0) return;
      setThreshold(isEssential(k) ? S.birth[k] : 0.5 * (S.birth[k] + S.death[k]), 'feature');
    });
    for (const v of [views.field, views.retained]) {
      v.base.addEventListener('mousemove', (ev) => hoverCell(v, ev));
      v.base.addEventListener('click', (ev) => { if (S.zoom > 1) { const [i, j] = eventCell(v, ev); setWindow(S.zoom, i + 0.5, j + 0.5); } });
    }
    $('zoom').addEventListener('change', (ev) => {
      const z = Number(ev.target.value);
      const [ci, cj] = S.selected >= 0 ? featureCenter(S.selected) : S.center;
      setWindow(z, ci, cj);
    });
    let pending = null;
    new ResizeObserver(() => { clearTimeout(pending); pending = setTimeout(layoutViews, 60); }).observe($('field-fig'));
    for (const id of ['t-slider', 't-number', 'target', 'target-b0', 'target-b1', 'target-go', 'copy', 'zoom']) $(id).disabled = false;
  }

  // Block views of exact fractions: a block is kept when any of its cells is (max), the field
  // shows the mean.
  function blockViews() {
    const { nx, ny, block: k, vw, vh } = S;
    const mx = new Float64Array(vw * vh).fill(-Infinity), sum = new Float64Array(vw * vh), cnt = new Float64Array(vw * vh);
    const dv = S.defects ? new Uint8Array(vw * vh) : null;
    for (let j = 0; j < ny; j++) {
      const bj = Math.floor(j / k) * vw;
      for (let i = 0; i < nx; i++) {
        const b = bj + Math.floor(i / k), x = S.f[j * nx + i];
        if (x > mx[b]) mx[b] = x;
        sum[b] += x; cnt[b] += 1;
        if (dv) dv[b] |= S.defects[j * nx + i];
      }
    }
    for (let b = 0; b < sum.length; b++) sum[b] /= cnt[b];
    S.viewMax = mx; S.viewMean = sum;
    if (dv) S.viewDefects = dv;
  }

  async function main() {
    if (new Uint8Array(new Uint16Array([1]).buffer)[0] !== 1) throw new Error('this page needs a little-endian machine');
    const meta = JSON.parse($('vf-meta').textContent);
    S.meta = meta;
    S.nx = meta.nx; S.ny = meta.ny; S.n = meta.nx * meta.ny;
    S.block = meta.block; S.vw = meta.view[0]; S.vh = meta.view[1];
    const names = Object.keys(meta.arrays);
    const arrays = {};
    await Promise.all(names.map(async (name) => { arrays[name] = await loadArray(name, meta.arrays[name]); }));
    S.dim = arrays.dim; S.birth = arrays.birth; S.death = arrays.death; S.bcell = arrays.birth_cell; S.dcell = arrays.death_cell;
    S.nf = S.dim.length;
    S.ranges = Array.from(arrays.range_at_most, (at_most, k) => ({
      at_most, above: arrays.range_above[k], b0: arrays.range_b0[k], b1: arrays.range_b1[k],
    }));
    const initial = arrays.scalars[0];
    S.curveLen = arrays.curve_len; S.curveXy = arrays.curve_xy;
    S.defects = arrays.defects || null;
    if (meta.exact) {
      S.f = arrays.fractions;
      if (S.block === 1) { S.viewMax = S.f; S.viewMean = S.f; } else blockViews();
    } else {
      S.viewMax = arrays.block_max; S.viewMean = arrays.block_mean;
    }
    if (S.viewDefects) S.defects = S.viewDefects;

    const h0 = S.dim.filter((d) => d === 0).length;
    $('summary').textContent = meta.nx + ' × ' + meta.ny + ' cells over [' + meta.bbox.map(fmt).join(', ') + ']; ' +
      h0 + ' components and ' + (S.nf - h0) + ' holes with nonzero persistence (' + meta.zero_persistence[0] + ' + ' + meta.zero_persistence[1] +
      ' zero-persistence pairs left out); ' + S.ranges.length + ' threshold ranges. Curves: ' + meta.curve_points[0] + ' input points drawn with ' +
      meta.curve_points[1] + ' (Douglas–Peucker, tolerance ' + meta.curve_tolerance + ' cell).';
    if (S.block > 1) {
      const note = $('view-note');
      note.hidden = false;
      note.textContent = 'Downsampled view: each pixel is a block of ' + S.block + ' × ' + S.block + ' cells (' + S.vw + ' × ' + S.vh + ' pixels); a block is drawn kept when any of its cells is kept, the field shows the block mean. ' +
        (meta.exact ? 'Highlights and b0, b1 are computed on the exact cells.' : 'This report embeds only these block summaries (the grid exceeds the exact-embedding limit): b0 and b1 are exact (from the diagram), feature cells are not highlighted, their birth and death cells are marked.');
    }
    const d = meta.defects;
    if (d.above_one + d.below_zero > 0) {
      const note = $('defects-note');
      note.hidden = false;
      note.textContent = 'Input defects: ' + d.above_one + ' cells with raw fraction above 1 (overlaps; highest ' + d.max_raw + ') and ' + d.below_zero +
        ' below 0 (reversed pieces; lowest ' + d.min_raw + '). Fractions are clamped to [0, 1] for the filtration and every threshold; tick "input defects" to see where.';
      $('show-defects-label').hidden = false;
    }
    const bar = $('colorbar').getContext('2d');
    for (let x = 0; x < 256; x++) { const c = viridis(x / 255); bar.fillStyle = 'rgb(' + c.join(',') + ')'; bar.fillRect(x, 0, 1, 12); }

    views.field = makeView('field');
    views.retained = makeView('retained');
    S.win = { i0: 0, j0: 0, w: S.nx, h: S.ny }; S.center = [S.nx / 2, S.ny / 2];
    renderField(false);
    buildRanges();
    buildTargets();
    setAxis('fraction');
    wire();
    layoutViews();
    setThreshold(initial, 'init');
  }

  // Read-only hooks for automation (the browser test): what the page shows, where to click.
  window.vfreport = {
    ready: null,
    state: () => ({ t: S.t, b0: S.b[0], b1: S.b[1], rangeIndex: S.rangeIndex, selected: S.selected, renderedT: S.renderedT, lastRenderMs: S.lastRenderMs, axis: S.axis, zoom: S.zoom, win: { ...S.win } }),
    highlight: highlightLists,
    diagramPoint: (k) => { const r = $('diagram').getBoundingClientRect(); return { x: r.left + D.xy[2 * k], y: r.top + D.xy[2 * k + 1] }; },
    rendered: () => new Promise((resolve) => { if (!S.renderQueued && S.renderedT === S.t) resolve(); else { S.waiters.push(resolve); scheduleRender(); } }),
    // Pixels of the field view drawn as input defects: [raw > 1, raw < 0].
    defectPixels: () => {
      const v = views.field, data = new Uint32Array(v.sctx.getImageData(0, 0, S.vw, S.vh).data.buffer);
      let above = 0, below = 0;
      for (const p of data) { if (p === COL.above) above++; else if (p === COL.below) below++; }
      return [above, below];
    },
    // Kept pixels of the retained view as drawn: count and FNV-1a of their cell indices.
    keptPixels: () => {
      const v = views.retained, data = new Uint32Array(v.sctx.getImageData(0, 0, S.vw, S.vh).data.buffer);
      let count = 0, h = 0x811c9dc5;
      for (let j = 0; j < S.vh; j++) {
        for (let i = 0; i < S.vw; i++) {
          if (data[(S.vh - 1 - j) * S.vw + i] !== COL.kept) continue;
          const c = j * S.vw + i;
          count++;
          for (let s = 0; s < 32; s += 8) { h ^= (c >>> s) & 0xff; h = Math.imul(h, 0x01000193) >>> 0; }
        }
      }
      return { count, fnv: h >>> 0 };
    },
  };
  window.vfreport.ready = main().then(() => true, (err) => {
    const e = $('load-error');
    e.hidden = false;
    e.textContent = 'This report could not be shown: ' + err.message;
    console.error(err);
    return false;
  });
})();
