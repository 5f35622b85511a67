// mplearn pad: records pointer strokes (pen, mouse, touch) with timestamps and pressure,
// stores them through the JSON API and draws what mplearn makes of them.
"use strict";

const $ = (id) => document.getElementById(id);
const SVG = "http://www.w3.org/2000/svg";
const pad = $("pad"), ctx = pad.getContext("2d"), overlay = $("overlay");
const state = { collection: null, strokes: [], current: null, recording: null, recordings: [],
                stats: { events: 0, samples: 0, handlerMs: 0, maxHandlerMs: 0 } };
window.padState = state;   // read by the end-to-end test and the input benchmark

function status(text, error) {
  $("status").textContent = text;
  $("status").className = error ? "error" : "";
}

// a server that does not answer: say so at once and look for it every 2 s until it is back
let lostSince = null;
function connectionLost() {
  if (lostSince !== null) return;
  lostSince = Date.now();
  document.body.classList.add("offline");
  const retry = async () => {
    status(`connection lost ${Math.round((Date.now() - lostSince) / 1000)} s ago, retrying ...`, true);
    try {
      if ((await fetch("/api/health")).ok) {
        lostSince = null; document.body.classList.remove("offline");
        return status("connection restored");
      }
    } catch (error) { /* still gone */ }
    setTimeout(retry, 2000);
  };
  retry();
}

async function api(method, path, body) {
  let response;
  try {
    response = await fetch(path, { method, headers: body ? { "Content-Type": "application/json" } : {},
                                   body: body ? JSON.stringify(body) : undefined });
  } catch (error) {          // no answer at all: the server is down or the network gone
    connectionLost();
    throw new Error("connection lost: the server does not answer");
  }
  const data = await response.json().catch(() => ({}));
  if (!response.ok) {
    const error = new Error(data.error || `${response.status} ${response.statusText}`);
    if (response.status === 503) error.retryAfter = Number(response.headers.get("Retry-After")) || 1;
    throw error;
  }
  return data;
}

// a busy server (503) says when to come back: wait that long, telling the user, then ask again
async function patiently(method, path, body, what, tries = 5) {
  for (let attempt = 1; ; attempt++) {
    try { return await api(method, path, body); } catch (error) {
      if (!error.retryAfter || attempt >= tries) throw error;
      status(`server busy, ${what} again in ${error.retryAfter} s ...`);
      await new Promise((done) => setTimeout(done, 1000 * error.retryAfter));
      status(`${what} ...`);
    }
  }
}

// ------------------------------------------------------------------ drawing the ink
function inkStyle() {
  ctx.lineCap = "round"; ctx.lineJoin = "round"; ctx.strokeStyle = "#1a237e";
}

function segment(stroke, i) {       // one piece of ink, width from pressure
  const p = stroke.p ? stroke.p[i] : 0.5;
  ctx.lineWidth = 1 + 3 * p;
  ctx.beginPath();
  ctx.moveTo(stroke.x[i - 1], stroke.y[i - 1]);
  ctx.lineTo(stroke.x[i], stroke.y[i]);
  ctx.stroke();
}

function drawStrokes(strokes, upTo) {
  ctx.clearRect(0, 0, pad.width, pad.height);
  inkStyle();
  for (const stroke of strokes) {
    for (let i = 0; i < stroke.t.length && (upTo === undefined || stroke.t[i] <= upTo); i++) {
      if (i === 0) { ctx.fillStyle = "#1a237e"; ctx.fillRect(stroke.x[0] - 1, stroke.y[0] - 1, 2, 2); }
      else segment(stroke, i);
    }
  }
}

function clearOverlay() { overlay.replaceChildren(); }

function svg(tag, attrs, parent = overlay) {
  const node = document.createElementNS(SVG, tag);
  for (const [key, value] of Object.entries(attrs)) node.setAttribute(key, value);
  parent.appendChild(node);
  return node;
}

const pointsAttr = (xy) => xy.map(([x, y]) => `${x},${y}`).join(" ");

// ------------------------------------------------------------------ recording
// Every pointer sample counts: getCoalescedEvents() gives the samples the browser merged
// into one pointermove (pens and mice report at 120 Hz or more); times are the events' own
// high-resolution timestamps in ms.
function addSample(stroke, e) {
  const rect = pad.getBoundingClientRect();
  const t = e.timeStamp, last = stroke.t.length ? stroke.t[stroke.t.length - 1] : -Infinity;
  const previousEnd = state.strokes.length ? state.strokes[state.strokes.length - 1].t.slice(-1)[0] : -Infinity;
  if (t <= last || t <= previousEnd) return false;       // the API needs strictly increasing times
  stroke.t.push(t);
  stroke.x.push(Math.round((e.clientX - rect.left) * 100) / 100);
  stroke.y.push(Math.round((e.clientY - rect.top) * 100) / 100);
  stroke.p.push(e.pointerType === "mouse" && e.pressure === 0 ? 0.5 : Math.min(Math.max(e.pressure, 0), 1));
  return true;
}

