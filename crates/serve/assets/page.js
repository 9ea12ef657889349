// `lumen serve`'s page: the app (app.js) mounted on the body, talking to the server over HTTP
// (http.js), its pins, layer, exposure and view kept in the URL hash so a reload or a shared
// link shows the same (#pins=X,Y;X,Y&layer=diffuse&exposure=0&view=3d).
import { mount } from "./app.js";
import { httpTransport } from "./http.js";

/** The settings store of the page: the URL hash. */
const hashSettings = {
  read() {
    const h = new URLSearchParams(location.hash.slice(1));
    const pins = (h.get("pins") || "").split(";").filter(Boolean).map((s) => s.split(",").map(Number));
    return { pins, layer: h.get("layer"), exposure: h.get("exposure"), view: h.get("view") };
  },
  write({ pins, layer, exposure, view }) {
    const at = pins.map(([x, y]) => `${x},${y}`).join(";");
    const v = view === "image" ? "" : `&view=${view}`;
    history.replaceState(null, "", `#pins=${at}&layer=${encodeURIComponent(layer)}&exposure=${exposure}${v}`);
  },
};

const app = mount(document.body, httpTransport(), { settings: hashSettings });

// Hooks for scripts and the browser tests (tests/browser), which read the page through them;
// no module of the page reads them. `View`: the image view (shownAt, canvas, pinColour);
// `lumenPage.edit`: an edit sent from the page (so with its Origin); `lumen3d`: the 3D view.
window.View = app.view;
window.lumenPage = { edit: app.edit };
window.lumen3d = app.view3d;
