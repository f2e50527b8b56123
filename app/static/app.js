// md5lint web page: send the chosen files to POST /validate and show the report, worst first;
// POST /preview for the 3D view (viewer.js); POST /report/sarif to download the report as SARIF;
// POST /fix when findings can be fixed: each changed file's diff, and the fixed file to download.
// Everything is built with textContent and setAttribute (never innerHTML): file names, messages,
// paths, help lines and source lines are untrusted text.
"use strict";

const SEV_RANK = { error: 0, warning: 1, info: 2 };
const FOLD_THRESHOLD = 10;     // as the text output: more than this many findings of one rule in a file fold
const FOLD_SHOWN = 3;          // rows a folded group shows before it is expanded
const GROUP_PAGE = 100;        // rows added per "show more" of a group
const FIRST_CHUNK = 40;        // rows rendered before the first paint
const CHUNK = 80;              // rows rendered at a time after it (more as the page scrolls)
const NO_FOLD = new Set(["MD605", "MD606"]);   // each names another file: never folded
const UNREADABLE = "MD903";
const $ = (id) => document.getElementById(id);

let current = [];            // [{file, name, bytes (Uint8Array) | null, lines (array) | null}]
const state = {
  report: null, text: null, model: null, byKey: new Map(), stream: null, section: null, list: null,
  rows: 0, selected: null, filter: { sev: { error: true, warning: true, info: true }, rule: "" },
  previewSeq: 0,
};
const timing = { json_at: null, rendered_ms: null, frame_ms: null, paint_ms: null, rows: 0 };
window.md5lintTiming = timing;

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v == null) continue;
    if (k === "class") e.className = v;
    else if (k === "text") e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
}

function token() { return $("token").value.trim(); }
function authHeaders() { const t = token(); return t ? { Authorization: "Bearer " + t } : {}; }
function plural(n, word, many) { return `${n.toLocaleString("en")} ${n === 1 ? word : (many || word + "s")}`; }

// ---- source lines, computed from the bytes the browser already has ---------------------------
function lineStarts(bytes) {
  const starts = [0];
  for (let i = 0; i < bytes.length; i++) {
    const b = bytes[i];
    if (b === 10) starts.push(i + 1);
    else if (b === 13 && bytes[i + 1] !== 10) starts.push(i + 1);
  }
  return starts;
}
const decoder = new TextDecoder("windows-1252");   // one character per byte: columns are bytes
function sourceLine(entry, n) {
  if (!entry || !entry.bytes) return null;
  if (!entry.lines) entry.lines = lineStarts(entry.bytes);
  if (n < 1 || n > entry.lines.length) return null;
  const start = entry.lines[n - 1];
  let end = n < entry.lines.length ? entry.lines[n] : entry.bytes.length;
  while (end > start && (entry.bytes[end - 1] === 10 || entry.bytes[end - 1] === 13)) end--;
  return decoder.decode(entry.bytes.subarray(start, Math.min(end, start + 400)));
}

// ---- requests ---------------------------------------------------------------------------------
function query() {
  const p = new URLSearchParams();
  p.set("fail_on", $("fail-on").value);
  if ($("select").value.trim()) p.set("select", $("select").value.trim());
  if ($("ignore").value.trim()) p.set("ignore", $("ignore").value.trim());
  return p.toString();
}

async function problemText(resp) {
  try {
    const p = await resp.json();
    return `${p.title || resp.statusText} (${p.status || resp.status})${p.detail ? ": " + p.detail : ""}`;
  } catch (_) {
    return `HTTP ${resp.status} ${resp.statusText}`;
  }
}

function uploadForm() {
  const form = new FormData();
  for (const c of current) form.append("file", c.file, c.file.name);
  if ($("mesh").value) form.append("mesh", $("mesh").value);
  return form;
}