pad.addEventListener("pointerdown", (e) => {
  if (state.recording) newInk();
  try { pad.setPointerCapture(e.pointerId); } catch (error) { /* a synthetic pointer: nothing to capture */ }
  const stroke = { t: [], x: [], y: [], p: [], pointer: ["pen", "touch"].includes(e.pointerType) ? e.pointerType : "mouse" };
  if (addSample(stroke, e)) { state.current = stroke; inkStyle(); }
  e.preventDefault();
});

pad.addEventListener("pointermove", (e) => {
  const stroke = state.current;
  if (!stroke) return;
  const started = performance.now();
  const samples = e.getCoalescedEvents ? e.getCoalescedEvents() : [e];
  inkStyle();
  for (const sample of (samples.length ? samples : [e])) {
    if (addSample(stroke, sample)) {
      state.stats.samples++;
      if (stroke.t.length > 1) segment(stroke, stroke.t.length - 1);
    }
  }
  const spent = performance.now() - started;
  state.stats.events++; state.stats.handlerMs += spent;
  state.stats.maxHandlerMs = Math.max(state.stats.maxHandlerMs, spent);
});

function endStroke(e) {
  const stroke = state.current;
  if (!stroke) return;
  if (e.type === "pointerup") addSample(stroke, e);
  state.current = null;
  state.strokes.push(stroke);
  inkInfo();
}
pad.addEventListener("pointerup", endStroke);
pad.addEventListener("pointercancel", endStroke);

function inkInfo() {
  const n = state.strokes.reduce((sum, s) => sum + s.t.length, 0);
  const first = state.strokes[0], last = state.strokes[state.strokes.length - 1];
  const seconds = n ? (last.t[last.t.length - 1] - first.t[0]) / 1000 : 0;
  $("ink-info").textContent = n ? `${state.strokes.length} strokes, ${n} samples, ${seconds.toFixed(2)} s` : "";
}

function newInk() {
  state.strokes = []; state.recording = null;
  drawStrokes([]); clearOverlay(); inkInfo();
  $("decompose").disabled = $("replay").disabled = true;
  for (const li of document.querySelectorAll("#recordings li")) li.classList.remove("selected");
}

$("clear").onclick = newInk;

// the last stroke of the ink being drawn goes (a saved recording is changed only by relabel, move, delete)
function undoStroke() {
  if (state.recording !== null) return status("a saved recording keeps its strokes: clear to draw anew", true);
  if (!state.strokes.length) return status("no stroke to undo", true);
  state.strokes.pop();
  drawStrokes(state.strokes); clearOverlay(); inkInfo();
  status(`removed the last stroke, ${state.strokes.length} left`);
}
$("undo-stroke").onclick = undoStroke;
document.addEventListener("keydown", (e) => {
  if ((e.ctrlKey || e.metaKey) && e.key === "z" && e.target.tagName !== "INPUT") { e.preventDefault(); undoStroke(); }
});
$("label").addEventListener("keydown", (e) => { if (e.key === "Enter") $("save").click(); });

$("save").onclick = async () => {
  if (!state.strokes.length) return status("draw something first", true);
  try {
    const saved = await api("POST", `/api/collections/${state.collection}/recordings`,
                            { label: $("label").value, strokes: state.strokes });
    status(`saved recording ${saved.id}: ${saved.n_points} samples, ${saved.duration.toFixed(2)} s`);
    await loadRecordings(saved.id);
    const option = $("collection").selectedOptions[0];
    option.textContent = option.textContent.replace(/\(\d+\)$/, `(${state.recordings.length})`);
  } catch (error) { status(error.message, true); }
};

// ------------------------------------------------------------------ replay at real speed
$("replay").onclick = () => {
  const strokes = state.strokes;
  if (!strokes.length) return;
  const t0 = strokes[0].t[0], end = strokes[strokes.length - 1].t.slice(-1)[0], started = performance.now();
  clearOverlay();
  const frame = (now) => {
    const elapsed = t0 + (now - started);
    drawStrokes(strokes, elapsed);
    if (elapsed < end) requestAnimationFrame(frame); else status(`replayed ${((end - t0) / 1000).toFixed(2)} s`);
  };
  requestAnimationFrame(frame);
};

