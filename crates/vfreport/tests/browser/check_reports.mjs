// Drives vfreport's HTML reports in Debian's chromium, headless, with every network request
// blocked, and checks what the page shows against expectations computed by the library
// (written by tests/browser.rs). Usage: node check_reports.mjs EXPECTATIONS.json
//
// Prints one line per check ("ok ..." or "FAIL ..."), a JSON line "metrics {...}", and the
// closing line "N passed, N failed". Exit code 0 only when every check passed.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const spec = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
let passed = 0, failed = 0;
const metrics = {};
function check(ok, what, detail) {
  if (ok) { passed++; console.log('ok ' + what); }
  else { failed++; console.log('FAIL ' + what + (detail === undefined ? '' : ': ' + detail)); }
  return ok;
}
const sameBits = (a, b) => Object.is(a, b);
// A number as the page prints it in tables (6 significant digits).
const shown = (x) => String(Number(x.toPrecision(6)));

const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'vfreport-chromium-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: spec.chromium,
  headless: true,
  viewport: { width: 1400, height: 1000 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});

async function runReport(r) {
  const page = await context.newPage();
  const fileUrl = pathToFileURL(r.html).href;
  const blocked = [];
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('pageerror: ' + e.message));
  await page.route('**', (route) => {
    const url = route.request().url();
    if (url === fileUrl) return route.continue();
    blocked.push(url);
    return route.abort();
  });
  page.on('request', (req) => { if (req.url() !== fileUrl && !blocked.includes(req.url())) blocked.push(req.url()); });

  const name = r.name;
  await page.goto(fileUrl);
  const ready = await page.evaluate(() => window.vfreport.ready);
  check(ready === true, name + ': page loaded its embedded data', await page.textContent('#load-error'));
  if (!ready) { await page.close(); return; }
  await page.evaluate(() => window.vfreport.rendered());

  const live = async () => ({
    b0: Number(await page.textContent('#live-b0')),
    b1: Number(await page.textContent('#live-b1')),
    state: await page.evaluate(() => window.vfreport.state()),
  });
  const expectAt = async (e, how) => {
    const got = await live();
    check(sameBits(got.state.t, e.t) && got.b0 === e.betti[0] && got.b1 === e.betti[1],
      `${name}: ${how} t = ${e.t}: displayed (b0, b1) = (${got.b0}, ${got.b1}) is VfDiagram::betti`,
      `page t = ${got.state.t}, expected (${e.betti})`);
    await page.evaluate(() => window.vfreport.rendered());
    if (e.kept) {
      const k = await page.evaluate(() => window.vfreport.keptPixels());
      check(k.count === e.kept.count && k.fnv === e.kept.fnv, `${name}: t = ${e.t}: drawn kept cells are exactly fraction >= t (${e.kept.count})`,
        JSON.stringify(k) + ' vs ' + JSON.stringify(e.kept));
    }
    const cmd = await page.textContent('#command');
    if (e.command) check(cmd === e.command, `${name}: t = ${e.t}: mesh command`, cmd + ' vs ' + e.command);
    // The range t is in (VfDiagram::ranges) and its row in the table, marked current.
    const q = r.ranges[e.range];
    const row = await page.evaluate(() => {
      const tr = document.querySelector('#ranges tr.current');
      return tr && { index: Number(tr.getAttribute('aria-rowindex')) - 2, cells: [...tr.cells].slice(0, 5).map((td) => td.textContent) };
    });
    const want = [q.above, q.at_most, q.at_most - q.above].map(shown).concat([String(q.b0), String(q.b1)]);
    check(got.state.rangeIndex === e.range && row && row.index === e.range && row.cells.every((c, i) => c === want[i]),
      `${name}: t = ${e.t}: in range ${e.range} (${q.above}, ${q.at_most}], its table row current`,
      `page range ${got.state.rangeIndex}, row ${JSON.stringify(row)} vs ${JSON.stringify(want)}`);
    return got;
  };

  // Redraw timing (reported, loosely bounded): slider input events to the drawn frame.
  const timing = async (label) => {
    if (!r.timing) return;
    const times = await page.evaluate(async (ts) => {
      const slider = document.getElementById('t-slider');
      const frame = [], work = [];
      for (const t of ts) {
        const t0 = performance.now();
        slider.value = String(t);
        slider.dispatchEvent(new Event('input', { bubbles: true }));
        await window.vfreport.rendered();
        frame.push(performance.now() - t0);
        work.push(window.vfreport.state().lastRenderMs);
      }
      return { frame, work };
    }, r.timing);
    const sorted = (a) => [...a].sort((x, y) => x - y);
    const med = (a) => sorted(a)[Math.floor(a.length / 2)];
    const max = (a) => sorted(a)[a.length - 1];
    const m = { frame_median_ms: med(times.frame), frame_max_ms: max(times.frame), render_median_ms: med(times.work), render_max_ms: max(times.work) };
    metrics[name + ' ' + label] = m;
    check(m.frame_max_ms < 1000, `${name}: slider redraw ${label} under 1 s (median ${m.frame_median_ms.toFixed(1)} ms to the frame, ${m.render_median_ms.toFixed(1)} ms drawing)`, JSON.stringify(m));
  };
  await timing('(nothing selected)');

  // 1. Thresholds: half through the slider, half typed into the number field.
  for (const [n, e] of r.thresholds.entries()) {
    if (n % 2 === 0) {
      await page.locator('#t-slider').evaluate((el, t) => { el.value = String(t); el.dispatchEvent(new Event('input', { bubbles: true })); }, e.t);
      // The slider snaps to its step: the page must use the value it shows.
      const shown = Number(await page.inputValue('#t-slider'));
      check(sameBits(shown, e.t), `${name}: slider shows ${e.t}`, String(shown));
      await expectAt(e, 'slider');
    } else {
      await page.fill('#t-number', String(e.t));
      await page.press('#t-number', 'Enter');
      await expectAt(e, 'number field');
    }
  }

  // 2. Keyboard on the slider: ArrowLeft / ArrowRight step to the midpoint of the next lower /
  // higher range.
  for (const a of r.arrows) {
    await page.fill('#t-number', String(a.from));
    await page.press('#t-number', 'Enter');
    await page.focus('#t-slider');
    await page.keyboard.press(a.key);
    await expectAt(a.to, `${a.key} on the slider from ${a.from}:`);
  }

  // 3. A real mouse drag on the slider: whatever t it lands on, (b0, b1) is the range's.
  {
    const box = await page.locator('#t-slider').boundingBox();
    await page.mouse.move(box.x + box.width * 0.2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.62, box.y + box.height / 2, { steps: 12 });
    await page.mouse.up();
    const got = await live();
    const t = got.state.t;
    const k = r.ranges.findIndex((q) => q.above < t && t <= q.at_most);
    const want = k >= 0 ? [r.ranges[k].b0, r.ranges[k].b1] : null;
    check(want && got.b0 === want[0] && got.b1 === want[1] && got.state.rangeIndex === k,
      `${name}: mouse drag to t = ${t}: (b0, b1) is that of its range ${k}`, `(${got.b0}, ${got.b1}) vs (${want}), page range ${got.state.rangeIndex}`);
  }

  // 4. The most persistent hole: move to a threshold where it is present, click it.
  for (const h of r.holes) {
    await page.fill('#t-number', String(h.t));
    await page.press('#t-number', 'Enter');
    if (h.click === 'diagram') {
      // Components and holes overlap near (1, 0): show the holes only, as an analyst would.
      await page.uncheck('#show-h0');
      await page.evaluate(() => document.getElementById('diagram').scrollIntoView({ block: 'center' })); // clear of the sticky controls
      const p = await page.evaluate((k) => window.vfreport.diagramPoint(k), h.feature);
      await page.mouse.click(p.x, p.y);
      await page.check('#show-h0');
    } else {
      await page.click(`#barcode .bar[data-feature="${h.feature}"]`);
    }
    const st = await page.evaluate(() => window.vfreport.state());
    check(st.selected === h.feature, `${name}: clicking the most persistent hole (${h.click}) selects feature ${h.feature}`, String(st.selected));
    const hl = await page.evaluate(() => window.vfreport.highlight());
    if (h.interior === null) {
      check(hl === null, `${name}: no cell highlight without exact fractions`, JSON.stringify(hl && hl.kind));
    } else {
      const same = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);
      check(hl && hl.kind === 'hole' && same(hl.interior, h.interior), `${name}: t = ${h.t}: highlighted void cells = hole_at interior (${h.interior.length} cells)`,
        hl && `${hl.kind}, ${hl.interior.length} cells`);
      check(hl && same(hl.boundary, h.boundary), `${name}: highlighted cells around = hole_at boundary (${h.boundary.length} cells)`, hl && String(hl.boundary.length));
    }
    const text = await page.textContent('#feature-text');
    check(text.includes(String(h.birth)) && text.includes(String(h.death)), `${name}: feature panel shows birth ${h.birth} and death ${h.death}`, text);
    if (!h.screenshot) continue;
    await page.evaluate(() => window.vfreport.rendered());
    // A viewport as tall as the page rather than fullPage: Chromium's beyond-viewport capture
    // resets the scroll position of the ranges table.
    await page.evaluate(() => window.scrollTo(0, 0));
    const height = await page.evaluate(() => document.documentElement.scrollHeight);
    await page.setViewportSize({ width: 1400, height });
    await page.evaluate(() => window.vfreport.rendered());
    const shot = path.join(spec.screenshots, name + '.png');
    await page.screenshot({ path: shot });
    await page.setViewportSize({ width: 1400, height: 1000 });
    console.log('screenshot ' + shot);
    // Zoomed in on the hole: the window holds its death cell, the highlight is unchanged.
    await page.selectOption('#zoom', '8');
    await page.evaluate(() => window.vfreport.rendered());
    const z = await page.evaluate(() => window.vfreport.state());
    const [di, dj] = [h.death_cell % r.nx, Math.floor(h.death_cell / r.nx)];
    check(z.zoom === 8 && z.win.i0 <= di && di < z.win.i0 + z.win.w && z.win.j0 <= dj && dj < z.win.j0 + z.win.h,
      `${name}: zoom 8x is centred on the selected hole`, JSON.stringify(z.win));
    const hz = await page.evaluate(() => window.vfreport.highlight());
    if (h.interior !== null) check(hz && hz.interior.length === h.interior.length, `${name}: zooming keeps the highlight`);
    await page.locator('#retained-fig').screenshot({ path: path.join(spec.screenshots, name + '-zoom.png') });
    await page.selectOption('#zoom', '1');
    await timing('(hole selected)');
  }

  // 5. The essential component: its cells are component_at's.
  for (const c of r.components) {
    await page.fill('#t-number', String(c.t));
    await page.press('#t-number', 'Enter');
    await page.click(`#barcode .bar[data-feature="${c.feature}"]`);
    const hl = await page.evaluate(() => {
      const h = window.vfreport.highlight();
      if (!h) return null;
      let fnv = 0x811c9dc5;
      for (const x of h.interior) for (let s = 0; s < 32; s += 8) { fnv ^= (x >>> s) & 0xff; fnv = Math.imul(fnv, 0x01000193) >>> 0; }
      return { kind: h.kind, count: h.interior.length, fnv: fnv >>> 0 };
    });
    check(hl && hl.kind === 'component' && hl.count === c.count && hl.fnv === c.fnv,
      `${name}: t = ${c.t}: highlighted component = component_at (${c.count} cells)`, JSON.stringify(hl));
    if (c.t === 0.3) await timing('(component selected)');
  }

  // 6. Targets: the select offers every achievable pair; choosing (b0, b1) jumps to the
  // widest range's threshold (widest_with: the first of equally wide ranges).
  {
    const n = await page.evaluate(() => document.querySelectorAll('#target option[value]:not([value=""])').length);
    check(n === r.pairs, `${name}: the target select offers the ${r.pairs} achievable pairs (${r.tied_pairs} with equally wide ranges)`, String(n));
  }
  for (const tg of r.targets) {
    if (tg.via === 'select') {
      await page.selectOption('#target', `${tg.b0},${tg.b1}`);
    } else {
      await page.fill('#target-b0', String(tg.b0));
      await page.fill('#target-b1', String(tg.b1));
      await page.click('#target-go');
    }
    const got = await live();
    if (tg.t === null) {
      check(sameBits(got.state.t, tg.before), `${name}: unachievable target (${tg.b0}, ${tg.b1}) leaves t alone`, String(got.state.t));
      const msg = await page.textContent('#target-msg');
      check(/No threshold/.test(msg), `${name}: unachievable target says so`, msg);
    } else {
      check(sameBits(got.state.t, tg.t) && got.b0 === tg.b0 && got.b1 === tg.b1,
        `${name}: target (${tg.b0}, ${tg.b1}) via ${tg.via} jumps to t = ${tg.t}`, `t = ${got.state.t}, (${got.b0}, ${got.b1})`);
    }
  }

  // 7. The Betti curve: one step per range, from fraction 1 (the '1' tick) to 0 (the '0'
  // tick), each step at the height of its range's b0 (solid) or b1 (dashed), heights one to
  // one with the numbers and higher for larger numbers.
  {
    const curve = await page.evaluate(() => {
      const ticks = {};
      // The threshold axis's tick labels (centred; the count axis's are right-aligned).
      for (const t of document.querySelectorAll('#betti text[text-anchor="middle"]')) ticks[t.textContent] = Number(t.getAttribute('x'));
      const paths = [...document.querySelectorAll('#betti path[data-dim]')].map((p) => p.getAttribute('d'));
      return { ticks, paths };
    });
    check(curve.paths.length === 2, `${name}: Betti curve has a b0 and a b1 line`, String(curve.paths.length));
    for (const [d, text] of curve.paths.entries()) {
      const m = /^M([-\d.]+),([-\d.]+)/.exec(text);
      const steps = [...text.matchAll(/V([-\d.]+)H([-\d.]+)/g)].map((x) => [Number(x[1]), Number(x[2])]);
      const xs = [Number(m[1]), ...steps.map((s) => s[1])];
      const near = (a, b) => Math.abs(a - b) < 0.01;
      const ordered = xs.every((x, i) => i === 0 || x <= xs[i - 1]);
      const yOf = new Map();
      let consistent = steps.length === r.ranges.length && near(Number(m[2]), steps[0] && steps[0][0]);
      for (const [k, [y]] of steps.entries()) {
        const b = d === 0 ? r.ranges[k].b0 : r.ranges[k].b1;
        if (yOf.has(b) ? yOf.get(b) !== y : [...yOf.values()].includes(y)) consistent = false;
        yOf.set(b, y);
      }
      const bs = [...yOf.keys()].sort((a, b) => a - b);
      const monotone = bs.every((b, i) => i === 0 || yOf.get(b) < yOf.get(bs[i - 1]));
      check(m && near(xs[0], curve.ticks['1']) && near(xs[xs.length - 1], curve.ticks['0']) && ordered && consistent && monotone,
        `${name}: Betti curve b${d}: ${r.ranges.length} steps from fraction 1 to 0, at the ranges' b${d}`,
        JSON.stringify({ start: m && m.slice(1), ticks: curve.ticks, steps: steps.length, ordered, consistent, monotone }));
    }
  }

  // 8. Input defects: the cells drawn as raw > 1 and raw < 0 are the library's count.
  if (r.defects) {
    await page.check('#show-defects');
    const got = await page.evaluate(() => window.vfreport.defectPixels());
    check(got[0] === r.defects[0] && got[1] === r.defects[1], `${name}: input defects drawn: ${r.defects[0]} cells above 1, ${r.defects[1]} below 0`, JSON.stringify(got));
    await page.uncheck('#show-defects');
  }

  // The note's figure-3 axes: a click on the hole's point still picks it.
  if (r.holes.length) {
    const h = r.holes[0];
    await page.selectOption('#axis', 'one-minus');
    await page.uncheck('#show-h0');
    await page.click('#feature-clear');
    await page.evaluate(() => document.getElementById('diagram').scrollIntoView({ block: 'center' }));
    const p = await page.evaluate((k) => window.vfreport.diagramPoint(k), h.feature);
    await page.mouse.click(p.x, p.y);
    const st = await page.evaluate(() => window.vfreport.state());
    check(st.axis === 'one-minus' && st.selected === h.feature, `${name}: in 1 − fraction axes the hole's point still selects it`, JSON.stringify([st.axis, st.selected]));
    await page.locator('.plots').screenshot({ path: path.join(spec.screenshots, name + '-one-minus.png') });
    await page.check('#show-h0');
    await page.selectOption('#axis', 'fraction');
  }

  // The copy button answers (the clipboard itself may be unavailable headless: then it selects).
  await page.click('#copy');
  await page.waitForFunction(() => document.getElementById('copy-msg').textContent !== '', null, { timeout: 5000 }).catch(() => {});
  const copied = await page.textContent('#copy-msg');
  check(/Copied|Selected/.test(copied), `${name}: copy button answers`, copied);

  // 9. What the page says about itself.
  for (const s of r.page_says || []) {
    const body = await page.textContent('body');
    check(body.includes(s), `${name}: page says "${s}"`);
  }

  check(errors.length === 0, `${name}: no console or page errors`, errors.join(' | '));
  check(blocked.length === 0, `${name}: no network request attempted`, blocked.join(', '));
  await page.close();
}