async function validate() {
  if (!current.length) return;
  $("error").hidden = true;
  $("result").hidden = true;
  $("fixes").hidden = true;
  $("fixbar").hidden = true;
  $("status").textContent = `Checking ${plural(current.length, "file")}…`;
  document.body.dataset.state = "busy";
  const preview = loadPreview();          // in parallel: the report does not wait for the 3D view
  try {
    const resp = await fetch("/validate?" + query(), { method: "POST", body: uploadForm(), headers: authHeaders() });
    if (!resp.ok) throw new Error(await problemText(resp));
    const text = await resp.text();
    const report = JSON.parse(text);
    timing.json_at = performance.now();
    timing.rendered_ms = timing.frame_ms = timing.paint_ms = null;
    performance.mark("md5lint:report-json");
    $("status").textContent = "";
    render(report, text);
    offerFixes(report);
    document.body.dataset.state = "done";
    preview.then((ok) => ok && afterPreview());
  } catch (e) {
    $("status").textContent = "";
    $("error").textContent = "The files could not be checked. " + e.message;
    $("error").hidden = false;
    document.body.dataset.state = "failed";
  }
}

async function loadPreview() {
  const seq = ++state.previewSeq;
  const view = window.md5view;
  if (!view) return false;
  view.clear("Loading the 3D preview…");
  document.body.dataset.preview = "loading";
  try {
    const resp = await fetch("/preview", { method: "POST", body: uploadForm(), headers: authHeaders() });
    if (!resp.ok) throw new Error(await problemText(resp));
    const buffer = await resp.arrayBuffer();
    if (seq !== state.previewSeq) return false;
    view.load(buffer);
    document.body.dataset.preview = "ready";
    return true;
  } catch (e) {
    if (seq !== state.previewSeq) return false;
    view.clear("No 3D preview: " + e.message);
    document.body.dataset.preview = "failed";
    return false;
  }
}

// when both the report and the preview are in: pick what to show, fill missing statistics
function afterPreview() {
  const view = window.md5view;
  if (!view || !state.model) return;
  for (const p of document.querySelectorAll("p.stats[data-empty]")) {
    const s = view.statsFor(p.dataset.path);
    const text = s && statsText(s);
    if (text) { p.textContent = text; p.removeAttribute("data-empty"); p.title = "from the 3D preview"; }
  }
  if (state.selected && state.byKey.has(state.selected)) {
    const item = state.byKey.get(state.selected);
    view.focus(item.file.f.path, item.d);
  } else {
    // the file of the worst finding; with nothing to point at, an anim on its mesh (the most to see)
    const views = view.views();
    const clean = !state.model.length || state.model[0].worst === 3;
    const animated = views.find((v) => v.kind === "anim" && v.skinned);
    const first = state.model.find((m) => views.some((v) => v.path === m.f.path));
    if (clean && animated) view.show(animated.id);
    else if (first) view.show(first.f.path);
    else if (views.length) view.show(views[0].id);
  }
  document.body.dataset.preview = "shown";
}

// ---- the report model: files worst first, findings by severity, rule, position; folds ---------
function cmpDiag(a, b) {
  return SEV_RANK[a.severity] - SEV_RANK[b.severity] || (a.code < b.code ? -1 : a.code > b.code ? 1 : 0) ||
    a.line - b.line || a.column - b.column;
}

function buildModel(report) {
  state.byKey = new Map();
  const files = report.files.map((f, index) => {
    const diags = f.diagnostics.map((d, i) => ({ d, key: `${index}:${i}` })).sort((a, b) => cmpDiag(a.d, b.d));
    const counts = { error: 0, warning: 0, info: 0 };
    for (const { d } of diags) counts[d.severity]++;
    let worst = diags.length ? SEV_RANK[diags[0].d.severity] : 3;
    for (const [sev, n] of Object.entries(f.omitted || {})) if (n > 0 && SEV_RANK[sev] < worst) worst = SEV_RANK[sev];
    const file = { f, index, diags, counts, worst };
    for (const x of diags) { x.file = file; state.byKey.set(x.key, x); }
    return file;
  });
  return files.sort((a, b) => a.worst - b.worst || a.index - b.index);
}

function visible(x) { return state.filter.sev[x.d.severity] && (!state.filter.rule || x.d.code === state.filter.rule); }
function filtering() { const f = state.filter; return !f.sev.error || !f.sev.warning || !f.sev.info || !!f.rule; }

