// vfreport: what the planar page (report.js) and the volumetric page (report3d.js) share:
// decoding the embedded data (the format of crates/vfreport/src/embed.rs: little-endian
// typed arrays, byte-shuffled, zlib-compressed, base64, one script element each) and the
// colour map. Plain JavaScript, no dependency.
'use strict';

window.vfShared = (function () {
  function base64Bytes(text) {
    const s = text.trim();
    if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(s);
    const bin = atob(s);
    const out = new Uint8Array(bin.length);
    for (let k = 0; k < bin.length; k++) out[k] = bin.charCodeAt(k);
    return out;
  }

  async function inflate(bytes) {
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }

  function unshuffle(b, size) {
    if (size === 1) return b;
    const n = b.length / size;
    const out = new Uint8Array(b.length);
    for (let k = 0; k < size; k++) {
      const off = k * n;
      for (let e = 0; e < n; e++) out[e * size + k] = b[off + e];
    }
    return out;
  }

  const TYPES = { f64: [Float64Array, 8], f32: [Float32Array, 4], u32: [Uint32Array, 4], u8: [Uint8Array, 1] };

  async function loadArray(name, info) {
    const el = document.getElementById('vf-a-' + name);
    if (!el) throw new Error('missing array ' + name);
    const [Type, size] = TYPES[info.dtype];
    const raw = await inflate(base64Bytes(el.textContent));
    if (raw.length !== info.len * size) throw new Error('array ' + name + ': ' + raw.length + ' bytes for ' + info.len + ' elements');
    return new Type(unshuffle(raw, size).buffer);
  }

  // The JSON part and every array it lists, decoded.
  async function loadData() {
    if (new Uint8Array(new Uint16Array([1]).buffer)[0] !== 1) throw new Error('this page needs a little-endian machine');
    const meta = JSON.parse(document.getElementById('vf-meta').textContent);
    const arrays = {};
    await Promise.all(Object.keys(meta.arrays).map(async (name) => { arrays[name] = await loadArray(name, meta.arrays[name]); }));
    return { meta, arrays };
  }

  const rgb = (hex) => [parseInt(hex.slice(1, 3), 16), parseInt(hex.slice(3, 5), 16), parseInt(hex.slice(5, 7), 16)];
  const pack = (c, a = 255) => ((a << 24) | (c[2] << 16) | (c[1] << 8) | c[0]) >>> 0; // little-endian RGBA
  const VIRIDIS = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779', '#6ece58', '#fde725'].map(rgb);
  function viridis(x) {
    const s = Math.min(Math.max(x, 0), 1) * (VIRIDIS.length - 1);
    const k = Math.min(Math.floor(s), VIRIDIS.length - 2);
    const f = s - k;
    const [a, b] = [VIRIDIS[k], VIRIDIS[k + 1]];
    return [0, 1, 2].map((c) => Math.round(a[c] + f * (b[c] - a[c])));
  }

  // The threshold slider and number field, the same on both pages: `setThreshold(t, how)`
  // returns false for a threshold outside (0, 1]; arrows step to the midpoint of the next
  // lower / higher range of `S.ranges` (past the first range, t = 1).
  function wireThreshold($, S, setThreshold, representative) {
    const slider = $('t-slider'), num = $('t-number');
    slider.addEventListener('input', () => setThreshold(Number(slider.value), 'slider'));
    slider.addEventListener('keydown', (ev) => {
      let t = null;
      const k = S.rangeIndex;
      if (ev.key === 'ArrowLeft' || ev.key === 'ArrowDown') {
        if (k >= 0 && k + 1 < S.ranges.length) t = representative(S.ranges[k + 1]);
      } else if (ev.key === 'ArrowRight' || ev.key === 'ArrowUp') {
        if (k > 0) t = representative(S.ranges[k - 1]);
        else if (k === 0) t = 1;
      } else if (ev.key === 'PageDown') t = Math.max(0.0005, S.t - 0.01);
      else if (ev.key === 'PageUp') t = Math.min(1, S.t + 0.01);
      else if (ev.key === 'Home') t = 0.0005;
      else if (ev.key === 'End') t = 1;
      else return;
      ev.preventDefault();
      if (t !== null) setThreshold(t, 'key');
    });
    const fromNumber = (report) => {
      if (num.value.trim() !== '' && setThreshold(Number(num.value), 'number')) return;
      if (report) {
        num.setAttribute('aria-invalid', 'true');
        $('t-error').textContent = 'The threshold must be a number with 0 < t ≤ 1 (got "' + num.value + '").';
        $('t-error').hidden = false;
      }
    };
    num.addEventListener('input', () => fromNumber(false));
    num.addEventListener('change', () => fromNumber(true));
    num.addEventListener('keydown', (ev) => { if (ev.key === 'Enter') fromNumber(true); });
  }

  // The copy button of the mesh command.
  function wireCopy($) {
    $('copy').addEventListener('click', async () => {
      const text = $('command').textContent;
      let ok = false;
      $('copy-msg').textContent = '';
      // The clipboard may ask for permission and never answer (headless): give it a second.
      const timeout = new Promise((_, reject) => setTimeout(() => reject(new Error('clipboard timeout')), 1000));
      try { await Promise.race([navigator.clipboard.writeText(text), timeout]); ok = true; } catch (e) { ok = false; }
      if (!ok) {
        const range = document.createRange(); range.selectNodeContents($('command'));
        const sel = window.getSelection(); sel.removeAllRanges(); sel.addRange(range);
        try { ok = document.execCommand('copy'); } catch (e) { ok = false; }
      }
      $('copy-msg').textContent = ok ? 'Copied.' : 'Selected: press Ctrl+C to copy.';
    });
  }

  return { loadArray, loadData, rgb, pack, viridis, wireThreshold, wireCopy };
})();
