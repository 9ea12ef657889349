// The pinned pixels' vectors where they live in the scene, from each pin's /api/probe JSON:
// the camera ray to P, n at P, per light ld (arriving) and dr (leaving), and the shadow ray
// from P towards the light, ending where it meets its occluder (occluder_point). The colours
// are the 2D overlay's (COLOURS of view.js); a light that is occluded or behind the surface has its
// ld and dr dashed and faded, as there; the shadow ray tells the three cases apart.
import * as THREE from "three";
import { arrow, ball, clear, cross, FADED, segments } from "./lines.js";
import { vec } from "./camera-model.js";

const { add, scale } = vec;

/**
 * How a light stands at a pin: "visible", "occluded", "back" (behind the surface: no shadow
 * ray) or "at" (the light sits at P), as the probe says.
 */
export function lightCase(l) {
  if (l.at_point) return "at";
  if (!l.shadow_ray) return "back";
  return l.occluded ? "occluded" : "visible";
}

export class Vectors {
  constructor(colours, pinColour) {
    this.root = new THREE.Group();
    this.root.name = "pins";
    this.colours = colours;
    this.pinColour = pinColour;
    this.drawn = [];
  }

  /** Redraws every pin; returns the object indices of the occluders met (to highlight). */
  update(pins, size) {
    clear(this.root);
    this.drawn = []; // what was drawn, for scripts and tests: { pin, kind, light, from, to, case }
    const occluders = new Set();
    pins.forEach((pin, k) => {
      if (pin.probe) this.pin(pin.probe, k, size, occluders);
    });
    return [...occluders];
  }

  pin(probe, k, size, occluders) {
    const colour = this.pinColour(k);
    const note = (kind, from, to, extra = {}) => this.drawn.push({ pin: k, kind, from, to, ...extra });
    const g = this.root;
    const C = this.colours;
    const L = size * 0.22, head = size * 0.05, dash = size * 0.03;
    const origin = probe.ray.origin;
    if (!probe.hit) {
      const end = add(origin, scale(probe.ray.direction, size * 3));
      g.add(segments([origin, end], { color: colour, width: 1.5, dashed: true, dash, opacity: FADED }));
      note("camera", origin, end, { miss: true });
      return;
    }
    const { P, n, flipped } = probe.hit;
    g.add(segments([origin, P], { color: colour, width: 1.5 }));
    note("camera", origin, P);
    note("n", P, add(P, scale(n, L)), { flipped });
    g.add(ball(P, size * 0.012, colour, { onTop: true }));
    g.add(arrow(P, add(P, scale(n, L)), { color: flipped ? C.flipped : C.n, width: 3, head }));
    for (const l of probe.lights ?? []) {
      const c = lightCase(l);
      if (c === "at") continue;
      const blocked = c !== "visible";
      const faded = { dashed: blocked, dash, opacity: blocked ? FADED : 1, width: 2.5, head };
      g.add(arrow(add(P, scale(l.ld, -L)), P, { color: C.ld, ...faded }));
      g.add(arrow(P, add(P, scale(l.dr, L)), { color: C.dr, ...faded }));
      note("ld", add(P, scale(l.ld, -L)), P, { light: l.index, case: c, dashed: blocked });
      note("dr", P, add(P, scale(l.dr, L)), { light: l.index, case: c, dashed: blocked });
      // The light's end of the shadow ray: its position (P - d ld), or far along -ld.
      const far = add(P, scale(l.ld, -(l.d ?? size * 2.5)));
      if (c === "visible") {
        g.add(segments([P, far], { color: C.shadow, width: 1.5 }));
        note("shadow", P, far, { light: l.index, case: c });
      } else if (c === "occluded") {
        const hit = l.occluder_point ?? far;
        g.add(segments([P, hit], { color: C.blocked, width: 3.5 }));
        g.add(cross(hit, size * 0.07, C.blocked));
        g.add(segments([hit, far], { color: C.blocked, width: 1.5, dashed: true, dash, opacity: FADED }));
        if (Number.isInteger(l.occluder_index)) occluders.add(l.occluder_index);
        note("shadow", P, hit, { light: l.index, case: c, occluder: l.occluder_index });
      } else {
        g.add(segments([P, far], { color: C.back, width: 1.5, dashed: true, dash, opacity: FADED }));
        note("shadow", P, far, { light: l.index, case: c, dashed: true });
      }
    }
  }
}