// the items of one file under the filter: single findings and folded groups (at their first finding)
function itemsOf(file) {
  const shown = file.diags.filter(visible);
  const count = new Map();
  for (const x of shown) count.set(x.d.code, (count.get(x.d.code) || 0) + 1);
  const groups = new Map();
  const items = [];
  for (const x of shown) {
    const code = x.d.code;
    if (count.get(code) > FOLD_THRESHOLD && !NO_FOLD.has(code)) {
      let g = groups.get(code);
      if (!g) {
        g = { group: true, code, rule: x.d.rule, severity: x.d.severity, items: [] };
        groups.set(code, g);
        items.push(g);
      }
      g.items.push(x);
    } else items.push(x);
  }
  return items;
}

// ---- rendering --------------------------------------------------------------------------------
function ruleLink(code, label) {
  const a = el("a", { href: `/rules/${encodeURIComponent(code)}`, target: "_blank", rel: "noopener",
                      class: "rule-link", text: label || code });
  a.addEventListener("click", openWithToken);
  return a;
}

async function openWithToken(ev) {
  if (!token()) return;               // no token: a plain link works
  ev.preventDefault();
  const resp = await fetch(ev.currentTarget.href, { headers: { ...authHeaders(), Accept: "text/html" } });
  const html = await resp.text();
  const url = URL.createObjectURL(new Blob([html], { type: "text/html" }));
  window.open(url, "_blank", "noopener");
}

function sevBadge(sev) { return el("span", { class: "sev sev-" + sev, text: sev }); }

function statsText(s) {
  if (!s) return "";
  const parts = [];
  const add = (n, one, many) => { if (n != null) parts.push(plural(n, one, many)); };
  if (s.frames != null) {
    let t = plural(s.frames, "frame");
    if (s.frame_rate != null) t += ` at ${s.frame_rate} fps`;
    if (s.duration != null) t += ` (${s.duration.toFixed(2)} s)`;
    parts.push(t);
  }
  add(s.joints, "joint");
  add(s.meshes, "mesh", "meshes");
  add(s.verts, "vertex", "vertices");
  add(s.tris, "triangle");
  add(s.weights, "weight");
  add(s.animated_components, "animated component");
  add(s.cuts, "cut");
  return parts.join(" · ");
}

const HOW = { explicit: "chosen", config: "from the configuration", folder: "same folder", prefix: "file-name prefix" };

function pairingText(f, report) {
  if (f.kind === "md5mesh" && f.pairing) return `checked against ${f.pairing}`;
  if (f.kind !== "md5anim") return null;
  if (f.diagnostics.some((d) => d.code === UNREADABLE)) return null;
  if (!f.paired_mesh) return "not checked against a mesh: drop the mesh too";
  let how = HOW[f.pairing] || f.pairing || "";
  if (f.pairing === "def") {
    const defs = report.files.filter((x) => x.kind === "def").map((x) => x.path);
    how = defs.length === 1 ? `from ${defs[0]}` : "from a .def file";
  }
  const checked = report.files.some((x) => x.path === f.paired_mesh);
  return `checked against ${f.paired_mesh}` + (how ? ` (${how}${checked ? "" : ", found on disk"})` : "");
}

function render(report, text) {
  state.report = report;
  state.text = text;
  state.selected = null;
  state.model = buildModel(report);
  document.body.dataset.hasReport = "1";
  const s = report.summary;
  const verdict = $("verdict");
  verdict.className = "verdict " + report.verdict;
  verdict.textContent = "";
  const total = s.errors + s.warnings + s.infos;
  verdict.append(el("span", { class: "verdict-word", text: report.verdict === "valid" ? "Valid" : "Invalid" }),
                 el("span", { class: "verdict-sub", text:
                   (total ? `${plural(s.errors, "error")}, ${plural(s.warnings, "warning")}, ${plural(s.infos, "info")}`
                          : "no problems found") + ` in ${plural(s.files, "file")}` +
                   (report.verdict === "valid" ? (total ? " — none at the chosen level" : "")
                                               : ` — problems at or above “${$("fail-on").value}”`) }));
  renderWorst();
  const counts = $("counts");
  counts.textContent = "";
  for (const [key, n, one, many] of [["error", s.errors, "error", "errors"], ["warning", s.warnings, "warning", "warnings"],
                                      ["info", s.infos, "info", "infos"], ["files", s.files, "file", "files"]]) {
    counts.append(el("li", { class: "count count-" + key, "data-sev": key },
                     el("b", { text: n.toLocaleString("en") }), " " + (n === 1 ? one : many)));
  }
  fillRuleFilter();
  $("result").hidden = false;
  renderFiles();
}

