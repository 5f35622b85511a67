// mplearn pad: records pointer strokes (pen, mouse, touch) with timestamps and pressure,
// stores them through the JSON API and draws what mplearn makes of them.
"use strict";

const $ = (id) => document.getElementById(id);
const SVG = "http://www.w3.org/2000/svg";
const pad = $("pad"), ctx = pad.getContext("2d"), overlay = $("overlay");
const state = { collection: null, strokes: [], current: null, recording: null, recordings: [],
                limits: { points: 20000 }, dropped: 0, full: false, runs: [], following: null,
                stats: { events: 0, samples: 0, handlerMs: 0, maxHandlerMs: 0 } };
window.padState = state;   // read by the end-to-end test and the input benchmark

// other tabs of this pad hear of every change and reload what they show
const tabs = "BroadcastChannel" in window ? new BroadcastChannel("mplearn-pad") : null;
function changed() { if (tabs) tabs.postMessage({ collection: state.collection }); }
if (tabs) tabs.onmessage = async () => {
  try {
    await loadCollections(state.collection, state.recording);
    status("updated: another tab changed this pad");
  } catch (error) { status(error.message, true); }
};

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
// Positions are in pad units: the pad is 900 x 420 units wide at any size on the screen
// (one unit is one CSS pixel on a screen where the whole pad fits).
const inkSamples = () => state.strokes.reduce((sum, s) => sum + s.t.length, 0) + (state.current ? state.current.t.length : 0);