// ------------------------------------------------------------------ collections and recordings
async function loadCollections(select) {
  let { collections } = await api("GET", "/api/collections");
  if (!collections.length) collections = [await api("POST", "/api/collections", { name: "my recordings" })];
  const box = $("collection");
  box.replaceChildren(...collections.map((c) => new Option(`${c.name} (${c.n_recordings ?? 0})`, c.id)));
  state.collection = select ?? Number(localStorage.getItem("collection")) ?? collections[0].id;
  if (!collections.some((c) => c.id === state.collection)) state.collection = collections[0].id;
  box.value = state.collection;
  $("csv").href = `/api/collections/${state.collection}/download?format=csv`;
  $("npz").href = `/api/collections/${state.collection}/download?format=npz`;
  await loadRecordings();
}

$("collection").onchange = async () => {
  localStorage.setItem("collection", $("collection").value);
  newInk(); await loadCollections(Number($("collection").value));
};

$("new-collection").onsubmit = async (e) => {
  e.preventDefault();
  try {
    const c = await api("POST", "/api/collections", { name: $("collection-name").value });
    localStorage.setItem("collection", c.id);
    $("collection-name").value = ""; newInk(); await loadCollections(c.id);
  } catch (error) { status(error.message, true); }
};

function thumbnail(strokes, width, height) {
  const xs = strokes.flatMap((s) => s.x), ys = strokes.flatMap((s) => s.y);
  const x0 = Math.min(...xs), y0 = Math.min(...ys);
  const scale = Math.min(width / Math.max(Math.max(...xs) - x0, 1), height / Math.max(Math.max(...ys) - y0, 1)) * 0.9;
  const root = document.createElementNS(SVG, "svg");
  root.setAttribute("width", width); root.setAttribute("height", height);
  for (const s of strokes) {
    svg("polyline", { points: pointsAttr(s.x.map((x, i) => [(x - x0) * scale + 2, (s.y[i] - y0) * scale + 2])),
                      fill: "none", stroke: "#1a237e", "stroke-width": 1 }, root);
  }
  return root;
}

async function loadRecordings(selectId) {
  const { recordings } = await api("GET", `/api/collections/${state.collection}/recordings?strokes=true`);
  state.recordings = recordings;
  const list = $("recordings");
  list.replaceChildren(...recordings.map((r) => {
    const li = document.createElement("li");
    li.dataset.id = r.id;
    li.tabIndex = 0;
    li.setAttribute("aria-label", `recording ${r.id} ${r.label || "(no label)"}, ${r.n_points} samples`);
    const caption = document.createElement("small");
    caption.textContent = `#${r.id} ${r.label || ""} · ${r.n_points} samples`;
    li.append(thumbnail(r.strokes, 230, 70), document.createElement("br"), caption, curationButtons(r));
    li.onclick = () => showRecording(r);
    li.onkeydown = (e) => { if (e.key === "Enter" || e.key === " ") { e.preventDefault(); showRecording(r); } };
    return li;
  }));
  const selected = recordings.find((r) => r.id === selectId);
  if (selected) showRecording(selected);
  await loadLibraries();
}

// relabel, move to another collection, delete (soft, undone by the header's "undo delete")
function curationButtons(r) {
  const box = document.createElement("span");
  box.className = "curation";
  const button = (text, title, action) => {
    const b = document.createElement("button");
    b.textContent = text; b.title = title;
    b.onclick = async (e) => {
      e.stopPropagation();
      try { await action(); } catch (error) { status(error.message, true); }
    };
    box.append(b);
  };
  button("relabel", "give this recording another label", async () => {
    const label = prompt(`new label of recording ${r.id}`, r.label || "");
    if (label === null) return;
    await api("PATCH", `/api/recordings/${r.id}`, { label });
    status(`recording ${r.id} is now labelled "${label}"`);
    await loadRecordings(r.id);
  });
  const move = document.createElement("select");
  move.title = "move this recording to another collection";
  move.append(new Option("move to ...", ""),
              ...[...$("collection").options].filter((o) => Number(o.value) !== state.collection)
                .map((o) => new Option(o.textContent.replace(/ \(\d+\)$/, ""), o.value)));
  move.onclick = (e) => e.stopPropagation();
  move.onchange = async () => {
    if (!move.value) return;
    try {
      await api("PATCH", `/api/recordings/${r.id}`, { collection_id: Number(move.value) });
      status(`moved recording ${r.id} to ${move.selectedOptions[0].textContent}`);
      await loadCollections(state.collection);
    } catch (error) { status(error.message, true); }
  };
  box.append(move);
  button("delete", "leave this recording out of every fit, run and export (undo in the header)", async () => {
    await api("DELETE", `/api/recordings/${r.id}`);
    if (state.recording === r.id) newInk();
    state.deleted = r.id;
    status(`deleted recording ${r.id}`);
    $("undo-delete").hidden = false;
    await loadCollections(state.collection);
  });
  return box;
}