function renderWorst() {
  const box = $("worst");
  box.textContent = "";
  const file = state.model[0];
  const x = file && file.diags[0];
  if (!x) { box.hidden = true; return; }
  const d = x.d;
  const go = el("button", { type: "button", class: "secondary small", text: "show" });
  go.addEventListener("click", () => { reveal(x.key); select(x.key); });
  box.dataset.sev = d.severity;
  box.append(el("span", { class: "worst-label", text: "Worst finding" }), sevBadge(d.severity), " ", ruleLink(d.code), " ",
             el("span", { class: "rule-name", text: d.rule }), " ",
             el("span", { class: "worst-where", text: `${file.f.path}:${d.line}:${d.column}` }), " ",
             el("span", { class: "msg", text: d.message }), " ", go);
  box.hidden = false;
}

function fillRuleFilter() {
  const sel = $("rule-filter");
  const keep = state.filter.rule;
  sel.textContent = "";
  sel.append(el("option", { value: "", text: "all rules" }));
  const by = new Map();
  for (const file of state.model) for (const { d } of file.diags) {
    const r = by.get(d.code) || { code: d.code, rule: d.rule, sev: SEV_RANK[d.severity], n: 0 };
    r.n++; r.sev = Math.min(r.sev, SEV_RANK[d.severity]);
    by.set(d.code, r);
  }
  const rules = [...by.values()].sort((a, b) => a.sev - b.sev || (a.code < b.code ? -1 : 1));
  for (const r of rules) sel.append(el("option", { value: r.code, text: `${r.code} ${r.rule} (${r.n.toLocaleString("en")})` }));
  state.filter.rule = by.has(keep) ? keep : "";
  sel.value = state.filter.rule;
}

function* rowStream() {
  let hidden = 0;
  for (const file of state.model) {
    const items = itemsOf(file);
    if (filtering() && !items.length && file.diags.length) { hidden++; continue; }
    yield { kind: "file", file, items };
    for (const it of items) yield { kind: it.group ? "group" : "diag", file, it };
  }
  state.hiddenFiles = hidden;
}

function renderFiles() {
  const files = $("files");
  files.textContent = "";
  state.stream = rowStream();
  state.rows = 0;
  state.firstRow = true;
  state.shownFindings = 0;
  renderMore(FIRST_CHUNK);
  updateFilterNote();
  // the time from the report JSON to the first rows (a new report's first render only)
  const measuring = timing.json_at != null && timing.rendered_ms == null;
  if (measuring) timing.rendered_ms = performance.now() - timing.json_at;
  // the rest once the first rows are on screen
  requestAnimationFrame(() => setTimeout(() => {
    if (measuring) timing.frame_ms = performance.now() - timing.json_at;
    keepFilling();
  }, 0));
}

function renderMore(n) {
  if (!state.stream) return false;
  const files = $("files");
  for (let i = 0; i < n; i++) {
    const next = state.stream.next();
    if (next.done) { state.stream = null; timing.rows = state.rows; updateFilterNote(); return false; }
    const row = next.value;
    if (row.kind === "file") {
      const sec = fileSection(row.file, row.items);
      files.append(sec);
      state.section = sec;
      state.list = sec.querySelector("ol.findings");
    } else if (row.kind === "diag") {
      state.list.append(diagRow(row.it, row.file, true));
    } else {
      state.list.append(groupRow(row.it, row.file));
    }
    state.rows++;
  }
  timing.rows = state.rows;
  return true;
}

// render more rows while the end of the list is near the viewport
let filling = false;
function keepFilling() {
  if (filling) return;
  filling = true;
  requestAnimationFrame(function step() {
    const s = $("more-sentinel").getBoundingClientRect();
    if (state.stream && s.top < window.innerHeight + 1200 && renderMore(CHUNK)) requestAnimationFrame(step);
    else filling = false;
  });
}