function addSample(stroke, e) {
  const rect = pad.getBoundingClientRect(), scale = pad.width / pad.clientWidth;
  const t = e.timeStamp, last = stroke.t.length ? stroke.t[stroke.t.length - 1] : -Infinity;
  const previousEnd = state.strokes.length ? state.strokes[state.strokes.length - 1].t.slice(-1)[0] : -Infinity;
  if (t <= last || t <= previousEnd) { state.dropped++; return false; }   // the API needs increasing times
  if (inkSamples() >= state.limits.points) { state.full = true; return false; }
  stroke.t.push(t);
  stroke.x.push(Math.round((e.clientX - rect.left - pad.clientLeft) * scale * 100) / 100);
  stroke.y.push(Math.round((e.clientY - rect.top - pad.clientTop) * scale * 100) / 100);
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
  if (state.full || inkSamples() > 0.9 * state.limits.points) inkInfo();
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

// what the ink holds, and what did not go into it (said, never silent)
function inkInfo() {
  const n = inkSamples(), limit = state.limits.points;
  const first = state.strokes[0], last = state.strokes[state.strokes.length - 1];
  const seconds = state.strokes.length ? (last.t[last.t.length - 1] - first.t[0]) / 1000 : 0;
  const notes = [];
  if (state.dropped) notes.push(`${state.dropped} samples left out: their time stamp repeated the one before`);
  if (state.full) notes.push(`the recording is full (${limit} samples, the most one holds): save it, or undo a stroke`);
  else if (n > 0.9 * limit) notes.push(`${limit - n} samples left before this recording is full`);
  $("ink-info").textContent = (n ? `${state.strokes.length} strokes, ${n} samples, ${seconds.toFixed(2)} s` : "") +
    (notes.length ? ` (${notes.join("; ")})` : "");
  $("ink-info").className = state.full || notes.length > (state.dropped ? 1 : 0) ? "warn" : "";
  $("replay").disabled = !n;
}

function newInk() {
  state.strokes = []; state.recording = null; state.dropped = 0; state.full = false;
  drawStrokes([]); clearOverlay(); inkInfo(); showUsed(null);
  savedOnly(false);
  for (const li of document.querySelectorAll("#recordings li")) li.classList.remove("selected");
}

$("clear").onclick = newInk;

// the last stroke of the ink being drawn goes (a saved recording is changed only by relabel, move, delete)
function undoStroke() {
  if (state.recording !== null) return status("a saved recording keeps its strokes: clear to draw anew", true);
  if (!state.strokes.length) return status("no stroke to undo", true);
  state.strokes.pop();
  state.full = false;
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
    changed();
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
async function loadCollections(select, recording) {
  let { collections } = await api("GET", "/api/collections");
  if (!collections.length) collections = [await api("POST", "/api/collections", { name: "my recordings" })];
  const box = $("collection");
  box.replaceChildren(...collections.map((c) => new Option(`${c.name} (${c.n_recordings ?? 0})`, c.id)));
  state.collection = select ?? Number(localStorage.getItem("collection")) ?? collections[0].id;
  if (!collections.some((c) => c.id === state.collection)) state.collection = collections[0].id;
  box.value = state.collection;
  for (const kind of ["csv", "npz", "zip"]) $(kind).href = `/api/collections/${state.collection}/download?format=${kind}`;
  await loadRecordings(recording);
  await loadRuns();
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
    changed();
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
  const labels = [...new Set(recordings.map((r) => r.label))].sort();
  const keep = $("fit-label").value;
  $("fit-label").replaceChildren(new Option("all labels", ""), ...labels.map((l) => new Option(l || "(no label)", l)));
  if (labels.includes(keep)) $("fit-label").value = keep;
  await loadLibraries();
}

// a button whose action's failure is said in the status line (the click stays on the button)
function actionButton(text, title, action) {
  const b = document.createElement("button");
  b.textContent = text; b.title = title;
  b.onclick = async (e) => {
    e.stopPropagation();
    try { await action(); } catch (error) { status(error.message, true); }
  };
  return b;
}

// relabel, move to another collection, delete (soft, undone by the header's "undo delete")
function curationButtons(r) {
  const box = document.createElement("span");
  box.className = "curation";
  const button = (text, title, action) => box.append(actionButton(text, title, action));
  button("relabel", "give this recording another label", async () => {
    const label = prompt(`new label of recording ${r.id}`, r.label || "");
    if (label === null) return;
    await api("PATCH", `/api/recordings/${r.id}`, { label });
    status(`recording ${r.id} is now labelled "${label}"`);
    await loadRecordings(r.id);
    changed();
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
      changed();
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
    changed();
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
    changed();
  } catch (error) { status(error.message, true); }
};

// decompose works on a saved recording: say so where it is disabled
function savedOnly(saved) {
  $("decompose").disabled = !saved;
  $("decompose").title = saved ? "decompose the selected recording with the library" :
    "save the ink first, or pick a recording on the right: decompositions work on saved recordings";
}

function showRecording(r) {
  state.strokes = r.strokes; state.recording = r.id; state.dropped = 0; state.full = false;
  drawStrokes(r.strokes); clearOverlay(); inkInfo();
  showResult(""); showUsed(null);    // the numbers of another recording would be stale
  savedOnly(true);
  for (const li of document.querySelectorAll("#recordings li")) li.classList.toggle("selected", Number(li.dataset.id) === r.id);
}

// ------------------------------------------------------------------ results, each number explained on hover
const MM_NOTE = "mm on the pad: CSS millimetres (96 px per inch at the browser's zoom), not the size on the glass";

function showResult(text, explanation = "", warnings = []) {
  $("result-info").textContent = text;
  $("result-info").title = explanation ? `${explanation}. ${MM_NOTE}.` : "";
  $("warnings").replaceChildren(...warnings.map((w) => Object.assign(document.createElement("li"), { textContent: w })));
}

// the primitives a decomposition used, as thumbnails with their names and counts
function showUsed(result) {
  const box = $("used");
  box.replaceChildren();
  if (!result) return;
  box.append(Object.assign(document.createElement("span"), { textContent: "primitives used:" }),
             ...result.used.map((p) => primitiveFigure(p.path, `${p.id} · ${p.count}×`,
                                                       `${p.id}: ${p.count} of the ${result.n_segments} segments`)));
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
                                   decomposeSettings(), "decomposing");
    drawDecomposition(result);
    showResult(`${result.n_segments} primitives of ${result.library}, ` +
      `${result.n_via_points} via points, RMSE ${Math.sqrt(result.pmse).toFixed(3)} mm ` +
      `(p = ${result.precision}, stop: ${result.stop_rule})`,
           "via points: the segmentation points between the primitives (red dots), ends included; RMSE: the " +
           "root of the PMSE (Eq. 7.2), the mean squared distance of the ink from the primitives placed " +
           "between the via points; p: the precision (the drawing's size over p is the thickness the " +
           "decomposition resolves); stop: the rule that ended the segmentation", result.warnings);
    showUsed(result);
    status(`decomposed in ${(result.seconds * 1000).toFixed(0)} ms${result.cached ? " (stored)" : ""}`);
  } catch (error) { status(error.message, true); }
};

// library, criterion, precision (blank: the library's) and the stop rule of the page's controls
function decomposeSettings() {
  const body = { library: $("library").value, criterion: $("criterion").value };
  if ($("precision").value) body.precision = Number($("precision").value);
  const rule = $("stop-rule").value, value = Number($("stop-value").value);
  if (rule === "max_error") body.max_error = value;
  if (rule === "via_points") body.via_points = value;
  return body;
}
$("stop-rule").onchange = () => {
  const rule = $("stop-rule").value;
  $("stop-value").hidden = rule === "intersection";
  $("stop-value").value = rule === "max_error" ? 0.025 : 12;
  $("stop-value").step = rule === "max_error" ? 0.005 : 1;
};

async function loadLibraries() {
  const { libraries } = await api("GET", "/api/libraries");
  const box = $("library"), keep = box.value;
  box.replaceChildren(new Option("mjm7"), new Option("mjm51"),
                      ...libraries.map((l) => new Option(`${l.name}: ${l.n_primitives} primitives`, `lib:${l.id}`)));
  box.value = [...box.options].some((o) => o.value === keep) ? keep : "mjm51";
}

// ------------------------------------------------------------------ runs: fits and bootstraps
// a primitive's normalised path (from (0, 0) to (1, 0), y up) as a thumbnail with a caption
function primitiveFigure(path, text, title) {
  const figure = document.createElement("figure");
  const root = document.createElementNS(SVG, "svg");
  root.setAttribute("width", 72); root.setAttribute("height", 48);
  const xs = path.map((q) => q[0]), ys = path.map((q) => q[1]);
  const x0 = Math.min(...xs), y1 = Math.max(...ys);
  const scale = Math.min(64 / Math.max(Math.max(...xs) - x0, 1e-9), 40 / Math.max(y1 - Math.min(...ys), 1e-9));
  svg("polyline", { points: pointsAttr(path.map(([x, y]) => [4 + scale * (x - x0), 4 + scale * (y1 - y)])),
                    fill: "none", stroke: "#1565c0", "stroke-width": 1.5 }, root);
  const caption = document.createElement("figcaption");
  caption.textContent = text;
  figure.title = title;
  figure.append(root, caption);
  return figure;
}

function drawPrimitives(snapshot) {
  $("primitives").replaceChildren(...snapshot.primitives.map((p) => primitiveFigure(
    p.path, `${p.id} · ${p.usage}×`, `${p.id}: used ${p.usage} times by the decompositions so far (its usage counter, Sec. 8.2.3)`)));
}

function drawCollection(inputs) {    // the recordings a run read (a label's, or all)
  clearOverlay(); drawStrokes([]);
  for (const r of state.recordings.filter((x) => inputs.includes(x.id))) {
    for (const s of r.strokes) svg("polyline", { points: pointsAttr(s.x.map((x, i) => [x, s.y[i]])), class: "demo" });
  }
}

function drawModel(result, inputs) {
  drawCollection(inputs);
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
    const label = $("fit-label").value;
    const run = await api("POST", `/api/collections/${state.collection}/runs`,
                          label && body.kind !== "bootstrap" ? { ...body, label } : body);
    status(`run ${run.id} (${run.kind}) queued`);
    changed();
    await loadRuns();
  } catch (error) { status(error.message, true); }
}

