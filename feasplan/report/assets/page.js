// One problem's page: the figures from the embedded JSON, the arm's animation, the time cursor,
// #frame=K / #t=S. %(data_id)s and %(arm_id)s are filled in by feasplan.report.html.
(function () {
  const doc = JSON.parse(document.getElementById("%(data_id)s").textContent);
  const resolve = (v) => {
    if (Array.isArray(v)) return (v.length && typeof v[0] === "number") ? v : v.map(resolve);
    if (v && typeof v === "object") {
      const keys = Object.keys(v);
      if (keys.length === 1 && keys[0] === "$array") return doc.arrays[v.$array];
      for (const k of keys) v[k] = resolve(v[k]);
    }
    return v;
  };
  const figures = resolve(doc.figures), times = doc.frames.t, n = times.length;
  const config = {responsive: true, displaylogo: false};
  function frameFromHash() {
    const h = new URLSearchParams(location.hash.slice(1));
    let k = 0;
    if (h.has("frame")) {
      k = parseInt(h.get("frame"), 10) || 0;
      if (k < 0) k += n;
    } else if (h.has("t")) {
      const t = parseFloat(h.get("t"));
      let best = Infinity;
      times.forEach((tk, i) => { if (Math.abs(tk - t) < best) { best = Math.abs(tk - t); k = i; } });
    }
    return Math.max(0, Math.min(n - 1, k));
  }
  const timePlots = [];
  function setCursor(k) {
    const t = times[k];
    for (const div of timePlots) {
      const i = div.layout.shapes.findIndex((s) => s.name === "cursor");
      if (i >= 0) Plotly.relayout(div, {["shapes[" + i + "].x0"]: t, ["shapes[" + i + "].x1"]: t});
    }
    const arm = document.getElementById("%(arm_id)s");
    arm.dataset.frame = String(k);
    const label = document.getElementById("frame-q");
    if (label) label.textContent = "t = " + t.toPrecision(4) + " s, q = [" +
      doc.frames.q[k].map((x) => x.toFixed(3)).join(", ") + "] rad";
  }
  const drawn = [];
  const start = n ? frameFromHash() : 0;
  for (const [id, fig] of Object.entries(figures)) {
    const div = document.getElementById(id);
    if (!div) continue;
    if (id === "%(arm_id)s") {
      Object.assign(fig.data[0], fig.frames[start].data[0]);
      fig.layout.sliders[0].active = start;
      drawn.push(Plotly.newPlot(div, {data: fig.data, layout: fig.layout, frames: fig.frames, config}).then(() => {
        div.on("plotly_animatingframe", (e) => setCursor(parseInt(e.name, 10)));
      }));
    } else {
      timePlots.push(div);
      drawn.push(Plotly.newPlot(div, fig.data, fig.layout, config));
    }
  }
  Promise.all(drawn).then(() => {
    if (n) setCursor(start);
    document.body.dataset.ready = "yes";
  });
  window.addEventListener("hashchange", () => {
    const arm = document.getElementById("%(arm_id)s");
    const k = frameFromHash();
    Plotly.animate(arm, [String(k)], {mode: "immediate", frame: {duration: 0, redraw: true},
                                      transition: {duration: 0}});
  });
})();