function fileSection(file, items) {
  const f = file.f;
  const sec = el("section", { class: "file worst-" + (["error", "warning", "info", "clean"][file.worst]), "data-path": f.path });
  const c = file.counts;
  sec.append(el("h2", {}, el("span", { class: "file-name", text: f.path }), el("span", { class: "kind", text: f.kind }),
                el("span", { class: "file-counts", text:
                  `${plural(c.error, "error")}, ${plural(c.warning, "warning")}, ${plural(c.info, "info")}` })));
  const pairing = pairingText(f, state.report);
  if (pairing) sec.append(el("p", { class: "pairing" + (f.paired_mesh || f.kind !== "md5anim" ? "" : " unpaired"), text: pairing }));
  const stats = statsText(f.stats);
  const sp = el("p", { class: "stats", "data-path": f.path, text: stats });
  if (!stats) sp.setAttribute("data-empty", "1");
  sec.append(sp);
  const extra = [];
  const omitted = Object.values(f.omitted || {}).reduce((a, b) => a + b, 0);
  if (omitted) extra.push(`${plural(omitted, "more finding")} counted but not listed (the per-file cap)`);
  if (f.suppressed) extra.push(`${plural(f.suppressed, "finding")} suppressed`);
  if (extra.length) sec.append(el("p", { class: "file-meta", text: extra.join(" · ") }));
  if (!f.diagnostics.length) sec.append(el("p", { class: "clean", text: "No problems found in this file." }));
  else if (!items.length) sec.append(el("p", { class: "file-meta", text: "No findings match the filter." }));
  sec.append(el("ol", { class: "findings" }));
  return sec;
}

function diagRow(x, file, full, groupHelp) {
  const d = x.d;
  const li = el("li", { class: "diag", "data-sev": d.severity, tabindex: "0", "data-key": x.key, "data-code": d.code,
                        "data-path": d.path || null });
  const msg = el("span", { class: "msg", text: d.message });
  const head = el("div", { class: "diag-head" });
  if (state.firstRow) {
    // Element Timing (on the block its text aggregates to): when this row is first painted
    head.setAttribute("elementtiming", "md5lint-first-finding");
    li.classList.add("first-finding");
    state.firstRow = false;
  }
  state.shownFindings++;
  if (full) head.append(sevBadge(d.severity), " ", ruleLink(d.code), " ", el("span", { class: "rule-name", text: d.rule }), " ");
  head.append(el("span", { class: "loc", text: `line ${d.line}, col ${d.column}` }), " ", msg);
  if (d.path) head.append(" ", el("code", { class: "path", text: d.path }));
  li.append(head);
  if (d.help && d.help !== groupHelp) li.append(el("p", { class: "help", text: d.help }));
  if (file.entry === undefined) file.entry = current.find((c) => c.name === file.f.path) || null;
  const text = sourceLine(file.entry, d.line);
  if (text !== null && text !== "") {
    const a = Math.min(text.length, Math.max(0, d.column - 1));
    const b = d.end_line === d.line ? Math.min(text.length, Math.max(a + 1, d.end_column - 1)) : text.length;
    li.append(el("pre", { class: "src" },
      el("span", { class: "ln", text: String(d.line).padStart(5) + " │ " }),
      text.slice(0, a), el("mark", { text: text.slice(a, b) || " " }), text.slice(b)));
  }
  if (state.selected === x.key) li.classList.add("selected");
  return li;
}

function groupRow(g, file) {
  const li = el("li", { class: "group", "data-sev": g.severity, "data-code": g.code, "data-count": String(g.items.length) });
  const help = g.items[0].d.help;
  const toggle = el("button", { type: "button", class: "secondary small expand", "aria-expanded": "false",
                                text: `show all ${g.items.length.toLocaleString("en")}` });
  li.append(el("div", { class: "group-head" }, sevBadge(g.severity), " ", ruleLink(g.code), " ",
               el("span", { class: "rule-name", text: g.rule }), " ",
               el("span", { class: "n", text: `×${g.items.length.toLocaleString("en")} in this file` }), " ", toggle));
  if (help) li.append(el("p", { class: "help group-help", text: help }));
  const ol = el("ol", { class: "diags" });
  li.append(ol);
  const more = el("button", { type: "button", class: "secondary small more", hidden: "" });
  li.append(more);
  let shown = 0;
  const fill = (upto) => {
    for (; shown < Math.min(upto, g.items.length); shown++) ol.append(diagRow(g.items[shown], file, false, help));
    const left = g.items.length - shown;
    more.hidden = !(left > 0 && toggle.getAttribute("aria-expanded") === "true");
    more.textContent = `show ${Math.min(GROUP_PAGE, left).toLocaleString("en")} more (${left.toLocaleString("en")} left)`;
  };
  fill(FOLD_SHOWN);
  toggle.addEventListener("click", () => {
    const open = toggle.getAttribute("aria-expanded") !== "true";
    toggle.setAttribute("aria-expanded", String(open));
    if (open) {
      toggle.textContent = "show fewer";
      fill(shown + GROUP_PAGE);
    } else {
      while (ol.children.length > FOLD_SHOWN) ol.lastChild.remove();
      shown = Math.min(shown, FOLD_SHOWN);
      toggle.textContent = `show all ${g.items.length.toLocaleString("en")}`;
      fill(FOLD_SHOWN);
    }
  });
  more.addEventListener("click", () => fill(shown + GROUP_PAGE));
  g.reveal = (key) => {         // make sure the finding with this key is rendered
    const at = g.items.findIndex((x) => x.key === key);
    if (at < 0) return;
    if (at >= shown) {
      toggle.setAttribute("aria-expanded", "true");
      toggle.textContent = "show fewer";
      fill(at + 1);
    }
  };
  li.groupRef = g;
  return li;
}