$("undo-delete").onclick = async () => {
  if (state.deleted === undefined) return;
  try {
    await api("POST", `/api/recordings/${state.deleted}/restore`);
    status(`restored recording ${state.deleted}`);
    $("undo-delete").hidden = true;
    const restored = state.deleted;
    state.deleted = undefined;
    await loadCollections(state.collection);
    const r = state.recordings.find((x) => x.id === restored);
    if (r) showRecording(r);
  } catch (error) { status(error.message, true); }
};

function showRecording(r) {
  state.strokes = r.strokes; state.recording = r.id;
  drawStrokes(r.strokes); clearOverlay(); inkInfo();
  showResult("");     // the numbers of another recording would be stale
  $("decompose").disabled = $("replay").disabled = false;
  for (const li of document.querySelectorAll("#recordings li")) li.classList.toggle("selected", Number(li.dataset.id) === r.id);
}

// ------------------------------------------------------------------ results, each number explained on hover
const MM_NOTE = "mm on the pad: CSS millimetres (96 px per inch at the browser's zoom), not the size on the glass";

function showResult(text, explanation = "") {
  $("result-info").textContent = text;
  $("result-info").title = explanation ? `${explanation}. ${MM_NOTE}.` : "";
}

// ------------------------------------------------------------------ decomposition
function drawDecomposition(result) {
  clearOverlay();
  svg("polyline", { points: pointsAttr(result.reproduction), class: "reproduction" });
  for (const [x, y] of result.points) svg("circle", { cx: x, cy: y, r: 4, class: "segpoint" });
}

$("decompose").onclick = async () => {
  if (!state.recording) return;
  status("decomposing ...");
  try {
    const result = await patiently("POST", `/api/recordings/${state.recording}/decompose`,
                                   { library: $("library").value, criterion: $("criterion").value },
                                   "decomposing");
    drawDecomposition(result);
    showResult(`${result.n_segments} primitives of ${result.library}, ` +
      `${result.n_via_points} via points, RMSE ${Math.sqrt(result.pmse).toFixed(3)} mm`,
           "via points: the segmentation points between the primitives (red dots), ends included; RMSE: the " +
           "root of the PMSE (Eq. 7.2), the mean squared distance of the ink from the primitives placed " +
           "between the via points");
    status(`decomposed in ${(result.seconds * 1000).toFixed(0)} ms${result.cached ? " (stored)" : ""}`);
  } catch (error) { status(error.message, true); }
};

async function loadLibraries() {
  const { libraries } = await api("GET", "/api/libraries");
  const box = $("library"), keep = box.value;
  box.replaceChildren(new Option("mjm7"), new Option("mjm51"),
                      ...libraries.map((l) => new Option(`${l.name}: ${l.n_primitives} primitives`, `lib:${l.id}`)));
  box.value = [...box.options].some((o) => o.value === keep) ? keep : "mjm51";
}

// ------------------------------------------------------------------ runs: fits and bootstraps
function drawPrimitives(snapshot) {
  const box = $("primitives");
  box.replaceChildren(...snapshot.primitives.map((p) => {
    const figure = document.createElement("figure");
    const root = document.createElementNS(SVG, "svg");
    root.setAttribute("width", 72); root.setAttribute("height", 48);
    // the normalised path runs from (0, 0) to (1, 0); fit its bounding box, y up
    const xs = p.path.map((q) => q[0]), ys = p.path.map((q) => q[1]);
    const x0 = Math.min(...xs), y1 = Math.max(...ys);
    const scale = Math.min(64 / Math.max(Math.max(...xs) - x0, 1e-9), 40 / Math.max(y1 - Math.min(...ys), 1e-9));
    svg("polyline", { points: pointsAttr(p.path.map(([x, y]) => [4 + scale * (x - x0), 4 + scale * (y1 - y)])),
                      fill: "none", stroke: "#1565c0", "stroke-width": 1.5 }, root);
    const caption = document.createElement("figcaption");
    caption.textContent = `${p.id} · ${p.usage}×`;
    figure.title = `${p.id}: used ${p.usage} times by the decompositions so far (its usage counter, Sec. 8.2.3)`;
    figure.append(root, caption);
    return figure;
  }));
}