// The 3D page: live (b0, b1, b2), the drawn slice, a diagram click, targets, the Betti curve.
async function runReport3d(r) {
  const page = await context.newPage();
  const fileUrl = pathToFileURL(r.html).href;
  const blocked = [];
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('pageerror: ' + e.message));
  await page.route('**', (route) => {
    const url = route.request().url();
    if (url === fileUrl) return route.continue();
    blocked.push(url);
    return route.abort();
  });
  const name = r.name;
  await page.goto(fileUrl);
  const ready = await page.evaluate(() => window.vfreport3d.ready);
  check(ready === true, name + ': page loaded its embedded data', await page.textContent('#load-error'));
  if (!ready) { await page.close(); return; }
  await page.evaluate(() => window.vfreport3d.rendered());

  const shownBetti = async () => Promise.all([0, 1, 2].map(async (d) => Number(await page.textContent('#live-b' + d))));
  const setT = async (t, via) => {
    if (via === 'slider') {
      await page.locator('#t-slider').evaluate((el, x) => { el.value = String(x); el.dispatchEvent(new Event('input', { bubbles: true })); }, t);
      const onSlider = Number(await page.inputValue('#t-slider'));
      check(sameBits(onSlider, t), `${name}: slider shows ${t}`, String(onSlider));
    } else {
      await page.fill('#t-number', String(t));
      await page.press('#t-number', 'Enter');
    }
  };
  const sliceMatches = async (want, label) => {
    await page.evaluate(() => window.vfreport3d.rendered());
    const st = await page.evaluate(() => window.vfreport3d.state());
    const got = await page.evaluate(() => window.vfreport3d.sliceRetained());
    check(st.axis === want.axis && st.slice === want.index && got.count === want.count && got.fnv === want.fnv,
      `${name}: ${label}: slice ${want.axis} = ${want.index} draws exactly the voxels with fraction >= t (${want.count})`,
      JSON.stringify({ axis: st.axis, slice: st.slice, got }) + ' vs ' + JSON.stringify(want));
  };
  const expectAt = async (e, how) => {
    const b = await shownBetti();
    const st = await page.evaluate(() => window.vfreport3d.state());
    check(sameBits(st.t, e.t) && b.every((x, d) => x === e.betti[d]),
      `${name}: ${how} t = ${e.t}: displayed (b0, b1, b2) = (${b}) is VfDiagram3::betti`,
      `page t = ${st.t}, expected (${e.betti})`);
    check(st.rangeIndex === e.range, `${name}: t = ${e.t}: in range ${e.range}`, String(st.rangeIndex));
    const cmd = await page.textContent('#command');
    check(cmd === e.command, `${name}: t = ${e.t}: mesh command`, cmd + ' vs ' + e.command);
    if (e.slice) await sliceMatches(e.slice, `t = ${e.t}`);
  };

  // 1. Thresholds through the slider and the number field.
  for (const e of r.thresholds) {
    await setT(e.t, e.via);
    await expectAt(e, e.via);
  }
  // 2. Arrow keys step to the midpoint of the next lower / higher range.
  for (const a of r.arrows) {
    await setT(a.from, 'number');
    await page.focus('#t-slider');
    await page.keyboard.press(a.key);
    await expectAt(a.to, `${a.key} on the slider from ${a.from}:`);
  }

  // 3. Clicking the feature's point in the diagram moves the slice to its birth voxel.
  {
    const c = r.click;
    await setT(c.t, 'number');
    await page.uncheck('#show-h0'); // components crowd (1, never) and the diagonal
    await page.evaluate(() => document.getElementById('diagram').scrollIntoView({ block: 'center' }));
    const p = await page.evaluate((k) => window.vfreport3d.diagramPoint(k), c.feature);
    await page.mouse.click(p.x, p.y);
    await page.check('#show-h0');
    await page.evaluate(() => window.vfreport3d.rendered());
    const st = await page.evaluate(() => window.vfreport3d.state());
    check(st.selected === c.feature, `${name}: clicking the H${c.dim} point selects feature ${c.feature}`, String(st.selected));
    check(st.axis === 'z' && st.slice === c.birth_cell[2] && st.marked && st.marked.birth,
      `${name}: the slice moved to the birth voxel [${c.birth_cell}] (z = ${c.birth_cell[2]}) and marks it`, JSON.stringify(st));
    await sliceMatches(c.slices[0], 'after the click');
    const b = await shownBetti();
    check(b.every((x, d) => x === c.betti[d]), `${name}: (b0, b1, b2) at the feature's t = ${c.t} is (${c.betti})`, String(b));
    const text = await page.textContent('#feature-text');
    check(text.includes(String(c.birth)) && text.includes('[' + c.birth_cell.join(', ') + ']'),
      `${name}: feature panel shows birth ${c.birth} at voxel [${c.birth_cell}]`, text);
    // The screenshot: a viewport as tall as the page.
    await page.evaluate(() => window.scrollTo(0, 0));
    const height = await page.evaluate(() => document.documentElement.scrollHeight);
    await page.setViewportSize({ width: 1400, height });
    await page.evaluate(() => window.vfreport3d.rendered());
    const shot = path.join(spec.screenshots, name + '.png');
    await page.screenshot({ path: shot });
    await page.setViewportSize({ width: 1400, height: 1000 });
    console.log('screenshot ' + shot);
    // Across x the slice goes through the same birth voxel.
    await page.selectOption('#slice-axis', 'x');
    const sx = await page.evaluate(async () => { await window.vfreport3d.rendered(); return window.vfreport3d.state(); });
    check(sx.axis === 'x' && sx.slice === c.birth_cell[0] && sx.marked && sx.marked.birth,
      `${name}: across x the slice is i = ${c.birth_cell[0]}, through the birth voxel`, JSON.stringify(sx));
    await sliceMatches(c.slices[1], 'across x');
    await page.selectOption('#slice-axis', 'z');
    await page.click('#feature-clear');
  }

  // 4. Targets: the select offers every achievable triple; each jumps to the widest range.
  {
    const n = await page.evaluate(() => document.querySelectorAll('#target option:not([value=""])').length);
    check(n === r.triples, `${name}: the target select offers the ${r.triples} achievable triples`, String(n));
  }
  for (const tg of r.targets) {
    if (tg.via === 'select') await page.selectOption('#target', tg.b.join(','));
    else {
      for (const d of [0, 1, 2]) await page.fill('#target-b' + d, String(tg.b[d]));
      await page.click('#target-go');
    }
    const st = await page.evaluate(() => window.vfreport3d.state());
    const b = await shownBetti();
    if (tg.t === null) {
      check(sameBits(st.t, tg.before), `${name}: unachievable target (${tg.b}) leaves t alone`, String(st.t));
      check(/No threshold/.test(await page.textContent('#target-msg')), `${name}: unachievable target says so`);
    } else {
      check(sameBits(st.t, tg.t) && b.every((x, d) => x === tg.b[d]), `${name}: target (${tg.b}) via ${tg.via} jumps to t = ${tg.t}`, `t = ${st.t}, (${b})`);
    }
  }

  // 5. The Betti curve: a step per range for each of b0, b1, b2, from the '1' tick to the '0'
  // tick, heights one to one with the numbers and higher for larger numbers.
  {
    const curve = await page.evaluate(() => {
      const ticks = {};
      for (const t of document.querySelectorAll('#betti text[text-anchor="middle"]')) ticks[t.textContent] = Number(t.getAttribute('x'));
      return { ticks, paths: [...document.querySelectorAll('#betti path[data-dim]')].map((p) => p.getAttribute('d')) };
    });
    check(curve.paths.length === 3, `${name}: Betti curve has b0, b1 and b2 lines`, String(curve.paths.length));
    for (const [d, text] of curve.paths.entries()) {
      const m = /^M([-\d.]+),([-\d.]+)/.exec(text);
      const steps = [...text.matchAll(/V([-\d.]+)H([-\d.]+)/g)].map((x) => [Number(x[1]), Number(x[2])]);
      const xs = [Number(m[1]), ...steps.map((s) => s[1])];
      const near = (a, b) => Math.abs(a - b) < 0.01;
      const yOf = new Map();
      let consistent = steps.length === r.ranges.length;
      for (const [k, [y]] of steps.entries()) {
        const b = r.ranges[k].b[d];
        if (yOf.has(b) ? yOf.get(b) !== y : [...yOf.values()].includes(y)) consistent = false;
        yOf.set(b, y);
      }
      const bs = [...yOf.keys()].sort((a, b) => a - b);
      const monotone = bs.every((b, i) => i === 0 || yOf.get(b) < yOf.get(bs[i - 1]));
      const ordered = xs.every((x, i) => i === 0 || x <= xs[i - 1]);
      check(m && near(xs[0], curve.ticks['1']) && near(xs[xs.length - 1], curve.ticks['0']) && ordered && consistent && monotone,
        `${name}: Betti curve b${d}: ${r.ranges.length} steps from 1 to 0 at the ranges' b${d}`,
        JSON.stringify({ steps: steps.length, ordered, consistent, monotone }));
    }
  }

  await page.click('#copy');
  await page.waitForFunction(() => document.getElementById('copy-msg').textContent !== '', null, { timeout: 5000 }).catch(() => {});
  check(/Copied|Selected/.test(await page.textContent('#copy-msg')), `${name}: copy button answers`);
  check(errors.length === 0, `${name}: no console or page errors`, errors.join(' | '));
  check(blocked.length === 0, `${name}: no network request attempted`, blocked.join(', '));
  await page.close();
}

try {
  for (const r of spec.reports) await runReport(r);
  for (const r of spec.reports3d || []) await runReport3d(r);
} catch (e) {
  check(false, 'the script ran to the end', e.stack);
} finally {
  await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
console.log('metrics ' + JSON.stringify(metrics));
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