function updateFilterNote() {
  const note = $("filter-note");
  if (!filtering()) { note.hidden = true; return; }
  let shown = 0, total = 0;
  for (const file of state.model) for (const x of file.diags) { total++; if (visible(x)) shown++; }
  const hidden = state.stream ? null : state.hiddenFiles;
  note.textContent = `Showing ${plural(shown, "finding")} of ${total.toLocaleString("en")}` +
    (hidden ? `; ${plural(hidden, "file")} without a matching finding ${hidden === 1 ? "is" : "are"} hidden.` : ".");
  note.hidden = false;
}

// ---- selection: a finding -> the 3D view --------------------------------------------------------
function rowFor(key) { return document.querySelector(`li.diag[data-key="${CSS.escape(key)}"]`); }

function reveal(key) {
  let li = rowFor(key);
  const x = state.byKey.get(key);
  if (!li && x) {
    // render on until its row (or its group) exists
    while (!li && state.stream && renderMore(CHUNK)) li = rowFor(key);
    if (!li) for (const g of document.querySelectorAll("li.group")) {
      if (g.groupRef && g.groupRef.items.some((i) => i.key === key)) { g.groupRef.reveal(key); li = rowFor(key); break; }
    }
  }
  if (li) li.scrollIntoView({ block: "center" });
  return li;
}

function select(key) {
  const x = state.byKey.get(key);
  if (!x) return;
  for (const old of document.querySelectorAll("li.diag.selected")) old.classList.remove("selected");
  state.selected = key;
  const li = rowFor(key);
  if (li) li.classList.add("selected");
  if (window.md5view) window.md5view.focus(x.file.f.path, x.d);
}

function onFindingClick(e) {
  if (e.target.closest("a, button")) return;
  const li = e.target.closest("li.diag");
  if (li) select(li.dataset.key);
}

// ---- downloads ----------------------------------------------------------------------------------
function saveBlob(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = el("a", { href: url, download: name, hidden: "" });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 30_000);
}

function downloadJson() {
  if (state.text) saveBlob(new Blob([state.text], { type: "application/json" }), "md5lint-report.json");
}

async function downloadSarif() {
  if (!state.text) return;
  const button = $("download-sarif");
  button.disabled = true;
  try {
    const resp = await fetch("/report/sarif", { method: "POST", body: state.text,
                                                headers: { ...authHeaders(), "Content-Type": "application/json" } });
    if (!resp.ok) throw new Error(await problemText(resp));
    saveBlob(await resp.blob(), "md5lint-report.sarif");
  } catch (e) {
    $("error").textContent = "The SARIF report could not be made. " + e.message;
    $("error").hidden = false;
  } finally {
    button.disabled = false;
  }
}

// ---- fixes (POST /fix): offered after a check; a diff and a download per changed file -----------
const DIFF_LINES = 3000;       // diff lines shown per file (the download is always the whole file)
const fixState = { result: null, busy: false };

function fixableCounts(report) {
  let safe = 0, unsafe = 0;
  for (const f of report.files) for (const d of f.diagnostics) {
    if (!d.fix) continue;
    if (d.fix.applicability === "safe") safe++; else unsafe++;
  }
  return { safe, unsafe };
}