function drawCollection() {
  clearOverlay(); drawStrokes([]);
  for (const r of state.recordings) {
    for (const s of r.strokes) svg("polyline", { points: pointsAttr(s.x.map((x, i) => [x, s.y[i]])), class: "demo" });
  }
}

function drawModel(result) {
  drawCollection();
  if (result.field) {
    const marker = svg("marker", { id: "arrow", viewBox: "0 0 6 6", refX: 5, refY: 3, markerWidth: 5, markerHeight: 5, orient: "auto" },
                       svg("defs", {}));
    svg("path", { d: "M0,0 L6,3 L0,6 z", fill: "#7e57c2" }, marker);
    result.field.from.forEach(([x, y], i) => svg("line", { x1: x, y1: y, x2: result.field.to[i][0], y2: result.field.to[i][1], class: "field" }));
    svg("circle", { cx: result.target[0], cy: result.target[1], r: 5, class: "target" });
  }
  for (const copy of result.reproductions) svg("polyline", { points: pointsAttr(copy), class: "model-copy" });
}

async function startRun(body) {
  try {
    const run = await api("POST", `/api/collections/${state.collection}/runs`, body);
    status(`run ${run.id} (${run.kind}) queued`);
    follow(run);
  } catch (error) { status(error.message, true); }
}

function follow(run) {
  const progress = $("progress"), total = run.params.iterations;
  progress.hidden = run.kind !== "bootstrap"; progress.value = 0;
  const events = new EventSource(`/api/runs/${run.id}/events`);
  events.onerror = () => { if (events.readyState !== EventSource.CLOSED) connectionLost(); };   // it reconnects
  events.addEventListener("progress", (e) => {
    const entry = JSON.parse(e.data);
    if (entry.stage) return status(`run ${run.id}: ${entry.stage} ...`);
    progress.value = entry.iteration / total;
    $("progress-text").textContent = `iteration ${entry.iteration} / ${total}: ${entry.n_library_after} primitives, ` +
      `RMSE ${entry.rmse.toFixed(3)} mm at this iteration's decomposition`;
    $("progress-text").title = "the RMSE of the decomposition that starts the iteration (Fig. 8.1, block 1), with " +
      `the library before its changes; the final number below is after the last iteration and the polish. ${MM_NOTE}.`;
    if (entry.snapshot) drawPrimitives(entry.snapshot);
    status(`run ${run.id}: bootstrapping ...`);
  });
  events.addEventListener("end", async (e) => {
    events.close();
    const end = JSON.parse(e.data);
    if (end.state !== "done") return status(`run ${run.id} ${end.state}: ${end.error || ""}`, true);
    const result = end.result;
    if (run.kind === "bootstrap") {      // the compact cycle may stop before its last iteration (no progress)
      $("progress-text").textContent += " (the last; done)";
      drawPrimitives(result);
      $("library-file").href = `/api/libraries/${result.library_id}/download`;
      $("library-file").hidden = false;
      await loadLibraries();
      $("library").value = `lib:${result.library_id}`;
      const index = run.inputs.indexOf(state.recording);
      if (index >= 0) drawDecomposition(result.decompositions[index]);
      showResult(`learned ${result.n_library} primitives, final RMSE ${result.rmse.toFixed(3)} mm`,
             "the RMSE of the recordings' decompositions with the learned library, after the last iteration " +
             "and the final polish (the heading's numbers are each iteration's, before its changes)");
    } else {
      drawModel(result);
      if (run.kind === "dmp") {
        showResult(`DMP: RMSE ${result.rmse.toFixed(3)} mm`, "RMSE of the DMP's reproductions (green) against the recordings");
      } else {
        showResult(`NiVF (${result.lyapunov}): field ${result.stable ? "verified stable" : "not verified stable"}, ` +
               `candidate mismatch M = ${result.violation.toFixed(4)}`,
               "stable: the fitted field passed its own check (no Lyapunov violation on the grid, every random " +
               "start reaching the target, as 'mplearn nivf fit' reports); M (Eq. 3.17): the share of the " +
               "recordings' samples that run against the Lyapunov candidate before the field is fitted, a " +
               "property of the candidate, not a violation of the field");
      }
    }
    status(`run ${run.id} done`);
  });
}

$("fit-nivf").onclick = () => startRun({ kind: "nivf" });
$("fit-dmp").onclick = () => startRun({ kind: "dmp" });
$("bootstrap").onclick = () => startRun({ kind: "bootstrap", iterations: Number($("iterations").value) });

loadCollections().then(() => status("ready: draw with a pen, a mouse or a finger")).catch((error) => status(error.message, true));
