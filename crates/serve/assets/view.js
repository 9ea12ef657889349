// The image view: linear f32 RGB layers drawn with an exposure, the clip/NaN marking, and the
// pinned pixels' n / ld / dr arrows with the lights' markers, all in image pixels.

// The vectors' colours, in the 2D overlay and the 3D view alike (the legend shows them):
// those of `lumen debug` for n, flipped n, ld and dr; the 3D view's shadow rays.
export const COLOURS = { n: "#00e5ff", flipped: "#ff3df5", ld: "#ffd400", dr: "#33e05a",
  shadow: "#fff3b0", blocked: "#ff8a30", back: "#9a9aa0" };
const PIN_COLOURS = ["#6cb6ff", "#ff9f43", "#c792ea", "#7fdbca", "#f07178", "#ffcb6b", "#82aaff", "#c3e88d"];

/** The colour of the `k`-th pin (its marker, its card, its vectors in 3D). */
export function pinColour(k) { return PIN_COLOURS[k % PIN_COLOURS.length]; }

/** The image view of the app mounted on `root`: its canvases are the ones inside it. */
export function imageView(root) {
  const image = root.querySelector("#image");
  const clipLayer = root.querySelector("#clip-layer");
  const overlay = root.querySelector("#overlay");
  const badge = root.querySelector("#preview-badge");

  let layer = null; // { width, height, data: Float32Array, generation, preview }

  function resize(w, h) {
    for (const c of [image, clipLayer, overlay]) {
      if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
    }
  }

  /** Shows `l` with `stops` of exposure: round(255 * clamp(v * 2^stops, 0, 1)), as PNG output does. */
  function draw(l, stops, showClip) {
    layer = l;
    resize(l.width, l.height);
    const scale = Math.pow(2, stops);
    const out = new ImageData(l.width, l.height);
    const clip = new ImageData(l.width, l.height);
    const d = l.data;
    for (let p = 0, q = 0; p < d.length; p += 3, q += 4) {
      let over = false, bad = false;
      for (let c = 0; c < 3; c++) {
        const v = d[p + c];
        if (!Number.isFinite(v)) bad = true; else if (v > 1) over = true;
        const e = Number.isFinite(v) ? Math.min(Math.max(v * scale, 0), 1) : 0;
        out.data[q + c] = Math.round(255 * e);
      }
      out.data[q + 3] = 255;
      if (bad) { clip.data[q] = 255; clip.data[q + 2] = 255; clip.data[q + 3] = 230; }
      else if (over) { clip.data[q] = 255; clip.data[q + 3] = 200; }
    }
    image.getContext("2d").putImageData(out, 0, 0);
    clipLayer.getContext("2d").putImageData(clip, 0, 0);
    clipLayer.hidden = !showClip;
    badge.hidden = !l.preview;
  }

  /** The image pixel under a mouse event, or null outside. */
  function pixelAt(ev) {
    const r = image.getBoundingClientRect();
    if (!layer || r.width === 0) return null;
    const x = Math.floor((ev.clientX - r.left) * image.width / r.width);
    const y = Math.floor((ev.clientY - r.top) * image.height / r.height);
    if (x < 0 || y < 0 || x >= image.width || y >= image.height) return null;
    return [x, y];
  }

  /** Linear RGB of the shown layer at (x, y). */
  function valueAt(x, y) {
    if (!layer) return null;
    const i = (y * layer.width + x) * 3;
    return [layer.data[i], layer.data[i + 1], layer.data[i + 2]];
  }

  function arrow(ctx, seg, colour, faded) {
    if (!seg) return;
    const [[x0, y0], [x1, y1]] = seg;
    ctx.save();
    ctx.strokeStyle = ctx.fillStyle = colour;
    ctx.globalAlpha = faded ? 0.45 : 1;
    ctx.setLineDash(faded ? [4, 3] : []);
    ctx.lineWidth = 1.6;
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
    const a = Math.atan2(y1 - y0, x1 - x0), h = 6;
    ctx.setLineDash([]);
    ctx.beginPath();
    ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - h * Math.cos(a - 0.45), y1 - h * Math.sin(a - 0.45));
    ctx.lineTo(x1 - h * Math.cos(a + 0.45), y1 - h * Math.sin(a + 0.45));
    ctx.closePath(); ctx.fill();
    ctx.restore();
  }

  function lightMarker(ctx, light) {
    if (!light.screen) return;
    const [x, y] = light.screen;
    ctx.save();
    ctx.strokeStyle = ctx.fillStyle = light.muted ? "#777" : COLOURS.ld;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    if (light.kind === "spot") {
      ctx.moveTo(x, y - 7); ctx.lineTo(x + 7, y); ctx.lineTo(x, y + 7); ctx.lineTo(x - 7, y); ctx.closePath();
    } else {
      ctx.arc(x, y, 6, 0, 2 * Math.PI);
    }
    ctx.stroke();
    ctx.font = "11px monospace";
    ctx.fillText(light.name ?? `L${light.index}`, x + 9, y + 4);
    ctx.restore();
  }

  /** Redraws the overlay: lights' markers, then each pin's marker and arrows. */
  function drawOverlay(state, pins, show) {
    const ctx = overlay.getContext("2d");
    ctx.clearRect(0, 0, overlay.width, overlay.height);
    if (!show) return;
    for (const l of state?.lights ?? []) lightMarker(ctx, l);
    pins.forEach((pin, k) => {
      const a = pin.arrows;
      if (a) {
        for (const l of a.lights) {
          const faded = l.occluded;
          arrow(ctx, l.ld, COLOURS.ld, faded);
          arrow(ctx, l.dr, COLOURS.dr, faded);
        }
        arrow(ctx, a.n, a.flipped ? COLOURS.flipped : COLOURS.n, false);
      }
      ctx.save();
      ctx.strokeStyle = pinColour(k);
      ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(pin.x + 0.5, pin.y + 0.5, 4, 0, 2 * Math.PI); ctx.stroke();
      ctx.fillStyle = pinColour(k);
      ctx.font = "bold 11px monospace";
      ctx.fillText(String(k + 1), pin.x + 6, pin.y - 6);
      ctx.restore();
    });
  }

  /** The RGB bytes the canvas shows at (x, y) (what a screenshot would see). */
  function shownAt(x, y) {
    return Array.from(image.getContext("2d").getImageData(x, y, 1, 1).data.slice(0, 3));
  }

  return { draw, pixelAt, valueAt, drawOverlay, pinColour, shownAt, canvas: image, current: () => layer, COLOURS };
}