function offerFixes(report) {
  const { safe, unsafe } = fixableCounts(report);
  const n = safe + unsafe;
  $("fixbar").hidden = !n;
  $("fix-note").textContent = n ? `${plural(n, "finding")} can be fixed` +
    (unsafe ? ` (${unsafe.toLocaleString("en")} only by an unsafe fix, which changes what the engine does)` : "") : "";
  $("fix-safe").disabled = fixState.busy || !safe;
  $("fix-unsafe").disabled = fixState.busy || !unsafe;
}

async function runFix(unsafe) {
  if (!current.length || fixState.busy) return;
  fixState.busy = true;
  offerFixes(state.report);
  $("error").hidden = true;
  $("status").textContent = `Fixing ${plural(current.length, "file")}…`;
  document.body.dataset.fix = "busy";
  try {
    const resp = await fetch(`/fix?${query()}&unsafe_fixes=${unsafe}`,
                             { method: "POST", body: uploadForm(), headers: authHeaders() });
    if (!resp.ok) throw new Error(await problemText(resp));
    const result = await resp.json();
    $("status").textContent = "";
    renderFixes(result, unsafe);
    document.body.dataset.fix = "done";
  } catch (e) {
    $("status").textContent = "";
    $("error").textContent = "The files could not be fixed. " + e.message;
    $("error").hidden = false;
    document.body.dataset.fix = "failed";
  } finally {
    fixState.busy = false;
    if (state.report) offerFixes(state.report);
  }
}

function bytesOf(b64) {
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function diffView(text) {
  const pre = el("pre", { class: "diff" });
  const lines = text.split("\n");
  if (lines.length && lines[lines.length - 1] === "") lines.pop();
  for (const raw of lines.slice(0, DIFF_LINES)) {
    const line = raw.replace(/\r$/, "");
    const cls = line.startsWith("+++") || line.startsWith("---") ? "meta" : line.startsWith("@@") ? "hunk"
      : line[0] === "+" ? "add" : line[0] === "-" ? "del" : null;
    pre.append(el("span", { class: cls, text: line || " " }));
  }
  if (lines.length > DIFF_LINES)
    pre.append(el("span", { class: "meta", text: `… ${plural(lines.length - DIFF_LINES, "more line")} (the download has them all)` }));
  return pre;
}

function renderFixes(result, unsafe) {
  fixState.result = result;
  const box = $("fix-files");
  box.textContent = "";
  let fixed = 0, files = 0;
  for (const f of result.files) {
    const n = Object.values(f.fixed).reduce((a, b) => a + b, 0);
    if (f.changed) { fixed += n; files++; }
    if (!f.changed && !f.refused && !f.errors.length) continue;
    const sec = el("div", { class: "fixed-file", "data-path": f.path });
    const head = el("h3", {}, el("span", { class: "file-name", text: f.path }));
    if (f.changed) {
      const dl = el("button", { type: "button", class: "secondary small download-fixed", text: "Download fixed file" });
      dl.addEventListener("click", () => saveBlob(new Blob([bytesOf(f.content)], { type: "application/octet-stream" }), f.path));
      head.append(dl);
    }
    sec.append(head);
    if (n) sec.append(el("p", { class: "fixed-rules", text: Object.entries(f.fixed).map(([code, k]) => `${code} ×${k}`).join(", ") +
                                (f.unsafe ? ` (${f.unsafe.toLocaleString("en")} unsafe)` : "") }));
    if (f.refused) sec.append(el("p", { class: "fix-refused", text: f.refused }));
    for (const e of f.errors) sec.append(el("p", { class: "fix-refused", text: e }));
    if (f.changed) sec.append(diffView(f.diff + (f.diff_truncated ? "\n… (diff cut)" : "")));
    box.append(sec);
  }
  const s = result.report.summary;
  const left = s.errors + s.warnings + s.infos;
  $("fix-summary").textContent = (fixed
    ? `Fixed ${plural(fixed, "finding")} in ${plural(files, "file")}${unsafe ? " (unsafe fixes included)" : ""}; `
    : "Nothing could be fixed; ") + `${plural(left, "finding")} ${left === 1 ? "remains" : "remain"}` +
    (fixed ? ` — the fixed files are ${result.report.verdict}.` : ".");
  $("fix-recheck").hidden = !files;
  $("fixes").hidden = false;
  $("fixes").scrollIntoView({ block: "nearest" });
}

// the fixed files replace the chosen ones, and are checked again
async function recheckFixed() {
  const r = fixState.result;
  if (!r) return;
  const byName = new Map(r.files.filter((f) => f.changed).map((f) => [f.path, f]));
  current = current.map((c) => {
    const f = byName.get(c.name);
    if (!f) return c;
    const bytes = bytesOf(f.content);
    return { file: new File([bytes], c.name, { type: "application/octet-stream" }), name: c.name, bytes, lines: null };
  });
  await validate();
}

// ---- picking files ------------------------------------------------------------------------------
async function take(fileList) {
  const files = [...fileList];
  if (!files.length) return;
  current = await Promise.all(files.map(async (file) => ({
    file, name: file.name, bytes: new Uint8Array(await file.arrayBuffer()), lines: null })));
  const mesh = $("mesh");
  mesh.textContent = "";
  mesh.append(el("option", { value: "", text: "automatic" }));
  for (const c of current)
    if (c.name.toLowerCase().endsWith(".md5mesh")) mesh.append(el("option", { value: c.name, text: c.name }));
  $("recheck").disabled = false;
  await validate();
}

function initTiming() {
  if (!("PerformanceObserver" in window)) return;
  try {
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) {
        if (e.identifier === "md5lint-first-finding" && timing.json_at != null && timing.paint_ms == null) {
          const at = e.renderTime || e.loadTime;
          timing.paint_ms = at - timing.json_at;
          performance.measure("md5lint:first-finding-paint", { start: timing.json_at, end: at });
        }
      }
    }).observe({ type: "element", buffered: true });
  } catch (_) { /* no Element Timing: frame_ms is the fallback */ }
}

