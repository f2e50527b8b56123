// md5lint web page: send the chosen files to POST /validate and show the report.
// Everything is built with textContent (never innerHTML): file names, messages and source
// lines are untrusted text.
"use strict";

const MAX_SHOWN_PER_RULE = 200;
const SEV_ORDER = { error: 0, warning: 1, info: 2 };
const $ = (id) => document.getElementById(id);

let current = [];            // [{file, name, bytes (Uint8Array) | null, lines (array) | null}]

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v;
    else if (k === "text") e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
}

function token() { return $("token").value.trim(); }
function authHeaders() { const t = token(); return t ? { Authorization: "Bearer " + t } : {}; }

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

async function validate() {
  if (!current.length) return;
  const form = new FormData();
  for (const c of current) form.append("file", c.file, c.file.name);
  if ($("mesh").value) form.append("mesh", $("mesh").value);
  $("error").hidden = true;
  $("result").hidden = true;
  $("status").textContent = `Checking ${current.length} file${current.length > 1 ? "s" : ""}…`;
  document.body.dataset.state = "busy";
  try {
    const resp = await fetch("/validate?" + query(), { method: "POST", body: form, headers: authHeaders() });
    if (!resp.ok) throw new Error(await problemText(resp));
    const report = await resp.json();
    $("status").textContent = "";
    render(report);
    document.body.dataset.state = "done";
  } catch (e) {
    $("status").textContent = "";
    $("error").textContent = "The files could not be checked. " + e.message;
    $("error").hidden = false;
    document.body.dataset.state = "failed";
  }
}

// ---- rendering --------------------------------------------------------------------------------
function ruleLink(code, label) {
  const a = el("a", { href: `/rules/${encodeURIComponent(code)}?format=html`, target: "_blank",
                      rel: "noopener", class: "rule-link", text: label || code });
  a.addEventListener("click", openWithToken);
  return a;
}

async function openWithToken(ev) {
  if (!token()) return;               // no token: a plain link works
  ev.preventDefault();
  const resp = await fetch(ev.currentTarget.href, { headers: authHeaders() });
  const html = await resp.text();
  const url = URL.createObjectURL(new Blob([html], { type: "text/html" }));
  window.open(url, "_blank", "noopener");
}

function plural(n, word) { return `${n} ${word}${n === 1 ? "" : "s"}`; }

function render(report) {
  const s = report.summary;
  const verdict = $("verdict");
  verdict.className = "verdict " + report.verdict;
  verdict.textContent = "";
  verdict.append(el("span", { class: "verdict-word", text: report.verdict === "valid" ? "Valid" : "Invalid" }),
                 el("span", { class: "verdict-sub", text:
                   report.verdict === "valid"
                     ? (s.errors + s.warnings + s.infos ? "no problems at the chosen level" : "no problems found")
                     : `problems at or above “${$("fail-on").value}” were found` }));
  const counts = $("counts");
  counts.textContent = "";
  for (const [key, n, one, many] of [["error", s.errors, "error", "errors"],
                                      ["warning", s.warnings, "warning", "warnings"],
                                      ["info", s.infos, "info", "infos"],
                                      ["files", s.files, "file", "files"]]) {
    counts.append(el("li", { class: "count count-" + key, "data-sev": key },
                     el("b", { text: String(n) }), " " + (n === 1 ? one : many)));
  }
  const files = $("files");
  files.textContent = "";
  report.files.forEach((f, i) => files.append(renderFile(f, i)));
  $("result").hidden = false;
}

function renderFile(f, index) {
  const entry = current[index] && current[index].name === f.path ? current[index]
              : current.find((c) => c.name === f.path);
  const by = { error: 0, warning: 0, info: 0 };
  for (const d of f.diagnostics) by[d.severity] = (by[d.severity] || 0) + 1;
  const sec = el("section", { class: "file", "data-path": f.path });
  const head = el("h2", {}, el("span", { class: "file-name", text: f.path }),
                  el("span", { class: "kind", text: f.kind }));
  sec.append(head);
  const meta = [];
  if (f.paired_mesh) meta.push(`checked against ${f.paired_mesh}${f.pairing ? " (" + f.pairing + ")" : ""}`);
  meta.push(`${plural(by.error, "error")}, ${plural(by.warning, "warning")}, ${by.info} info`);
  sec.append(el("p", { class: "file-meta", text: meta.join(" · ") }));
  if (!f.diagnostics.length) {
    sec.append(el("p", { class: "clean", text: "No problems found in this file." }));
    return sec;
  }
  // group by rule, most severe first, then by first occurrence
  const groups = new Map();
  for (const d of f.diagnostics) {
    if (!groups.has(d.code)) groups.set(d.code, { code: d.code, rule: d.rule, severity: d.severity, items: [] });
    const g = groups.get(d.code);
    if (SEV_ORDER[d.severity] < SEV_ORDER[g.severity]) g.severity = d.severity;
    g.items.push(d);
  }
  const ordered = [...groups.values()].sort((a, b) => SEV_ORDER[a.severity] - SEV_ORDER[b.severity]);
  for (const g of ordered) {
    const det = el("details", { class: "rule sev-" + g.severity, "data-code": g.code });
    det.open = ordered.length <= 6 || g.severity === "error";
    det.append(el("summary", {},
      el("span", { class: "sev sev-" + g.severity, text: g.severity }), " ",
      ruleLink(g.code), " ", el("span", { class: "rule-name", text: g.rule }), " ",
      el("span", { class: "n", text: "×" + g.items.length })));
    const ol = el("ol", { class: "diags" });
    for (const d of g.items.slice(0, MAX_SHOWN_PER_RULE)) ol.append(renderDiag(d, entry));
    det.append(ol);
    if (g.items.length > MAX_SHOWN_PER_RULE)
      det.append(el("p", { class: "more", text: `… and ${g.items.length - MAX_SHOWN_PER_RULE} more of this rule` }));
    sec.append(det);
  }
  return sec;
}

function renderDiag(d, entry) {
  const li = el("li", { class: "diag sev-" + d.severity });
  li.append(el("span", { class: "loc", text: `line ${d.line}, col ${d.column}` }), " ",
            el("span", { class: "msg", text: d.message }));
  if (d.path) li.append(" ", el("code", { class: "path", text: d.path }));
  const text = sourceLine(entry, d.line);
  if (text !== null && text !== "") {
    const a = Math.min(text.length, Math.max(0, d.column - 1));
    const b = d.end_line === d.line ? Math.min(text.length, Math.max(a + 1, d.end_column - 1)) : text.length;
    const pre = el("pre", { class: "src" },
      el("span", { class: "ln", text: String(d.line).padStart(5) + " │ " }),
      text.slice(0, a), el("mark", { text: text.slice(a, b) || " " }), text.slice(b));
    li.append(pre);
  }
  return li;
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
  const saved = sessionStorage.getItem("md5lint-token");
  if (saved) $("token").value = saved;
  $("token").addEventListener("change", () => sessionStorage.setItem("md5lint-token", token()));
  fetch("/version", { headers: authHeaders() }).then((r) => r.ok ? r.json() : null)
    .then((v) => { if (v) $("version").textContent = `md5lint ${v.version} · ${v.rules} rules`; })
    .catch(() => {});
  document.body.dataset.state = "idle";
}

document.addEventListener("DOMContentLoaded", init);