// ------------------------------------------------------------------ the collection's runs: history, cancel, rerun
const AGO = (seconds) => { const s = Date.now() / 1000 - seconds;
  return s < 90 ? `${Math.round(s)} s ago` : s < 5400 ? `${Math.round(s / 60)} min ago` : `${Math.round(s / 3600)} h ago`; };

function outcomeText(run) {
  const o = run.outcome || {};
  if (run.state !== "done") return run.error || "";
  if (run.kind === "bootstrap") return `${o.n_library} primitives, RMSE ${o.rmse.toFixed(3)} mm`;
  if (run.kind === "dmp") return `RMSE ${o.rmse.toFixed(3)} mm`;
  return `field ${o.stable ? "verified stable" : "not verified stable"} (${o.lyapunov})`;
}

async function loadRuns() {
  const { runs } = await api("GET", `/api/runs?collection=${state.collection}`);
  state.runs = runs;
  const list = $("runs");
  list.replaceChildren(...runs.slice().reverse().map((run) => {
    const li = document.createElement("li");
    li.dataset.id = run.id; li.className = run.state;
    const what = run.kind === "bootstrap" ? `bootstrap, ${run.params.iterations} iterations` :
      `${run.kind}${run.params.label ? ` of "${run.params.label}"` : ""}`;
    const text = document.createElement("span");
    text.textContent = `#${run.id} ${what}, ${run.inputs.length} recordings: ${run.state} ` +
      `${AGO(run.finished || run.started || run.created)}. ${outcomeText(run)}`;
    li.append(text);
    const act = (label, title, action) => li.append(actionButton(label, title, action));
    if (["queued", "running"].includes(run.state)) {
      act("cancel", "stop this run; nothing it made is kept", async () => {
        await api("POST", `/api/runs/${run.id}/cancel`);
        status(`run ${run.id} cancelled`); changed(); await loadRuns();
      });
    } else {
      act("run again", "queue this run again, with its parameters, on its recordings that are not deleted", async () => {
        const again = await api("POST", `/api/runs/${run.id}/rerun`);
        status(`run ${again.id} queued (again run ${run.id})`); changed(); await loadRuns();
      });
    }
    if (run.state === "done") act("show", "draw this run's result", async () => showRun(await api("GET", `/api/runs/${run.id}`)));
    if (run.outcome && run.outcome.library_id) {
      const link = Object.assign(document.createElement("a"), { textContent: "library file",
        href: `/api/libraries/${run.outcome.library_id}/download`, title: "for mplearn decompose --library FILE" });
      li.append(link);
    }
    return li;
  }));
  const active = runs.filter((run) => ["queued", "running"].includes(run.state));
  if (active.length && state.following !== active[0].id) follow(active[0]);
  const last = runs.filter((run) => run.outcome && run.outcome.library_id).pop();
  $("library-file").hidden = !last;
  if (last) $("library-file").href = `/api/libraries/${last.outcome.library_id}/download`;
}

