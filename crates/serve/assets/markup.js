// The page's markup, built into the element an app is mounted on (the page's body, or a
// notebook widget's element): what was index.html's body. The app finds its parts by id
// inside that root only, so several apps can share a document (each in its own shadow root
// keeps the ids unique and the page's CSS to itself).
export const MARKUP = `<header id="bar">
  <span class="brand">lumen</span>
  <span id="scene" class="dim"></span>
  <span>gen <b id="generation" class="num" data-generation="0">–</b></span>
  <label>layer <select id="layer"></select></label>
  <label>exposure <input id="exposure" type="range" min="-8" max="8" step="0.25" value="0">
    <output id="exposure-value" class="num">+0.00</output></label>
  <label title="red: a channel > 1 (PNG clips it), magenta: not finite; of the layer's linear values"><input id="clip" type="checkbox"> clip/NaN</label>
  <label><input id="arrows" type="checkbox" checked> arrows</label>
  <span class="grow"></span>
  <span id="status" class="dim">connecting…</span>
  <button id="reset" title="drop every in-page edit">reset edits</button>
  <a id="export" download="edited.ron">export .ron</a>
</header>
<div id="error" hidden></div>
<main>
  <section id="view">
    <nav id="tabs" title="kept in the URL">
      <button data-view="image">image</button><button data-view="3d">3D</button><button data-view="split">side by side</button>
      <span id="tools3d">
        <button id="from-camera" title="put the 3D view exactly on the render camera">view from the camera</button>
        <button id="orbit-view" title="back to the overview">overview</button>
      </span>
    </nav>
    <div id="panes">
      <div id="stack">
        <canvas id="image" width="1" height="1"></canvas>
        <canvas id="clip-layer" width="1" height="1"></canvas>
        <canvas id="overlay" width="1" height="1"></canvas>
        <span id="preview-badge" hidden>preview</span>
      </div>
      <div id="stage3d">
        <canvas id="gl"></canvas>
        <div class="note" hidden></div>
        <div class="hover3d num dim">drag to orbit, right-drag to pan, wheel to zoom; click a surface to pin its pixel</div>
      </div>
    </div>
    <div id="legend" class="num">
      <span><i style="--c: var(--v-n)"></i>n</span><span><i style="--c: var(--v-flipped)"></i>n flipped</span>
      <span><i style="--c: var(--v-ld)"></i>ld</span><span><i style="--c: var(--v-dr)"></i>dr</span>
      <span><i class="dash" style="--c: var(--v-ld)"></i>occluded or back side (faded)</span>
      <span class="only3d"><i style="--c: var(--v-shadow)"></i>shadow ray: light visible</span>
      <span class="only3d"><i style="--c: var(--v-blocked)"></i>shadow ray to its occluder ✕</span>
      <span class="only3d" title="the light adds nothing here: it is behind the surface or outside a spot's cone"><i class="dash" style="--c: var(--v-back)"></i>no shadow ray</span>
    </div>
    <div id="hover" class="num dim">hover the image for linear RGB; click to pin a pixel</div>
    <div id="timings" class="num"></div>
    <div id="scene-parts">
      <div>
        <h2>lights</h2>
        <table id="lights"></table>
      </div>
      <div>
        <h2>materials <span class="dim">(edits stay in memory)</span></h2>
        <div id="materials"></div>
      </div>
    </div>
  </section>
  <aside id="side">
    <h2>pins <span class="dim">(click the image; kept in the URL)</span></h2>
    <div id="pins"></div>
  </aside>
</main>
`;
