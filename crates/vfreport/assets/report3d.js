// vfreport: the interactive page of a vfmesh 3D report. Plain JavaScript, no dependency;
// every byte of data comes from the script elements above (format: crates/vfreport/src/
// embed.rs and volume.rs), decoded by assets/shared.js.
//
// Conventions (as the Rust side): voxel [i, j, k] has index (k*ny + j)*nx + i; a voxel is
// retained at t iff its clamped fraction >= t; a feature is present iff birth >= t and
// (essential or t > death), compared in double precision: dualcomplex's VfDiagram3::betti.
// The threshold ranges of constant (b0, b1, b2) are VfDiagram3::ranges(), read from the data
// (a partition of (0, 1], from the top down); targets and the arrow keys only choose among
// them. Nothing topological is computed here but those counts.
'use strict';

(function () {
  const $ = (id) => document.getElementById(id);
  const SVGNS = 'http://www.w3.org/2000/svg';
  const NO_CELL = 0xffffffff;
  const { loadData, rgb, pack, viridis } = window.vfShared;

  const DIM_COLOUR = ['#0072b2', '#e69f00', '#009e73'];
  const DIM_NAME = ['H0 component', 'H1 tunnel', 'H2 cavity'];
  const LUT = new Uint32Array(256), FADED = new Uint32Array(256);
  for (let k = 0; k < 256; k++) {
    const c = viridis(k / 255);
    LUT[k] = pack(c);
    // Not retained: the colour mixed three quarters toward a pale grey, so the retained
    // voxels stand out and the field stays readable.
    FADED[k] = pack(c.map((x, q) => Math.round(0.2 * x + 0.8 * [236, 234, 240][q])));
  }

  // ---------------------------------------------------------------- state
  const S = {
    meta: null, nx: 0, ny: 0, nz: 0, f: null,
    dim: null, birth: null, death: null, bcell: null, dcell: null, nf: 0,
    ranges: [], // VfDiagram3::ranges(): a partition of (0, 1] from the top down
    t: 0.5, b: [0, 0, 0], rangeIndex: -1,
    axis: 'z', slice: 0, selected: -1,
    renderQueued: false, renderedKey: '', lastRenderMs: NaN, waiters: [],
  };

  const isEssential = (k) => Number.isNaN(S.death[k]);
  const alive = (k, t) => S.birth[k] >= t && (isEssential(k) || t > S.death[k]);
  const persistence = (k) => (isEssential(k) ? Infinity : S.birth[k] - S.death[k]);
  const fmt = (x) => (Number.isFinite(x) ? String(Number(x.toPrecision(6))) : String(x));
  const voxelOf = (c) => [c % S.nx, Math.floor(c / S.nx) % S.ny, Math.floor(c / (S.nx * S.ny))];
  const voxelText = (c) => '[' + voxelOf(c).join(', ') + ']';

  // VfDiagram3::betti: per dimension, the features with birth >= t and (no death or
  // t > death); dimensions above 2 are not counted.
  function bettiAt(t) {
    const b = [0, 0, 0];
    for (let k = 0; k < S.nf; k++) {
      if (S.dim[k] <= 2 && S.birth[k] >= t && (Number.isNaN(S.death[k]) || t > S.death[k])) b[S.dim[k]]++;
    }
    return b;
  }

  // The range holding t (above < t <= at_most), by bisection over the partition.
  function rangeIndexAt(t) {
    const R = S.ranges;
    let lo = 0, hi = R.length;
    while (lo < hi) { const m = (lo + hi) >> 1; if (t > R[m].above) hi = m; else lo = m + 1; }
    return lo < R.length && t <= R[lo].at_most ? lo : -1;
  }

  // As dualcomplex::BettiRange3::{representative_threshold, width}.
  const representative = (r) => 0.5 * (r.above + r.at_most);
  const width = (r) => r.at_most - r.above;
  const rangeText = (r, f = fmt) => '(' + f(r.above) + ', ' + f(r.at_most) + ']';
  const triple = (b) => '(' + b.join(', ') + ')';

  // The widest range with (b0, b1, b2); of equal widths the first (highest), as
  // dualcomplex::widest_with3 and vfmesh mesh --betti.
  function widest(b) {
    let best = null;
    for (const r of S.ranges) {
      if (r.b[0] !== b[0] || r.b[1] !== b[1] || r.b[2] !== b[2]) continue;
      if (best === null || width(r) > width(best)) best = r;
    }
    return best;
  }

  // ---------------------------------------------------------------- threshold
  const validThreshold = (t) => Number.isFinite(t) && t > 0 && t <= 1;

  function setThreshold(t, source) {
    if (!validThreshold(t)) return false;
    S.t = t;
    S.b = bettiAt(t);
    S.rangeIndex = rangeIndexAt(t);
    for (let d = 0; d < 3; d++) $('live-b' + d).textContent = String(S.b[d]);
    const r = S.ranges[S.rangeIndex];
    $('live-range').textContent = r ? 'range ' + rangeText(r) + ' of ' + S.ranges.length : '';
    $('t-caption').textContent = String(t);
    if (source !== 'number') $('t-number').value = String(t);
    if (source !== 'slider') $('t-slider').value = String(t);
    $('t-slider').setAttribute('aria-valuetext', 't = ' + t + ', (b0, b1, b2) = ' + triple(S.b));
    $('t-error').hidden = true;
    $('t-number').removeAttribute('aria-invalid');
    const c = S.meta.command;
    $('command').textContent = c ? c.prefix + String(t) + c.suffix : 'vfmesh mesh INPUT [grid options] --threshold ' + String(t) + ' -o mesh.vtu';
    drawDiagram();
    drawBettiMarker();
    updateFeatureText();
    scheduleRender();
    return true;
  }

  // ---------------------------------------------------------------- the slice
  // The slice's image columns and rows: across z, i right and j up; across y, i right and k
  // up; across x, j right and k up.
  const AXES = {
    z: { n: () => S.nz, w: () => S.nx, h: () => S.ny, names: ['i', 'j', 'k'], world: [0, 1, 2], voxel: (a, b, s) => [a, b, s] },
    y: { n: () => S.ny, w: () => S.nx, h: () => S.nz, names: ['i', 'k', 'j'], world: [0, 2, 1], voxel: (a, b, s) => [a, s, b] },
    x: { n: () => S.nx, w: () => S.ny, h: () => S.nz, names: ['j', 'k', 'i'], world: [1, 2, 0], voxel: (a, b, s) => [s, a, b] },
  };
  const index = ([i, j, k]) => (k * S.ny + j) * S.nx + i;
  const V = { L: 52, R: 10, T: 10, B: 44, cw: 1, ch: 1, W: 0, H: 0, src: null, kept: null };
  const WORLD = ['x', 'y', 'z'];
  const plural = (n, one, many) => n + ' ' + (n === 1 ? one : many);

  function sliceAxisCoord(c) { const v = voxelOf(c); return v[{ x: 0, y: 1, z: 2 }[S.axis]]; }

  function layoutSlice() {
    const ax = AXES[S.axis], w = ax.w(), h = ax.h();
    const fig = $('slice-fig');
    const maxW = Math.max(240, fig.clientWidth - 4 - V.L - V.R), maxH = 620;
    // Voxels drawn in proportion to their size in the world.
    const cell = [0, 1, 2].map((q) => (S.meta.bbox[q + 3] - S.meta.bbox[q]) / [S.nx, S.ny, S.nz][q]);
    const sx = cell[ax.world[0]], sy = cell[ax.world[1]];
    const scale = Math.min(maxW / (w * sx), maxH / (h * sy));
    V.cw = scale * sx; V.ch = scale * sy;
    V.W = Math.round(w * V.cw); V.H = Math.round(h * V.ch);
    const c = $('slice-view'), dpr = window.devicePixelRatio || 1;
    const cssW = V.L + V.W + V.R, cssH = V.T + V.H + V.B;
    c.style.width = cssW + 'px'; c.style.height = cssH + 'px';
    c.width = Math.round(cssW * dpr); c.height = Math.round(cssH * dpr);
    V.dpr = dpr;
    V.src = document.createElement('canvas');
    V.src.width = w; V.src.height = h;
    V.img = V.src.getContext('2d').createImageData(w, h);
    V.px = new Uint32Array(V.img.data.buffer);
    V.kept = new Uint8Array(w * h);
    S.renderedKey = '';
    scheduleRender();
  }

  function setSliceAxis(axis, slice) {
    S.axis = axis;
    const ax = AXES[axis], n = ax.n();
    $('slice-axis').value = axis;
    $('slice-name').textContent = ax.names[2];
    for (const id of ['slice', 'slice-number']) $(id).max = String(n - 1);
    $('slice-of').textContent = '0 … ' + (n - 1) + ' (' + WORLD[ax.world[2]] + ' from ' + fmt(S.meta.bbox[ax.world[2]]) + ' to ' + fmt(S.meta.bbox[ax.world[2] + 3]) + ')';
    layoutSlice();
    setSlice(slice === undefined ? Math.floor(n / 2) : slice);
  }

  function setSlice(s) {
    const n = AXES[S.axis].n();
    if (!Number.isInteger(s) || s < 0 || s >= n) return false;
    S.slice = s;
    $('slice').value = String(s);
    $('slice-number').value = String(s);
    scheduleRender();
    return true;
  }

  function scheduleRender() {
    if (S.renderQueued) return;
    S.renderQueued = true;
    requestAnimationFrame(() => {
      S.renderQueued = false;
      const t0 = performance.now();
      renderSlice();
      S.lastRenderMs = performance.now() - t0;
      S.renderedKey = renderKey();
      const w = S.waiters; S.waiters = [];
      w.forEach((f) => f());
    });
  }
  const renderKey = () => S.axis + ':' + S.slice + ':' + S.t + ':' + S.selected;

  const X0 = () => V.L, Y0 = () => V.T + V.H; // the slice's lower left corner, css px

  function renderSlice() {
    if (!V.src) return;
    const ax = AXES[S.axis], w = ax.w(), h = ax.h(), s = S.slice, t = S.t, f = S.f;
    const px = V.px, kept = V.kept;
    for (let b = 0; b < h; b++) {
      const row = (h - 1 - b) * w;
      for (let a = 0; a < w; a++) {
        const x = f[index(ax.voxel(a, b, s))];
        const on = x >= t;
        kept[b * w + a] = on ? 1 : 0;
        px[row + a] = (on ? LUT : FADED)[Math.round(x * 255)];
      }
    }
    V.src.getContext('2d').putImageData(V.img, 0, 0);
    const c = $('slice-view'), ctx = c.getContext('2d');
    ctx.setTransform(V.dpr, 0, 0, V.dpr, 0, 0);
    ctx.clearRect(0, 0, c.width, c.height);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(V.src, X0(), V.T, V.W, V.H);
    // The edge of the retained voxels: between a retained and a faded voxel, and where a
    // retained voxel meets the slice's border.
    const path = new Path2D();
    const xa = (a) => X0() + a * V.W / w, yb = (b) => Y0() - b * V.H / h;
    for (let b = 0; b < h; b++) {
      for (let a = 0; a < w; a++) {
        const on = kept[b * w + a];
        const right = a + 1 < w ? kept[b * w + a + 1] : 0, up = b + 1 < h ? kept[(b + 1) * w + a] : 0;
        if (on !== right && (on || a + 1 < w)) { path.moveTo(xa(a + 1), yb(b)); path.lineTo(xa(a + 1), yb(b + 1)); }
        if (on !== up && (on || b + 1 < h)) { path.moveTo(xa(a), yb(b + 1)); path.lineTo(xa(a + 1), yb(b + 1)); }
        if (on && a === 0) { path.moveTo(xa(0), yb(b)); path.lineTo(xa(0), yb(b + 1)); }
        if (on && b === 0) { path.moveTo(xa(a), yb(0)); path.lineTo(xa(a + 1), yb(0)); }
      }
    }
    ctx.lineWidth = Math.max(1, Math.min(2, V.cw / 5)); ctx.strokeStyle = '#000'; ctx.stroke(path);
    ctx.strokeStyle = '#888'; ctx.lineWidth = 1; ctx.strokeRect(X0() - 0.5, V.T - 0.5, V.W + 1, V.H + 1);
    drawSliceAxes(ctx, ax, w, h);
    // The selected feature's voxels, when on this slice.
    const k = S.selected;
    S.marked = { birth: false, death: false };
    if (k >= 0) {
      for (const [cellIndex, shape, key] of [[S.bcell[k], 'circle', 'birth'], [S.dcell[k], 'square', 'death']]) {
        if (cellIndex === NO_CELL || sliceAxisCoord(cellIndex) !== s) continue;
        const v = voxelOf(cellIndex), ab = sliceAB(v);
        markVoxel(ctx, xa(ab[0] + 0.5), yb(ab[1] + 0.5), shape);
        S.marked[key] = true;
      }
    }
  }

  // Voxel [i, j, k] in the slice's columns and rows.
  function sliceAB([i, j, k]) { return S.axis === 'z' ? [i, j] : S.axis === 'y' ? [i, k] : [j, k]; }

  function markVoxel(ctx, x, y, shape) {
    const r = Math.max(7, 0.75 * Math.max(V.cw, V.ch));
    ctx.beginPath();
    if (shape === 'circle') ctx.arc(x, y, r, 0, 2 * Math.PI); else ctx.rect(x - r, y - r, 2 * r, 2 * r);
    ctx.lineWidth = 4.5; ctx.strokeStyle = '#fff'; ctx.stroke();
    ctx.lineWidth = 2.2; ctx.strokeStyle = '#d00000'; ctx.stroke();
  }

  // Tick positions in cells: 0, the last, and round quarter points between, without crowding.
  function ticks(n, px) {
    const out = [0];
    const step = [1, 2, 4, 5, 8, 10, 16, 20, 25, 32, 50, 64, 100, 128, 200, 256, 500, 1000].find((s) => s * px / n >= 40 && s >= n / 8) || n;
    for (let q = step; q < n - 1; q += step) if ((n - 1 - q) * px / n >= 24) out.push(q);
    if (n > 1) out.push(n - 1);
    return out;
  }

  function drawSliceAxes(ctx, ax, w, h) {
    ctx.fillStyle = '#5b5b63'; ctx.font = '11px sans-serif'; ctx.strokeStyle = '#888'; ctx.lineWidth = 1;
    ctx.textAlign = 'center'; ctx.textBaseline = 'top';
    for (const a of ticks(w, V.W)) {
      const x = X0() + (a + 0.5) * V.W / w;
      ctx.beginPath(); ctx.moveTo(x, Y0()); ctx.lineTo(x, Y0() + 4); ctx.stroke();
      ctx.fillText(String(a), x, Y0() + 6);
    }
    ctx.textAlign = 'right'; ctx.textBaseline = 'middle';
    for (const b of ticks(h, V.H)) {
      const y = Y0() - (b + 0.5) * V.H / h;
      ctx.beginPath(); ctx.moveTo(X0(), y); ctx.lineTo(X0() - 4, y); ctx.stroke();
      ctx.fillText(String(b), X0() - 6, y);
    }
    ctx.fillStyle = '#1d1d1f'; ctx.font = '12px sans-serif';
    ctx.textAlign = 'center'; ctx.textBaseline = 'alphabetic';
    ctx.fillText(ax.names[0] + ' (' + WORLD[ax.world[0]] + ' →)', X0() + V.W / 2, Y0() + 36);
    ctx.save(); ctx.translate(14, V.T + V.H / 2); ctx.rotate(-Math.PI / 2);
    ctx.fillText(ax.names[1] + ' (' + WORLD[ax.world[1]] + ' →)', 0, 0); ctx.restore();
  }

  function eventVoxel(ev) {
    const r = $('slice-view').getBoundingClientRect(), ax = AXES[S.axis];
    const a = Math.floor((ev.clientX - r.left - X0()) / V.W * ax.w());
    const b = Math.floor((r.top + Y0() - ev.clientY) / V.H * ax.h());
    if (a < 0 || b < 0 || a >= ax.w() || b >= ax.h()) return null;
    return ax.voxel(a, b, S.slice);
  }

  function hover(ev) {
    const v = eventVoxel(ev);
    if (!v) { $('hover').textContent = '\u00a0'; return; }
    const c = index(v), x = S.f[c];
    let text = 'voxel [' + v.join(', ') + ']: fraction ' + x + (x >= S.t ? ' (retained at t)' : ' (not retained at t)');
    if (S.defects) text += S.defects[c] & 1 ? '; raw fraction above 1 (overlap)' : S.defects[c] & 2 ? '; raw fraction below 0 (reversed)' : '';
    $('hover').textContent = text;
  }

  // ---------------------------------------------------------------- the selected feature
  function select(k) {
    S.selected = k;
    if (k >= 0) setSlice(sliceAxisCoord(S.bcell[k]));
    drawDiagram();
    updateFeatureText();
    scheduleRender();
  }

  function updateFeatureText() {
    const k = S.selected;
    const buttons = ['feature-go', 'feature-birth', 'feature-death', 'feature-clear'].map($);
    if (k < 0) {
      $('feature-text').textContent = 'Click a point of the persistence diagram: the slice moves to the feature\u2019s birth voxel.';
      buttons.forEach((b) => { b.hidden = true; });
      return;
    }
    const ess = isEssential(k);
    let s = DIM_NAME[S.dim[k]] + ' #' + k + ': born at fraction ' + S.birth[k] + ' (voxel ' + voxelText(S.bcell[k]) + ', circled), ' +
      (ess ? 'never dies (the essential component)' : 'dies at ' + S.death[k] + ' (voxel ' + voxelText(S.dcell[k]) + ', squared)') +
      '; persistence ' + (ess ? '∞' : fmt(persistence(k))) + '. ';
    s += alive(k, S.t) ? 'Present at t = ' + S.t + '.' : 'Not present at t = ' + S.t + ': it is present for ' + (ess ? '' : S.death[k] + ' < ') + 't ≤ ' + S.birth[k] + '.';
    $('feature-text').textContent = s;
    buttons[0].hidden = alive(k, S.t);
    buttons[1].hidden = false;
    buttons[2].hidden = ess;
    buttons[3].hidden = false;
  }

  // ---------------------------------------------------------------- the diagram
  const D = { size: 400, L: 52, R: 12, T: 14, B: 44, strip: 24, xy: null };

  function diagramGeometry() {
    const dpr = window.devicePixelRatio || 1, c = $('diagram');
    c.width = D.size * dpr; c.height = D.size * dpr;
    c.style.width = D.size + 'px'; c.style.height = D.size + 'px';
    D.dpr = dpr;
    D.x0 = D.L; D.x1 = D.size - D.R;
    D.y0 = D.size - D.B - D.strip; // death = 0
    D.y1 = D.T;                    // death = 1
    D.yNever = D.size - D.B - D.strip / 2;
  }
  const DX = (u) => D.x0 + u * (D.x1 - D.x0);
  const DY = (u) => D.y0 + u * (D.y1 - D.y0);

  function buildDiagram() {
    diagramGeometry();
    const mk = () => { const c = document.createElement('canvas'); c.width = D.size * D.dpr; c.height = D.size * D.dpr; const x = c.getContext('2d'); x.scale(D.dpr, D.dpr); return [c, x]; };
    const [bg, b] = mk();
    b.fillStyle = '#fff'; b.fillRect(0, 0, D.size, D.size);
    b.fillStyle = '#f0f0f4'; b.fillRect(D.x0, D.y0, D.x1 - D.x0, D.strip);
    b.strokeStyle = '#999'; b.lineWidth = 1;
    b.strokeRect(D.x0, D.y1, D.x1 - D.x0, D.y0 + D.strip - D.y1);
    b.setLineDash([2, 3]); b.beginPath(); b.moveTo(DX(0), DY(0)); b.lineTo(DX(1), DY(1)); b.stroke(); b.setLineDash([]);
    b.fillStyle = '#5b5b63'; b.font = '11px sans-serif';
    for (let q = 0; q <= 4; q++) {
      const u = q / 4;
      b.textAlign = 'center'; b.fillText(String(u), DX(u), D.size - D.B + 14);
      b.textAlign = 'right'; b.fillText(String(u), D.x0 - 5, DY(u) + 4);
    }
    b.textAlign = 'right'; b.fillText('never', D.x0 - 5, D.yNever + 4);
    b.fillStyle = '#1d1d1f'; b.font = '12px sans-serif'; b.textAlign = 'center';
    b.fillText('birth (fraction at which it appears)', (D.x0 + D.x1) / 2, D.size - 10);
    b.save(); b.translate(13, (D.y0 + D.y1) / 2); b.rotate(-Math.PI / 2);
    b.fillText('death (fraction)', 0, 0); b.restore();
    const [pts, p] = mk();
    D.xy = new Float64Array(2 * S.nf);
    const shown = [0, 1, 2].map((d) => $('show-h' + d).checked);
    // Higher dimensions (fewer points) on top; within one, the persistent points last.
    const order = Array.from({ length: S.nf }, (_, k) => k).sort((a, c) => S.dim[a] - S.dim[c] || persistence(a) - persistence(c));
    for (const k of order) {
      const x = DX(S.birth[k]), y = isEssential(k) ? D.yNever : DY(S.death[k]);
      D.xy[2 * k] = x; D.xy[2 * k + 1] = y;
      const d = S.dim[k];
      if (d > 2 || !shown[d]) continue;
      p.beginPath();
      if (d === 0) p.arc(x, y, 3.2, 0, 2 * Math.PI);
      else if (d === 1) { p.moveTo(x, y - 4); p.lineTo(x + 4, y); p.lineTo(x, y + 4); p.lineTo(x - 4, y); p.closePath(); }
      else p.rect(x - 3.2, y - 3.2, 6.4, 6.4);
      p.fillStyle = DIM_COLOUR[d]; p.fill();
      p.lineWidth = 0.6; p.strokeStyle = 'rgba(0,0,0,0.6)'; p.stroke();
    }
    D.bg = bg; D.pts = pts;
  }

  function drawDiagram() {
    if (!D.bg) return;
    const c = $('diagram'), ctx = c.getContext('2d');
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(D.bg, 0, 0);
    ctx.scale(D.dpr, D.dpr);
    // The features present at t: birth >= t, death < t (or never): the shaded quadrant.
    const xt = DX(S.t), yt = DY(S.t);
    ctx.fillStyle = 'rgba(255, 226, 120, 0.35)';
    ctx.fillRect(xt, yt, DX(1) - xt, D.y0 + D.strip - yt);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(D.pts, 0, 0);
    ctx.scale(D.dpr, D.dpr);
    ctx.strokeStyle = '#1d1d1f'; ctx.lineWidth = 1.2;
    ctx.beginPath(); ctx.moveTo(xt, D.y1); ctx.lineTo(xt, D.y0 + D.strip); ctx.moveTo(D.x0, yt); ctx.lineTo(D.x1, yt); ctx.stroke();
    ctx.fillStyle = '#1d1d1f'; ctx.font = '11px sans-serif'; ctx.textAlign = xt > D.x1 - 70 ? 'right' : 'left';
    ctx.fillText('t = ' + fmt(S.t), xt > D.x1 - 70 ? xt - 4 : xt + 4, D.y1 + 12);
    const k = S.selected;
    if (k >= 0) {
      ctx.beginPath(); ctx.arc(D.xy[2 * k], D.xy[2 * k + 1], 8, 0, 2 * Math.PI);
      ctx.lineWidth = 3.5; ctx.strokeStyle = '#fff'; ctx.stroke();
      ctx.lineWidth = 2; ctx.strokeStyle = '#d00000'; ctx.stroke();
    }
  }

  // The feature a click picks among the dimensions shown: of the points within 4 px the most
  // persistent (near-diagonal points overlap), else the nearest within `radius`.
  function nearestPoint(ev, radius) {
    const rect = $('diagram').getBoundingClientRect();
    const x = ev.clientX - rect.left, y = ev.clientY - rect.top;
    let best = -1, bd = radius * radius, close = -1;
    const shown = [0, 1, 2].map((d) => $('show-h' + d).checked);
    for (let k = 0; k < S.nf; k++) {
      if (S.dim[k] > 2 || !shown[S.dim[k]]) continue;
      const dx = D.xy[2 * k] - x, dy = D.xy[2 * k + 1] - y, d = dx * dx + dy * dy;
      if (d <= 16 && (close < 0 || persistence(k) > persistence(close))) close = k;
      if (d < bd) { bd = d; best = k; }
    }
    return close >= 0 ? close : best;
  }

  // ---------------------------------------------------------------- the Betti curve
  function svg(tag, attrs, parent) {
    const e = document.createElementNS(SVGNS, tag);
    for (const [a, v] of Object.entries(attrs)) e.setAttribute(a, v);
    if (parent) parent.appendChild(e);
    return e;
  }

  const BT = { W: 400, H: 300, L: 52, R: 12, T: 12, B: 44 };

  function buildBetti() {
    const root = $('betti');
    root.replaceChildren();
    const X = (u) => BT.L + u * (BT.W - BT.L - BT.R);
    let bmax = 1;
    for (const r of S.ranges) bmax = Math.max(bmax, r.b[0], r.b[1], r.b[2]);
    // Counts up to 12 on a linear scale; above, log(1 + b), so small b1 and b2 stay visible
    // beside thousands of components.
    const log = bmax > 12;
    const s = (b) => (log ? Math.log1p(b) / Math.log1p(bmax) : b / bmax);
    const Y = (b) => BT.H - BT.B - s(b) * (BT.H - BT.B - BT.T);
    BT.X = X; BT.Y = Y;
    $('betti-scale').textContent = log ? '(count axis logarithmic: log(1 + b))' : '';
    svg('rect', { x: BT.L, y: BT.T, width: BT.W - BT.L - BT.R, height: BT.H - BT.B - BT.T, fill: 'none', stroke: '#999' }, root);
    const counts = log ? [0, 1, 10, 100, 1000, 10000, 100000, 1000000].filter((b) => b <= bmax) : Array.from({ length: bmax + 1 }, (_, b) => b).filter((b) => bmax <= 6 || b % Math.ceil(bmax / 6) === 0);
    if (!counts.includes(bmax)) counts.push(bmax);
    for (const b of counts) {
      svg('line', { x1: BT.L - 4, x2: BT.L, y1: Y(b), y2: Y(b), stroke: '#999' }, root);
      if (b === bmax || Y(b) - Y(bmax) > 14) svg('text', { x: BT.L - 6, y: Y(b) + 4, 'text-anchor': 'end' }, root).textContent = String(b);
    }
    for (let q = 0; q <= 4; q++) {
      svg('line', { x1: X(q / 4), x2: X(q / 4), y1: BT.H - BT.B, y2: BT.H - BT.B + 4, stroke: '#999' }, root);
      svg('text', { x: X(q / 4), y: BT.H - BT.B + 16, 'text-anchor': 'middle' }, root).textContent = String(q / 4);
    }
    svg('text', { x: (BT.L + BT.W - BT.R) / 2, y: BT.H - 8, 'text-anchor': 'middle', class: 'title' }, root).textContent = 'threshold t (retained: fraction ≥ t)';
    const yl = svg('text', { x: 0, y: 0, 'text-anchor': 'middle', class: 'title', transform: 'translate(14,' + ((BT.T + BT.H - BT.B) / 2) + ') rotate(-90)' }, root);
    yl.textContent = 'Betti number';
    // One step per range, from fraction 1 (the first range's top) to 0 (the last's bottom);
    // wider lines underneath so that coinciding steps stay visible.
    const style = [[3.4, ''], [2.4, '6 3'], [2.4, '1.5 2.5']];
    for (const d of [0, 1, 2]) {
      if (!S.ranges.length) continue;
      let path = 'M' + X(S.ranges[0].at_most).toFixed(2) + ',' + Y(S.ranges[0].b[d]).toFixed(2);
      for (const r of S.ranges) path += 'V' + Y(r.b[d]).toFixed(2) + 'H' + X(r.above).toFixed(2);
      svg('path', { d: path, fill: 'none', stroke: DIM_COLOUR[d], 'stroke-width': style[d][0], 'stroke-dasharray': style[d][1], 'data-dim': String(d) }, root);
    }
    BT.line = svg('line', { y1: BT.T, y2: BT.H - BT.B, stroke: '#1d1d1f', 'stroke-width': 1.2 }, root);
    BT.dots = [0, 1, 2].map((d) => svg('circle', { r: 4, fill: DIM_COLOUR[d], stroke: '#000' }, root));
    drawBettiMarker();
  }

  function drawBettiMarker() {
    if (!BT.line) return;
    const x = BT.X(S.t);
    BT.line.setAttribute('x1', x); BT.line.setAttribute('x2', x);
    BT.dots.forEach((dot, d) => { dot.setAttribute('cx', x); dot.setAttribute('cy', BT.Y(S.b[d])); });
  }

  // ---------------------------------------------------------------- targets
  function buildTargets() {
    const seen = new Map();
    for (const r of S.ranges) {
      const key = r.b.join(',');
      if (!seen.has(key)) seen.set(key, widest(r.b));
    }
    // Widest first; equally wide ones in the order of their first range (sort is stable).
    const list = [...seen.entries()].sort((a, b) => width(b[1]) - width(a[1]));
    const first = document.createElement('option');
    first.value = ''; first.textContent = 'choose (' + list.length + ' achievable, widest first)';
    const opts = [first];
    for (const [key, r] of list) {
      const o = document.createElement('option');
      o.value = key;
      o.textContent = triple(r.b) + ': ' + rangeText(r) + ', width ' + fmt(width(r));
      opts.push(o);
    }
    $('target').replaceChildren(...opts);
  }

  function jumpTo(b) {
    const msg = $('target-msg'), r = widest(b);
    if (!r) { msg.textContent = 'No threshold gives (b0, b1, b2) = ' + triple(b) + ' (see the select for the achievable ones).'; return false; }
    const t = representative(r);
    setThreshold(t, 'target');
    msg.textContent = 'Widest range with ' + triple(b) + ': ' + rangeText(r, String) + ', t = ' + t + '.';
    b.forEach((x, d) => { $('target-b' + d).value = String(x); });
    return true;
  }

  // ---------------------------------------------------------------- wiring
  function wire() {
    window.vfShared.wireThreshold($, S, setThreshold, representative);
    $('target').addEventListener('change', (ev) => { if (ev.target.value) jumpTo(ev.target.value.split(',').map(Number)); });
    $('target-go').addEventListener('click', () => {
      const fields = [0, 1, 2].map((d) => $('target-b' + d).value);
      const b = fields.map(Number);
      if (fields.some((v) => v.trim() === '') || !b.every((x) => Number.isInteger(x) && x >= 0)) {
        $('target-msg').textContent = 'Give b0, b1 and b2 as whole numbers ≥ 0.';
        return;
      }
      jumpTo(b);
    });
    window.vfShared.wireCopy($);
    $('slice-axis').addEventListener('change', (ev) => {
      const k = S.selected;
      S.axis = ev.target.value;
      setSliceAxis(ev.target.value, k >= 0 ? sliceAxisCoord(S.bcell[k]) : undefined);
    });
    $('slice').addEventListener('input', (ev) => setSlice(Number(ev.target.value)));
    $('slice-number').addEventListener('change', (ev) => setSlice(Number(ev.target.value)));
    $('slice-view').addEventListener('mousemove', hover);
    for (const d of [0, 1, 2]) $('show-h' + d).addEventListener('change', () => { buildDiagram(); drawDiagram(); });
    $('diagram').addEventListener('click', (ev) => { const k = nearestPoint(ev, 8); if (k >= 0) select(k); });
    $('diagram').addEventListener('mousemove', (ev) => {
      const k = nearestPoint(ev, 8);
      $('diagram-hover').textContent = k < 0 ? '\u00a0' : DIM_NAME[S.dim[k]] + ' #' + k + ': birth ' + fmt(S.birth[k]) + ', death ' +
        (isEssential(k) ? 'never' : fmt(S.death[k])) + ', persistence ' + (isEssential(k) ? '∞' : fmt(persistence(k))) + ' · birth voxel ' + voxelText(S.bcell[k]);
    });
    $('feature-clear').addEventListener('click', () => select(-1));
    $('feature-go').addEventListener('click', () => {
      const k = S.selected;
      if (k >= 0) setThreshold(isEssential(k) ? S.birth[k] : 0.5 * (S.birth[k] + S.death[k]), 'feature');
    });
    $('feature-birth').addEventListener('click', () => { if (S.selected >= 0) setSlice(sliceAxisCoord(S.bcell[S.selected])); });
    $('feature-death').addEventListener('click', () => {
      const k = S.selected;
      if (k >= 0 && S.dcell[k] !== NO_CELL) setSlice(sliceAxisCoord(S.dcell[k]));
    });
    let pending = null;
    new ResizeObserver(() => { clearTimeout(pending); pending = setTimeout(layoutSlice, 60); }).observe($('slice-fig'));
    for (const id of ['t-slider', 't-number', 'target', 'target-b0', 'target-b1', 'target-b2', 'target-go', 'copy', 'slice-axis', 'slice', 'slice-number']) $(id).disabled = false;
  }

  async function main() {
    const { meta, arrays } = await loadData();
    if (meta.kind !== 'volume') throw new Error('not a volumetric report');
    S.meta = meta;
    [S.nx, S.ny, S.nz] = meta.shape;
    S.f = arrays.fractions;
    S.defects = arrays.defects || null;
    S.dim = arrays.dim; S.birth = arrays.birth; S.death = arrays.death; S.bcell = arrays.birth_cell; S.dcell = arrays.death_cell;
    S.nf = S.dim.length;
    S.ranges = Array.from(arrays.range_at_most, (at_most, k) => ({
      at_most, above: arrays.range_above[k], b: [arrays.range_b0[k], arrays.range_b1[k], arrays.range_b2[k]],
    }));
    const [n0, n1, n2] = meta.features, z = meta.zero_persistence;
    $('summary').textContent = S.nx + ' × ' + S.ny + ' × ' + S.nz + ' voxels over [' + meta.bbox.slice(0, 3).map(fmt).join(', ') + '] – [' +
      meta.bbox.slice(3).map(fmt).join(', ') + ']; ' + plural(n0, 'component', 'components') + ', ' + plural(n1, 'tunnel', 'tunnels') + ' and ' +
      plural(n2, 'cavity', 'cavities') + ' with nonzero persistence (' + z.join(' + ') + ' zero-persistence pairs left out); ' +
      plural(S.ranges.length, 'threshold range', 'threshold ranges') + ' of constant (b0, b1, b2).';
    const d = meta.defects;
    if (d.above_one + d.below_zero > 0) {
      const note = $('defects-note');
      note.hidden = false;
      note.textContent = 'Input defects: ' + d.above_one + ' voxels with raw fraction above 1 (overlaps; highest ' + d.max_raw + ') and ' + d.below_zero +
        ' below 0 (reversed pieces; lowest ' + d.min_raw + '). Fractions are clamped to [0, 1] for the filtration and every threshold; hovering a voxel says whether it is one.';
    }
    const bar = $('colorbar').getContext('2d');
    for (let x = 0; x < 256; x++) { const c = viridis(x / 255); bar.fillStyle = 'rgb(' + c.join(',') + ')'; bar.fillRect(x, 0, 1, 12); }
    buildTargets();
    buildDiagram();
    buildBetti();
    wire();
    setSliceAxis('z');
    setThreshold(arrays.scalars[0], 'init');
  }

  // Read-only hooks for automation (the browser test): what the page shows, where to click.
  window.vfreport3d = {
    ready: null,
    state: () => ({
      t: S.t, b: [...S.b], rangeIndex: S.rangeIndex, selected: S.selected, axis: S.axis, slice: S.slice,
      marked: S.marked ? { ...S.marked } : null, lastRenderMs: S.lastRenderMs,
    }),
    rendered: () => new Promise((resolve) => { if (!S.renderQueued && S.renderedKey === renderKey()) resolve(); else { S.waiters.push(resolve); scheduleRender(); } }),
    diagramPoint: (k) => { const r = $('diagram').getBoundingClientRect(); return { x: r.left + D.xy[2 * k], y: r.top + D.xy[2 * k + 1] }; },
    // Voxels of the drawn slice shown as retained (full colour), read back from its pixels:
    // count and FNV-1a of their voxel indices in increasing order.
    sliceRetained: () => {
      const ax = AXES[S.axis], w = ax.w(), h = ax.h();
      const data = new Uint32Array(V.src.getContext('2d').getImageData(0, 0, w, h).data.buffer);
      const cells = [];
      for (let b = 0; b < h; b++) {
        for (let a = 0; a < w; a++) {
          const c = index(ax.voxel(a, b, S.slice));
          if (data[(h - 1 - b) * w + a] === LUT[Math.round(S.f[c] * 255)]) cells.push(c);
        }
      }
      cells.sort((p, q) => p - q);
      let hash = 0x811c9dc5;
      for (const c of cells) for (let s = 0; s < 32; s += 8) { hash ^= (c >>> s) & 0xff; hash = Math.imul(hash, 0x01000193) >>> 0; }
      return { count: cells.length, fnv: hash >>> 0 };
    },
  };
  window.vfreport3d.ready = main().then(() => true, (err) => {
    const e = $('load-error');
    e.hidden = false;
    e.textContent = 'This report could not be shown: ' + err.message;
    console.error(err);
    return false;
  });
})();