function init() {
  const drop = $("drop");
  const input = $("file-input");
  input.addEventListener("change", () => take(input.files));
  for (const ev of ["dragenter", "dragover"])
    drop.addEventListener(ev, (e) => { e.preventDefault(); drop.classList.add("over"); });
  for (const ev of ["dragleave", "drop"])
    drop.addEventListener(ev, (e) => { e.preventDefault(); drop.classList.remove("over"); });
  drop.addEventListener("drop", (e) => take(e.dataTransfer.files));
  drop.addEventListener("keydown", (e) => { if (e.key === "Enter" || e.key === " ") { e.preventDefault(); input.click(); } });
  $("recheck").addEventListener("click", validate);
  for (const sev of ["error", "warning", "info"]) {
    $("show-" + sev).addEventListener("change", (e) => { state.filter.sev[sev] = e.target.checked; if (state.model) renderFiles(); });
  }
  $("rule-filter").addEventListener("change", (e) => { state.filter.rule = e.target.value; if (state.model) renderFiles(); });
  $("download-json").addEventListener("click", downloadJson);
  $("download-sarif").addEventListener("click", downloadSarif);
  $("fix-safe").addEventListener("click", () => runFix(false));
  $("fix-unsafe").addEventListener("click", () => runFix(true));
  $("fix-recheck").addEventListener("click", recheckFixed);
  const files = $("files");
  files.addEventListener("click", onFindingClick);
  files.addEventListener("keydown", (e) => {
    const li = e.target.closest && e.target.closest("li.diag");
    if (li && (e.key === "Enter" || e.key === " ") && e.target === li) { e.preventDefault(); select(li.dataset.key); }
  });
  window.addEventListener("scroll", keepFilling, { passive: true });
  window.addEventListener("resize", keepFilling);
  const saved = sessionStorage.getItem("md5lint-token");
  if (saved) $("token").value = saved;
  $("token").addEventListener("change", () => sessionStorage.setItem("md5lint-token", token()));
  fetch("/version", { headers: authHeaders() }).then((r) => r.ok ? r.json() : null)
    .then((v) => { if (v) $("version").textContent = `md5lint ${v.version} · ${v.rules} rules`; })
    .catch(() => {});
  initTiming();
  if (window.md5view) window.md5view.setup();
  document.body.dataset.state = "idle";
}

document.addEventListener("DOMContentLoaded", init);