function follow(run) {
  const progress = $("progress"), total = run.params.iterations;
  state.following = run.id;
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
    state.following = null;
    progress.hidden = true;
    const end = JSON.parse(e.data);
    await loadRuns();
    if (end.state !== "done") return status(`run ${run.id} ${end.state}: ${end.error || ""}`, end.state !== "cancelled");
    if (run.collection_id !== state.collection) return status(`run ${run.id} done (in another collection)`);
    if (run.kind === "bootstrap") $("progress-text").textContent += " (the last; done)";
    await showRun({ ...run, ...end });
    status(`run ${run.id} done`);
  });
}

// a finished run's result on the pad: a learned library, or a model's field and reproductions
async function showRun(run) {
  const result = run.result;
  if (run.kind === "bootstrap") {
    drawPrimitives(result);
    await loadLibraries();
    $("library").value = `lib:${result.library_id}`;
    const index = run.inputs.indexOf(state.recording);
    if (index >= 0) drawDecomposition(result.decompositions[index]);
    showResult(`run ${run.id} learned ${result.n_library} primitives, final RMSE ${result.rmse.toFixed(3)} mm`,
           "the RMSE of the recordings' decompositions with the learned library, after the last iteration " +
           "and the final polish (the heading's numbers are each iteration's, before its changes)");
    return;
  }
  drawModel(result, run.inputs);
  if (run.kind === "dmp") {
    showResult(`run ${run.id}, DMP: RMSE ${result.rmse.toFixed(3)} mm`,
               "RMSE of the DMP's reproductions (green) against the recordings", result.warnings);
  } else {
    showResult(`run ${run.id}, NiVF (${result.lyapunov}): field ${result.stable ? "verified stable" : "not verified stable"}, ` +
           `candidate mismatch M = ${result.violation.toFixed(4)}`,
           "stable: the fitted field passed its own check (no Lyapunov violation on the grid, every random " +
           "start reaching the target, as 'mplearn nivf fit' reports); M (Eq. 3.17): the share of the " +
           "recordings' samples that run against the Lyapunov candidate before the field is fitted, a " +
           "property of the candidate, not a violation of the field", result.warnings);
  }
}

$("fit-nivf").onclick = () => startRun({ kind: "nivf" });
$("fit-dmp").onclick = () => startRun({ kind: "dmp" });
$("bootstrap").onclick = () => startRun({ kind: "bootstrap", iterations: Number($("iterations").value) });

savedOnly(false);
api("GET", "/api/health").then((health) => { state.limits = health.limits; })
  .then(() => loadCollections())
  .then(() => status("ready: draw with a pen, a mouse or a finger"))
  .catch((error) => status(error.message, true));
