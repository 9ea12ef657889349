// The pinned-pixel panel: every value of `/api/probe`'s JSON, each element carrying its JSON
// path (`data-field`) and exact value (`data-value`) so tests and scripts can read it back.
import { pinColour } from "./view.js";

const COLOUR_FIELDS = /^(emission|ambient|diffuse|specular|transmission|R_D|R_S|R_T|value)$/;

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else if (k === "style") e.style.cssText = v; else e.setAttribute(k, v);
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
}

/** A number for people: 3 decimals, or exponent form when tiny or huge (the exact value is the tooltip). */
export function fmt(x) {
  if (typeof x !== "number") return String(x);
  const a = Math.abs(x);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return x.toExponential(2);
  return x.toFixed(3);
}

function show(v, key) {
  if (Array.isArray(v)) return v.map(fmt).join(" ");
  if (v === null) return "–";
  if (/index$/.test(key)) return String(v); // indices are integers
  return typeof v === "number" ? fmt(v) : String(v);
}

function swatch(v) {
  const c = v.map((x) => (typeof x === "number" ? Math.round(255 * Math.min(Math.max(x, 0), 1)) : 0));
  return el("span", { class: "swatch", style: `background: rgb(${c.join(",")})` });
}

/** One value element for the leaf at `path`; `done` records which leaves were shown. */
function value(path, v, done) {
  done.add(path);
  const key = path.split(".").pop();
  const colour = Array.isArray(v) && v.length === 3 && COLOUR_FIELDS.test(key);
  return el("span", { "data-field": path, "data-value": JSON.stringify(v), title: JSON.stringify(v) },
    colour ? swatch(v) : null, show(v, key));
}

function kv(rows) {
  const box = el("div", { class: "kv" });
  for (const [label, node] of rows) box.append(el("span", {}, label), el("span", {}, node));
  return box;
}

/** Every leaf of `obj` as [path, value] (arrays of numbers are leaves). */
export function leaves(obj, prefix = "", out = []) {
  const leaf = (v) => v === null || typeof v !== "object" || (Array.isArray(v) && v.every((x) => typeof x !== "object"));
  for (const [k, v] of Object.entries(obj)) {
    const path = prefix ? `${prefix}.${k}` : k;
    if (leaf(v)) out.push([path, v]); else leaves(v, path, out);
  }
  return out;
}

function status(l) {
  if (l.at_point) return el("span", { class: "dim" }, "at P: nothing");
  if (!l.shadow_ray) return el("span", { class: "dim", title: "the light is behind the surface: no shadow ray" }, "back side");
  if (l.occluded) return el("span", { class: "occluded" }, `occluded by ${l.occluder ?? "an object"}`);
  return el("span", { class: "visible" }, "visible");
}

const LIGHT_FIELDS = ["ld", "dr", "d", "A", "SP", "R_D", "R_S", "R_T", "shadow_ray", "occluded", "occluder",
  "occluder_index", "occluder_point", "at_point"];

/** The lights side by side: one small table per light, one row per quantity, wrapping to the
 * next line when the panel is too narrow for all of them (a notebook's output is narrow). */
function lightsTable(lights, done) {
  const fields = LIGHT_FIELDS.filter((f) => lights.some((l) => f in l));
  const box = el("div", { class: "lights" });
  lights.forEach((l, k) => {
    const p = (f) => `lights.${k}.${f}`;
    const table = el("table", { class: "light" });
    table.append(el("tr", {}, el("th", {}, ""), el("th", { "data-light": String(l.index) }, "L", value(p("index"), l.index, done), " ",
      el("b", {}, value(p("name"), l.name, done)), " ", el("span", { class: "dim" }, value(p("kind"), l.kind, done)),
      el("br"), status(l))));
    for (const f of fields) table.append(el("tr", {}, el("th", {}, f), el("td", {}, f in l ? value(p(f), l[f], done) : "")));
    box.append(table);
  });
  return box;
}

function termsTable(probe, done) {
  const t = probe.terms;
  const names = ["emission", "ambient", "diffuse", "specular", "transmission"];
  const table = el("table", { class: "terms" });
  for (const n of names) table.append(el("tr", {}, el("th", {}, n), el("td", {}, value(`terms.${n}`, t[n], done))));
  // The five add up to the pixel; the sum is shown beside the renderer's value to see it.
  const sum = [0, 1, 2].map((c) => names.reduce((s, n) => s + (typeof t[n][c] === "number" ? t[n][c] : NaN), 0));
  table.append(el("tr", { class: "sum" }, el("th", {}, "sum"),
    el("td", { "data-derived": "sum", "data-value": JSON.stringify(sum) }, swatch(sum), show(sum, "sum"))));
  table.append(el("tr", {}, el("th", {}, "value"), el("td", {}, value("value", probe.value, done))));
  return table;
}

/** The card of one pin: `probe` is the JSON of /api/probe (or null while loading / on error). */
export function card(pin, k, probe, onRemove) {
  const done = new Set();
  const header = el("header", {}, el("b", {}, `#${k + 1}`), `pixel ${pin.x}, ${pin.y}`);
  const remove = el("button", { title: "unpin", "data-action": "unpin" }, "×");
  remove.addEventListener("click", onRemove);
  header.append(remove);
  const box = el("div", { class: "pin", "data-pin": `${pin.x},${pin.y}`, style: `--pin: ${pinColour(k)}` }, header);
  if (pin.error) { box.append(el("div", { class: "occluded" }, pin.error)); return box; }
  if (!probe) { box.append(el("div", { class: "dim" }, "probing…")); return box; }
  box.dataset.generation = String(pin.generation);
  done.add("pixel");
  const rows = [["ray o", value("ray.origin", probe.ray.origin, done)], ["ray d", value("ray.direction", probe.ray.direction, done)]];
  if (probe.hit) {
    const h = probe.hit;
    rows.push(["object", el("span", {}, value("hit.object", h.object, done), " #", value("hit.object_index", h.object_index, done))]);
    for (const f of ["t", "P", "n", "flipped", "v"]) rows.push([f, value(`hit.${f}`, h[f], done)]);
  } else {
    rows.push(["hit", el("span", { "data-field": "hit", "data-value": "null" }, "miss: background")]);
    done.add("hit");
  }
  if (probe.material) {
    for (const f of Object.keys(probe.material)) rows.push([f, value(`material.${f}`, probe.material[f], done)]);
  }
  box.append(kv(rows.slice(0, 2)), kv(rows.slice(2, probe.hit ? 8 : 3)));
  if (probe.material) box.append(el("div", { class: "sub" }, "material"), kv(rows.slice(probe.hit ? 8 : 3)));
  if (probe.lights?.length) box.append(lightsTable(probe.lights, done));
  if (probe.terms) box.append(el("div", { class: "sub" }, "terms (lights summed, diffuse after 1 - k_trans)"), termsTable(probe, done));
  // Anything the probe gives that the layout above does not know yet is still shown.
  const rest = leaves(probe).filter(([p]) => !done.has(p) && ![...done].some((d) => p.startsWith(`${d}.`)));
  if (rest.length) box.append(kv(rest.map(([p, v]) => [p, value(p, v, done)])));
  return box;
}
