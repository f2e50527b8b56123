// md5lint 3D view: draws what POST /preview sends (app/preview.py documents the payload) with
// plain WebGL2. It skins nothing itself: bind poses, animated joints and skinned vertices all come
// from the server, which computes them with the project's skinning in the engine's frame.
// Untrusted text (joint names, file names) only ever goes into textContent.
"use strict";

(function () {
  const DTYPES = { f4: Float32Array, i4: Int32Array, u1: Uint8Array };
  const COLORS = {
    bg: [0.118, 0.137, 0.176, 1],
    mesh: [0.70, 0.74, 0.80, 1],
    wireOver: [0.10, 0.12, 0.16, 0.55],
    wire: [0.62, 0.78, 0.95, 0.9],
    joint: [1.0, 0.78, 0.20, 1],
    bone: [1.0, 0.70, 0.15, 0.9],
    selJoint: [1.0, 0.15, 0.85, 1],
    selBone: [1.0, 0.35, 0.90, 1],
    vert: [0.10, 1.0, 0.45, 1],
    tri: [1.0, 0.45, 0.05, 0.75],
    triEdge: [1.0, 0.85, 0.10, 1],
    sub: [0.30, 0.85, 1.0, 0.45],
    box: [0.35, 0.85, 0.95, 0.85],
    badBox: [1.0, 0.25, 0.20, 1],
    badFace: [1.0, 0.20, 0.15, 0.22],
    outside: [1.0, 0.12, 0.10, 1],
  };
  const SIDE_FIELDS = ["minx", "miny", "minz", "maxx", "maxy", "maxz"];

  // ---- payload ---------------------------------------------------------------------------------
  function parsePayload(buffer) {
    const dv = new DataView(buffer);
    const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
    if (magic !== "MD5P") throw new Error("not a preview payload");
    const version = dv.getUint32(4, true);
    if (version !== 1) throw new Error("preview payload version " + version);
    const n = dv.getUint32(8, true);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 12, n)));
    const resolve = (v) => {
      if (Array.isArray(v)) return v.map(resolve);
      if (v && typeof v === "object") {
        if (typeof v.offset === "number" && typeof v.dtype === "string" && typeof v.count === "number") {
          const a = new DTYPES[v.dtype](buffer, v.offset, v.count);
          a.shape = v.shape;
          return a;
        }
        const o = {};
        for (const [k, x] of Object.entries(v)) o[k] = resolve(x);
        return o;
      }
      return v;
    };
    return resolve(header);
  }

  // ---- small matrix helpers (column-major, like GL) --------------------------------------------
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
  }
  function lookAt(eye, at, up) {
    let zx = eye[0] - at[0], zy = eye[1] - at[1], zz = eye[2] - at[2];
    let l = Math.hypot(zx, zy, zz) || 1; zx /= l; zy /= l; zz /= l;
    let xx = up[1] * zz - up[2] * zy, xy = up[2] * zx - up[0] * zz, xz = up[0] * zy - up[1] * zx;
    l = Math.hypot(xx, xy, xz) || 1; xx /= l; xy /= l; xz /= l;
    const yx = zy * xz - zz * xy, yy = zz * xx - zx * xz, yz = zx * xy - zy * xx;
    return [xx, yx, zx, 0, xy, yy, zy, 0, xz, yz, zz, 0,
      -(xx * eye[0] + xy * eye[1] + xz * eye[2]), -(yx * eye[0] + yy * eye[1] + yz * eye[2]),
      -(zx * eye[0] + zy * eye[1] + zz * eye[2]), 1];
  }
  function mul(a, b) {
    const o = new Array(16);
    for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      o[c * 4 + r] = s;
    }
    return o;
  }

  // ---- GL ---------------------------------------------------------------------------------------
  const MESH_VS = `#version 300 es
in vec3 aPos; uniform mat4 uMVP; uniform mat4 uMV; out vec3 vView;
void main() { vView = (uMV * vec4(aPos, 1.0)).xyz; gl_Position = uMVP * vec4(aPos, 1.0); }`;
  const MESH_FS = `#version 300 es
precision highp float; in vec3 vView; uniform vec4 uColor; out vec4 o;
void main() {
  vec3 n = normalize(cross(dFdx(vView), dFdy(vView)));
  vec3 l = normalize(vec3(0.35, 0.55, 1.0));
  float d = abs(dot(n, l)) * 0.75 + abs(n.z) * 0.15;
  o = vec4(uColor.rgb * (0.28 + d), uColor.a);
}`;
  const PRIM_VS = `#version 300 es
in vec3 aPos; in vec4 aColor; uniform mat4 uMVP; uniform float uSize; out vec4 vColor;
void main() { gl_Position = uMVP * vec4(aPos, 1.0); gl_PointSize = uSize; vColor = aColor; }`;
  const PRIM_FS = `#version 300 es
precision mediump float; in vec4 vColor; uniform float uRound; out vec4 o;
void main() {
  if (uRound > 0.5) {
    vec2 p = gl_PointCoord * 2.0 - 1.0; float r = dot(p, p);
    if (r > 1.0) discard;
    o = r > 0.55 ? vec4(0.05, 0.05, 0.08, 1.0) : vColor;
  } else { o = vColor; }
}`;

  function program(gl, vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.bindAttribLocation(p, 0, "aPos");
    gl.bindAttribLocation(p, 1, "aColor");
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    const u = {};
    for (const name of ["uMVP", "uMV", "uColor", "uSize", "uRound"]) u[name] = gl.getUniformLocation(p, name);
    return { p, u };
  }

  // ---- the viewer -------------------------------------------------------------------------------
  const V = {
    payload: null, views: [], view: null, frameIndex: 0, sel: null, playing: false,
    cam: { az: 0.6, el: 0.28, dist: 10, target: [0, 0, 0], radius: 5 },
    gl: null, ui: null, dirty: false, drawCount: 0, lastError: null,
  };

  function $(id) { return document.getElementById(id); }

  function setup() {
    const canvas = $("view-canvas");
    V.ui = {
      canvas, tip: $("view-tip"), empty: $("view-empty"), select: $("view-model"), info: $("view-info"),
      notes: $("view-notes"), anim: $("view-anim"), frame: $("view-frame"), frameLabel: $("view-frame-label"),
      marks: $("view-marks"), play: $("view-play"),
      shaded: $("view-shaded"), wire: $("view-wire"), skeleton: $("view-skeleton"), bounds: $("view-bounds"),
    };
    const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
    if (!gl) {
      V.lastError = "WebGL2 is not available in this browser: no 3D view.";
      V.ui.empty.textContent = V.lastError;
      return;
    }
    V.gl = gl;
    V.meshProg = program(gl, MESH_VS, MESH_FS);
    V.primProg = program(gl, PRIM_VS, PRIM_FS);
    V.scratchPos = gl.createBuffer();
    V.scratchCol = gl.createBuffer();
    V.scratchIdx = gl.createBuffer();
    V.meshVAO = gl.createVertexArray();
    V.meshPos = gl.createBuffer();
    V.triIdx = gl.createBuffer();
    V.edgeIdx = gl.createBuffer();
    V.primVAO = gl.createVertexArray();
    gl.bindVertexArray(V.primVAO);
    gl.bindBuffer(gl.ARRAY_BUFFER, V.scratchPos);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, V.scratchCol);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 4, gl.FLOAT, false, 0, 0);
    gl.bindVertexArray(V.meshVAO);
    gl.bindBuffer(gl.ARRAY_BUFFER, V.meshPos);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    gl.disableVertexAttribArray(1);
    gl.bindVertexArray(null);

    V.ui.select.addEventListener("change", () => show(V.ui.select.value));
    for (const box of [V.ui.shaded, V.ui.wire, V.ui.skeleton, V.ui.bounds]) box.addEventListener("change", redraw);
    V.ui.frame.addEventListener("input", () => { stop(); setFrameIndex(+V.ui.frame.value); });
    V.ui.play.addEventListener("click", () => (V.playing ? stop() : play()));
    $("view-reset").addEventListener("click", () => { fit(); redraw(); });
    let drag = null;
    canvas.addEventListener("pointerdown", (e) => {
      drag = { x: e.clientX, y: e.clientY, az: V.cam.az, el: V.cam.el };
      canvas.setPointerCapture(e.pointerId);
      V.ui.tip.hidden = true;
    });
    canvas.addEventListener("pointermove", (e) => {
      if (drag) {
        V.cam.az = drag.az - (e.clientX - drag.x) * 0.01;
        V.cam.el = Math.max(-1.5, Math.min(1.5, drag.el + (e.clientY - drag.y) * 0.01));
        redraw();
      } else hover(e);
    });
    canvas.addEventListener("pointerup", () => { drag = null; });
    canvas.addEventListener("pointerleave", () => { V.ui.tip.hidden = true; });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      V.cam.dist *= Math.exp(Math.sign(e.deltaY) * 0.12);
      redraw();
    }, { passive: false });
    canvas.addEventListener("dblclick", () => { fit(); redraw(); });
  }

  function clear(msg) {
    stop();
    V.payload = null; V.views = []; V.view = null; V.sel = null;
    if (!V.ui) return;
    V.ui.select.textContent = "";
    V.ui.notes.textContent = "";
    V.ui.info.textContent = "";
    V.ui.anim.hidden = true;
    V.ui.empty.hidden = false;
    V.ui.empty.textContent = msg || "No preview yet.";
    if (V.gl) { const gl = V.gl; gl.clearColor(...COLORS.bg); gl.clear(gl.COLOR_BUFFER_BIT); }
  }

  // ---- views: one per previewable file -------------------------------------------------------
  function load(buffer) {
    const payload = parsePayload(buffer);
    clear();
    V.payload = payload;
    const files = payload.files;
    for (let i = 0; i < files.length; i++) {
      const f = files[i];
      if (f.preview === "mesh" && (f.geometry || f.joints)) {
        V.views.push({ id: "v" + i, path: f.path, kind: "mesh", mesh: f, anim: null,
                       label: f.path + " (bind pose)" });
      } else if (f.preview === "anim" && f.poses) {
        const mesh = f.mesh_file != null ? files[f.mesh_file] : null;
        const withMesh = mesh && f.poses.vertices;
        V.views.push({ id: "v" + i, path: f.path, kind: "anim", mesh, anim: f, skinned: !!withMesh,
                       label: f.path + (withMesh ? " on " + mesh.path : " (skeleton only)") });
      }
    }
    for (const v of V.views) V.ui.select.append(new Option(v.label, v.id));
    if (!V.views.length) {
      V.ui.empty.textContent = "Nothing to draw: no mesh or anim could be previewed.";
      showNotes(null);
    }
    return payload;
  }

  function viewFor(path) { return V.views.find((v) => v.path === path) || null; }

  function show(idOrPath, keepCamera) {
    const v = V.views.find((x) => x.id === idOrPath) || viewFor(idOrPath);
    if (!v || !V.gl) return false;
    stop();
    const changed = V.view !== v;
    V.view = v;
    V.ui.select.value = v.id;
    V.ui.empty.hidden = true;
    V.sel = null;
    V.ui.info.textContent = "";
    prepare(v);
    if (changed || !keepCamera) fit();
    showNotes(v);
    const anim = v.anim && v.anim.poses;
    V.ui.anim.hidden = !anim;
    V.ui.bounds.parentElement.hidden = !(v.anim && v.anim.bounds);
    if (anim) {
      const k = anim.frames.length;
      V.ui.frame.max = String(Math.max(0, k - 1));
      marks(v);
      setFrameIndex(0);
    } else {
      V.frameIndex = 0;
      redraw();
    }
    return true;
  }

  function showNotes(v) {
    V.ui.notes.textContent = "";
    const notes = [];
    if (V.payload) for (const n of V.payload.notes || []) notes.push(n);
    if (v) {
      for (const n of v.mesh && v.kind === "mesh" ? v.mesh.notes : []) notes.push(n);
      if (v.anim) for (const n of v.anim.notes) notes.push(n);
      if (v.anim && v.mesh && !v.anim.poses.vertices) notes.push("the mesh is not skinned in this view");
    }
    for (const n of notes) {
      const li = document.createElement("li");
      li.textContent = n;
      V.ui.notes.append(li);
    }
  }

  function marks(v) {
    V.ui.marks.textContent = "";
    const p = v.anim.poses, k = p.frames.length;
    if (k < 2) return;
    const index = new Map();
    p.frames.forEach((f, i) => index.set(f, i));
    for (const o of p.offending) {
      const i = index.get(o.frame);
      if (i === undefined) continue;
      const m = document.createElement("span");
      m.className = "mark";
      m.style.left = (100 * i / (k - 1)) + "%";
      m.title = `frame ${o.frame}: ${o.excess == null ? "?" : o.excess.toPrecision(3)} units beyond ${o.side}`;
      V.ui.marks.append(m);
    }
  }

  // geometry of a view: the mesh's triangles (valid ones, global vertex indices) and edges
  function prepare(v) {
    const gl = V.gl, g = v.mesh && v.mesh.geometry;
    v.geo = null;
    if (!g) return;
    if (!g._tris) {
      const pos = g.positions, ntri = g.tri_count, tris = g.tris, nv = g.vertex_count;
      const out = new Uint32Array(ntri * 3);
      const ranges = [];
      let n = 0;
      const finite = (i) => Number.isFinite(pos[3 * i]) && Number.isFinite(pos[3 * i + 1]) && Number.isFinite(pos[3 * i + 2]);
      for (const s of g.submeshes) {
        const start = n;
        for (let t = s.first_tri; t < s.first_tri + s.tri_count; t++) {
          const a = tris[3 * t], b = tris[3 * t + 1], c = tris[3 * t + 2];
          if (a < 0 || b < 0 || c < 0 || a >= s.vertex_count || b >= s.vertex_count || c >= s.vertex_count) continue;
          const A = s.first_vertex + a, B = s.first_vertex + b, C = s.first_vertex + c;
          if (A >= nv || B >= nv || C >= nv || !finite(A) || !finite(B) || !finite(C)) continue;
          out[n++] = A; out[n++] = B; out[n++] = C;
        }
        ranges.push({ start, count: n - start });
      }
      g._tris = out.subarray(0, n);
      g._ranges = ranges;
      const edges = new Uint32Array(n * 2);
      for (let i = 0; i < n; i += 3) {
        edges.set([out[i], out[i + 1], out[i + 1], out[i + 2], out[i + 2], out[i]], i * 2);
      }
      g._edges = edges;
    }
    gl.bindVertexArray(V.meshVAO);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, V.triIdx);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, g._tris, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, V.edgeIdx);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, g._edges, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, null);
    v.geo = g;
    v.uploaded = -1;
  }

  // ---- the current pose ----------------------------------------------------------------------
  function jointCount(v) {
    if (v.anim) return v.anim.joints ? v.anim.joints.count : 0;
    return v.mesh.joints ? v.mesh.joints.count : 0;
  }
  function jointNames(v) {
    if (v.anim && v.anim.joints) return v.anim.joints.names;
    return v.mesh && v.mesh.joints ? v.mesh.joints.names : [];
  }
  function jointParents(v) {
    if (v.anim && v.anim.poses && v.anim.poses.skeleton === "mesh" && v.mesh && v.mesh.joints) return v.mesh.joints.parents;
    if (v.anim && v.anim.joints) return v.anim.joints.parents;
    return v.mesh && v.mesh.joints ? v.mesh.joints.parents : new Int32Array(0);
  }
  function jointPositions(v) {
    if (v.anim) {
      const p = v.anim.poses, nj = p.joints.shape[1];
      return p.joints.subarray(V.frameIndex * nj * 3, (V.frameIndex + 1) * nj * 3);
    }
    return v.mesh.joints ? v.mesh.joints.positions : new Float32Array(0);
  }
  function vertexPositions(v) {
    if (!v.geo) return null;
    if (v.anim) {
      const p = v.anim.poses;
      if (!p.vertices) return null;
      const nv = p.vertices.shape[1];
      return p.vertices.subarray(V.frameIndex * nv * 3, (V.frameIndex + 1) * nv * 3);
    }
    return v.geo.positions;
  }
  function frameNumber(v) { return v && v.anim ? v.anim.poses.frames[V.frameIndex] : null; }
  function frameBounds(v) {
    if (!v || !v.anim || !v.anim.bounds) return null;
    const f = frameNumber(v), b = v.anim.bounds;
    if (f == null || 6 * f + 6 > b.length) return null;
    return Array.from(b.subarray(6 * f, 6 * f + 6));
  }

  function setFrameIndex(k) {
    const v = V.view;
    if (!v || !v.anim) return;
    const n = v.anim.poses.frames.length;
    V.frameIndex = Math.max(0, Math.min(n - 1, k | 0));
    V.ui.frame.value = String(V.frameIndex);
    const f = frameNumber(v);
    const rate = v.anim.frame_rate;
    V.ui.frameLabel.textContent = `frame ${f} of 0–${Math.max(0, v.anim.frame_count - 1)}` +
      (rate > 0 ? ` · ${(f / rate).toFixed(2)} s` : "") +
      (v.anim.poses.subsampled ? ` · ${n} frames in the preview` : "");
    redraw();
  }

  function play() {
    const v = V.view;
    if (!v || !v.anim) return;
    V.playing = true;
    V.ui.play.textContent = "❚❚";
    V.ui.play.setAttribute("aria-label", "Pause");
    const rate = v.anim.frame_rate > 0 ? v.anim.frame_rate : 24;
    const frames = v.anim.poses.frames;
    const nf = Math.max(1, v.anim.frame_count - 1);
    const t0 = performance.now() - (frames[V.frameIndex] / rate) * 1000;
    const tick = (now) => {
      if (!V.playing || V.view !== v) return;
      const f = Math.floor(((now - t0) / 1000) * rate) % nf;
      let k = 0;
      while (k + 1 < frames.length && frames[k + 1] <= f) k++;
      if (k !== V.frameIndex) setFrameIndex(k);
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }
  function stop() {
    V.playing = false;
    if (V.ui) { V.ui.play.textContent = "▶"; V.ui.play.setAttribute("aria-label", "Play"); }
  }

  // ---- camera -------------------------------------------------------------------------------
  function extend(box, x, y, z) {
    if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) return;
    box[0] = Math.min(box[0], x); box[1] = Math.min(box[1], y); box[2] = Math.min(box[2], z);
    box[3] = Math.max(box[3], x); box[4] = Math.max(box[4], y); box[5] = Math.max(box[5], z);
  }
  function fitBox(box) {
    if (!(box[0] <= box[3])) box.splice(0, 6, -1, -1, -1, 1, 1, 1);
    V.cam.target = [(box[0] + box[3]) / 2, (box[1] + box[4]) / 2, (box[2] + box[5]) / 2];
    V.cam.radius = Math.max(1e-3, Math.hypot(box[3] - box[0], box[4] - box[1], box[5] - box[2]) / 2);
    V.cam.dist = V.cam.radius / Math.sin(Math.PI / 8) * 1.05;
  }
  // the camera on this frame's bounds box and skinned mesh (an MD604 selection)
  function fitFrame(v, b) {
    const box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
    extend(box, b[0], b[1], b[2]);
    extend(box, b[3], b[4], b[5]);
    const verts = vertexPositions(v);
    if (verts) for (let i = 0; i + 2 < verts.length; i += 3) extend(box, verts[i], verts[i + 1], verts[i + 2]);
    fitBox(box);
  }
  function fit() {
    const v = V.view;
    if (!v) return;
    const box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
    if (v.anim) {
      const p = v.anim.poses;
      const step = Math.max(1, Math.floor(p.joints.length / 3 / 20000));
      for (let i = 0; i + 2 < p.joints.length; i += 3 * step) extend(box, p.joints[i], p.joints[i + 1], p.joints[i + 2]);
      if (p.vertices) {
        const s = Math.max(1, Math.floor(p.vertices.length / 3 / 200000));
        for (let i = 0; i + 2 < p.vertices.length; i += 3 * s) extend(box, p.vertices[i], p.vertices[i + 1], p.vertices[i + 2]);
      }
    } else {
      if (v.geo && v.geo.box) { extend(box, ...v.geo.box.slice(0, 3)); extend(box, ...v.geo.box.slice(3)); }
      const j = jointPositions(v);
      for (let i = 0; i + 2 < j.length; i += 3) extend(box, j[i], j[i + 1], j[i + 2]);
    }
    fitBox(box);
    V.cam.az = 0.6;
    V.cam.el = 0.28;
  }
  function matrices() {
    const c = V.cam, canvas = V.ui.canvas;
    const eye = [c.target[0] + c.dist * Math.cos(c.el) * Math.cos(c.az),
                 c.target[1] + c.dist * Math.cos(c.el) * Math.sin(c.az),
                 c.target[2] + c.dist * Math.sin(c.el)];
    const mv = lookAt(eye, c.target, [0, 0, 1]);
    const near = Math.max(c.dist - c.radius * 4, c.dist / 1000), far = c.dist + c.radius * 4;
    const proj = perspective(Math.PI / 4, canvas.width / canvas.height, near, far);
    return { mv, mvp: mul(proj, mv) };
  }
  function projectPoint(x, y, z, mvp) {
    mvp = mvp || matrices().mvp;
    const cx = mvp[0] * x + mvp[4] * y + mvp[8] * z + mvp[12];
    const cy = mvp[1] * x + mvp[5] * y + mvp[9] * z + mvp[13];
    const cw = mvp[3] * x + mvp[7] * y + mvp[11] * z + mvp[15];
    const canvas = V.ui.canvas;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    return { x: (cx / cw + 1) / 2 * w, y: (1 - cy / cw) / 2 * h, visible: cw > 0 };
  }

  // ---- drawing --------------------------------------------------------------------------------
  function redraw() {
    if (V.dirty || !V.gl) return;
    V.dirty = true;
    requestAnimationFrame(() => { V.dirty = false; draw(); });
  }

  function prims(mode, pos, color, size, round, indices) {
    const gl = V.gl, n = pos.length / 3;
    if (!n) return;
    gl.useProgram(V.primProg.p);
    gl.bindVertexArray(V.primVAO);
    gl.bindBuffer(gl.ARRAY_BUFFER, V.scratchPos);
    gl.bufferData(gl.ARRAY_BUFFER, pos, gl.STREAM_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, V.scratchCol);
    let cols = color;
    if (Array.isArray(color)) { cols = new Float32Array(n * 4); for (let i = 0; i < n; i++) cols.set(color, i * 4); }
    gl.bufferData(gl.ARRAY_BUFFER, cols, gl.STREAM_DRAW);
    gl.uniformMatrix4fv(V.primProg.u.uMVP, false, V.mvp);
    gl.uniform1f(V.primProg.u.uSize, size || 1);
    gl.uniform1f(V.primProg.u.uRound, round ? 1 : 0);
    if (indices) {
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, V.scratchIdx);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STREAM_DRAW);
      gl.drawElements(mode, indices.length, gl.UNSIGNED_INT, 0);
    } else {
      gl.drawArrays(mode, 0, n);
    }
    gl.bindVertexArray(null);
  }

  function gather(positions, indices) {
    const out = new Float32Array(indices.length * 3);
    let n = 0;
    for (const i of indices) {
      const x = positions[3 * i], y = positions[3 * i + 1], z = positions[3 * i + 2];
      if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) continue;
      out[n++] = x; out[n++] = y; out[n++] = z;
    }
    return out.subarray(0, n);
  }

  function boxLines(b) {
    const [x0, y0, z0, x1, y1, z1] = b;
    const c = [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0], [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]];
    const e = [0, 1, 1, 2, 2, 3, 3, 0, 4, 5, 5, 6, 6, 7, 7, 4, 0, 4, 1, 5, 2, 6, 3, 7];
    return new Float32Array(e.flatMap((i) => c[i]));
  }
  function boxFace(b, side) {
    const [x0, y0, z0, x1, y1, z1] = b;
    const k = SIDE_FIELDS.indexOf(side);
    if (k < 0) return null;
    const axis = k % 3, at = b[k];
    const lo = [x0, y0, z0], hi = [x1, y1, z1];
    const u = (axis + 1) % 3, w = (axis + 2) % 3;
    const pt = (a, c) => { const p = [0, 0, 0]; p[axis] = at; p[u] = a; p[w] = c; return p; };
    const q = [pt(lo[u], lo[w]), pt(hi[u], lo[w]), pt(hi[u], hi[w]), pt(lo[u], lo[w]), pt(hi[u], hi[w]), pt(lo[u], hi[w])];
    return new Float32Array(q.flat());
  }

  function draw() {
    const gl = V.gl, v = V.view, canvas = V.ui.canvas;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(...COLORS.bg);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!v) return;
    const { mv, mvp } = matrices();
    V.mvp = mvp;
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    const verts = vertexPositions(v);
    const sel = V.sel || {};
    // the mesh
    if (v.geo && verts) {
      if (v.uploaded !== (v.anim ? V.frameIndex : -2)) {
        gl.bindBuffer(gl.ARRAY_BUFFER, V.meshPos);
        gl.bufferData(gl.ARRAY_BUFFER, verts, gl.DYNAMIC_DRAW);
        v.uploaded = v.anim ? V.frameIndex : -2;
      }
      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(gl.LEQUAL);
      const shaded = V.ui.shaded.checked, wire = V.ui.wire.checked;
      gl.bindVertexArray(V.meshVAO);
      if (shaded) {
        gl.useProgram(V.meshProg.p);
        gl.uniformMatrix4fv(V.meshProg.u.uMVP, false, mvp);
        gl.uniformMatrix4fv(V.meshProg.u.uMV, false, mv);
        gl.enable(gl.POLYGON_OFFSET_FILL);
        gl.polygonOffset(1, 1);
        gl.uniform4fv(V.meshProg.u.uColor, COLORS.mesh);
        gl.drawElements(gl.TRIANGLES, v.geo._tris.length, gl.UNSIGNED_INT, 0);
        if (sel.submesh != null && v.geo._ranges[sel.submesh]) {
          const r = v.geo._ranges[sel.submesh];
          gl.uniform4fv(V.meshProg.u.uColor, [0.35, 0.80, 1.0, 1]);
          gl.drawElements(gl.TRIANGLES, r.count, gl.UNSIGNED_INT, r.start * 4);
        }
        gl.disable(gl.POLYGON_OFFSET_FILL);
      }
      if (wire) {
        gl.useProgram(V.primProg.p);
        gl.uniformMatrix4fv(V.primProg.u.uMVP, false, mvp);
        gl.uniform1f(V.primProg.u.uRound, 0);
        gl.vertexAttrib4fv(1, shaded ? COLORS.wireOver : COLORS.wire);
        gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, V.edgeIdx);
        gl.drawElements(gl.LINES, v.geo._edges.length, gl.UNSIGNED_INT, 0);
        gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, V.triIdx);
      }
      gl.bindVertexArray(null);
    }
    gl.disable(gl.DEPTH_TEST);
    // the frame's bounds box
    const b = frameBounds(v);
    const badFrame = sel.boundsFrame != null && sel.boundsFrame === frameNumber(v);
    if (b && b.every(Number.isFinite) && (V.ui.bounds.checked || badFrame)) {
      if (badFrame && sel.side) {
        const face = boxFace(b, sel.side);
        if (face) prims(gl.TRIANGLES, face, COLORS.badFace, 1);
      }
      prims(gl.LINES, boxLines(b), badFrame ? COLORS.badBox : COLORS.box, 1);
    }
    // highlights on the mesh
    if (verts && sel.tri) {
      const t = sel.tri;
      const tp = gather(verts, t.corners);
      if (tp.length === 9) {
        prims(gl.TRIANGLES, tp, COLORS.tri, 1);
        prims(gl.LINE_LOOP, tp, COLORS.triEdge, 1);
      } else if (tp.length === 6) {
        prims(gl.LINES, tp, COLORS.triEdge, 1);       // a corner is out of range: the edge that is left
      }
      prims(gl.POINTS, tp, COLORS.triEdge, 11, true);
    }
    if (verts && badFrame && sel.outside && sel.outside.length) prims(gl.POINTS, gather(verts, sel.outside), COLORS.outside, 7, true);
    if (verts && sel.verts && sel.verts.length) prims(gl.POINTS, gather(verts, sel.verts), COLORS.vert, 11, true);
    // the skeleton
    const nj = jointCount(v);
    const jp = jointPositions(v);
    if (nj && jp.length >= nj * 3 && (V.ui.skeleton.checked || sel.joints)) {
      const parents = jointParents(v);
      const selected = sel.joints || new Set();
      const lines = [], cols = [];
      for (let j = 0; j < nj; j++) {
        const p = parents[j];
        if (p < 0 || p >= nj) continue;
        const on = selected.has(j);
        lines.push(jp[3 * p], jp[3 * p + 1], jp[3 * p + 2], jp[3 * j], jp[3 * j + 1], jp[3 * j + 2]);
        const c = on ? COLORS.selBone : COLORS.bone;
        cols.push(...c, ...c);
      }
      if (V.ui.skeleton.checked) {
        prims(gl.LINES, new Float32Array(lines), new Float32Array(cols), 1);
        prims(gl.POINTS, jp.subarray(0, nj * 3), COLORS.joint, 6, true);
      }
      if (selected.size) {
        prims(gl.POINTS, gather(jp, [...selected].filter((j) => j < nj)), COLORS.selJoint, 15, true);
      }
    }
    V.drawCount++;
  }

  // ---- hover: joint names -----------------------------------------------------------------------
  function hover(e) {
    const v = V.view;
    if (!v) return;
    const nj = jointCount(v), jp = jointPositions(v), names = jointNames(v);
    const r = V.ui.canvas.getBoundingClientRect();
    const x = e.clientX - r.left, y = e.clientY - r.top;
    const { mvp } = matrices();
    let best = -1, bd = 144;
    for (let j = 0; j < nj; j++) {
      const p = projectPoint(jp[3 * j], jp[3 * j + 1], jp[3 * j + 2], mvp);
      const d = (p.x - x) ** 2 + (p.y - y) ** 2;
      if (p.visible && d < bd) { bd = d; best = j; }
    }
    const tip = V.ui.tip;
    if (best < 0) { tip.hidden = true; return; }
    tip.textContent = `joint ${best} “${names[best] ?? ""}”`;
    tip.style.left = Math.min(x + 12, r.width - 120) + "px";
    tip.style.top = (y + 14) + "px";
    tip.hidden = false;
  }

  // ---- what a finding is about ------------------------------------------------------------------
  // "meshes[0].weights[7].joint" -> [["meshes", 0], ["weights", 7], ["joint", null]]
  function parsePath(path) {
    const out = [];
    const re = /([A-Za-z_][A-Za-z0-9_]*)(?:\[(-?\d+)\])?\.?/gy;
    let m;
    while (path && (m = re.exec(path)) && m[0]) out.push([m[1], m[2] !== undefined ? parseInt(m[2], 10) : null]);
    return out;
  }

  function targetOf(path) {
    const p = parsePath(path || "");
    const t = {};
    const [a, b, c] = p;
    if (!a) return t;
    if ((a[0] === "joints" || a[0] === "hierarchy" || a[0] === "baseframe") && a[1] != null) t.joint = a[1];
    else if (a[0] === "meshes" && a[1] != null) {
      t.submesh = a[1];
      if (b && b[0] === "verts" && b[1] != null) t.vert = b[1];
      else if (b && b[0] === "tris" && b[1] != null) { t.tri = b[1]; t.corner = c && /^v[012]$/.test(c[0]) ? +c[0][1] : null; }
      else if (b && b[0] === "weights" && b[1] != null) t.weight = b[1];
    } else if (a[0] === "bounds" && a[1] != null) { t.frame = a[1]; t.bounds = true; t.side = b && SIDE_FIELDS.includes(b[0]) ? b[0] : null; }
    else if (a[0] === "frames" && a[1] != null) { t.frame = a[1]; t.component = b && b[0] === "values" ? b[1] : null; }
    return t;
  }

  function name(v, j) { const n = jointNames(v)[j]; return n === undefined ? "" : ` “${n}”`; }

  // focus(filePath, diagnostic): show the file's view and what the finding is about
  function focus(path, d) {
    const v = viewFor(path);
    if (!v) { if (V.ui) V.ui.info.textContent = "This file has no 3D preview."; return false; }
    if (V.view !== v) show(v.id); else stop();
    const t = targetOf(d && d.path);
    const sel = {};
    const said = [];
    const g = v.geo;
    const sub = g && t.submesh != null ? g.submeshes[t.submesh] : null;
    if (t.joint != null) {
      sel.joints = new Set([t.joint]);
      said.push(t.joint < jointCount(v) ? `joint ${t.joint}${name(v, t.joint)}` : `joint ${t.joint} (not in the skeleton)`);
    }
    if (t.submesh != null && !sub) said.push(`mesh ${t.submesh} (not in the preview)`);
    if (sub && t.vert == null && t.tri == null && t.weight == null) { sel.submesh = t.submesh; said.push(`mesh ${t.submesh}`); }
    if (sub && t.vert != null) {
      if (t.vert < sub.vertex_count) {
        const gv = sub.first_vertex + t.vert;
        sel.verts = [gv];
        const ws = g.vert_weight_start[gv], wc = g.vert_weight_count[gv];
        const js = [];
        for (let w = ws; w < ws + wc && js.length < 8; w++) {
          if (w >= 0 && w < sub.weight_count) js.push(g.weight_joint[sub.first_weight + w]);
        }
        const usable = js.filter((j) => j >= 0 && j < jointCount(v));
        if (usable.length) sel.joints = new Set(usable);
        said.push(`mesh ${t.submesh} vertex ${t.vert}: ${wc} weight${wc === 1 ? "" : "s"}` +
                  (js.length ? ` on joint${js.length === 1 ? "" : "s"} ${js.join(", ")}` : "") +
                  (g.flags[gv] === 0 ? " (no usable weight: not drawn)" : g.flags[gv] === 2 ? " (drawn from its usable weights)" : ""));
      } else said.push(`mesh ${t.submesh} vertex ${t.vert} (beyond its ${sub.vertex_count} vertices)`);
    }
    if (sub && t.tri != null) {
      if (t.tri < sub.tri_count) {
        const row = sub.first_tri + t.tri;
        const local = [g.tris[3 * row], g.tris[3 * row + 1], g.tris[3 * row + 2]];
        const ok = local.map((x) => x >= 0 && x < sub.vertex_count);
        sel.tri = { corners: local.filter((x, i) => ok[i]).map((x) => sub.first_vertex + x) };
        if (t.corner != null && ok[t.corner]) sel.verts = [sub.first_vertex + local[t.corner]];
        said.push(`mesh ${t.submesh} triangle ${t.tri}: vertices ${local.join(", ")}` +
                  (ok.every(Boolean) ? "" : " (some out of range)"));
      } else said.push(`mesh ${t.submesh} triangle ${t.tri} (beyond its ${sub.tri_count} triangles)`);
    }
    if (sub && t.weight != null) {
      const users = [];
      for (let i = 0; i < sub.vertex_count; i++) {
        const gv = sub.first_vertex + i, s = g.vert_weight_start[gv], c = g.vert_weight_count[gv];
        if (t.weight >= s && t.weight < s + c) users.push(gv);
      }
      sel.verts = users;
      const j = t.weight < sub.weight_count ? g.weight_joint[sub.first_weight + t.weight] : null;
      if (j != null && j >= 0 && j < jointCount(v)) sel.joints = new Set([j]);
      said.push(`mesh ${t.submesh} weight ${t.weight}` + (j != null ? ` on joint ${j}${name(v, j)}` +
                (j < 0 || j >= jointCount(v) ? " (no such joint)" : "") : "") +
                (users.length ? `, used by vertex ${users.map((x) => x - sub.first_vertex).slice(0, 6).join(", ")}` +
                 (users.length > 6 ? "…" : "") : ", used by no vertex") +
                (users.some((x) => g.flags[x] === 2) ? " (drawn from its usable weights only)" : "") +
                (users.some((x) => g.flags[x] === 0) ? " (no usable weight: not drawn)" : ""));
    }
    if (t.frame != null && v.anim) {
      const frames = v.anim.poses.frames;
      let k = 0;
      while (k + 1 < frames.length && frames[k + 1] <= t.frame) k++;
      if (frames[k] !== t.frame) said.push(`frame ${t.frame} is not in the preview; showing frame ${frames[k]}`);
      else said.push(`frame ${t.frame}`);
      if (t.component != null && v.anim.joints) {
        const fl = v.anim.joints.flags, st = v.anim.joints.starts;
        for (let j = 0; j < fl.length; j++) {
          let bits = 0;
          for (let x = fl[j] & 63; x; x >>= 1) bits += x & 1;
          if (bits && t.component >= st[j] && t.component < st[j] + bits) {
            sel.joints = new Set([j]);
            said.push(`component ${t.component} animates joint ${j}${name(v, j)}`);
            break;
          }
        }
      }
      V.sel = sel;
      setFrameIndex(k);
      if (t.bounds && frames[k] === t.frame) {
        sel.boundsFrame = t.frame;
        sel.side = t.side;
        const verts = vertexPositions(v), b = frameBounds(v);
        if (verts && b) {
          const tol = V.payload.tolerance ?? 1;
          const flags = v.geo ? v.geo.flags : null;
          const out = [];
          let worst = 0;
          for (let i = 0; i < verts.length / 3; i++) {
            if (flags && flags[i] !== 1) continue;
            const x = verts[3 * i], y = verts[3 * i + 1], z = verts[3 * i + 2];
            const e = Math.max(b[0] - x, b[1] - y, b[2] - z, x - b[3], y - b[4], z - b[5]);
            if (e > tol) out.push(i);
            if (e > worst) worst = e;
          }
          sel.outside = out;
          fitFrame(v, b);
          said.push(`${out.length} vert${out.length === 1 ? "ex lies" : "ices lie"} more than ${tol} unit${tol === 1 ? "" : "s"} ` +
                    `outside the frame's bounds (up to ${worst.toPrecision(3)})` + (t.side ? `; the finding names ${t.side}` : ""));
        } else said.push("no skinned mesh in this view");
      }
    } else if (t.frame != null) {
      said.push(`frame ${t.frame} (this view has no animation)`);
    }
    if (V.sel !== sel) V.sel = sel;
    if (!said.length) said.push(d && d.path ? `nothing to point at for ${d.path}` : "nothing to point at");
    V.ui.info.textContent = said.join(" · ");
    redraw();
    return true;
  }

  function statsFor(path) {
    if (!V.payload) return null;
    const f = V.payload.files.find((x) => x.path === path);
    if (!f) return null;
    if (f.preview === "mesh") {
      const g = f.geometry;
      return { joints: f.joints ? f.joints.count : null, meshes: g ? g.submeshes.length : null,
               verts: g ? g.vertex_count : null, tris: g ? g.tri_count : null, weights: g ? g.weight_count : null };
    }
    if (f.preview === "anim") {
      const rate = f.frame_rate;
      return { joints: f.joints ? f.joints.count : null, frames: f.frame_count, frame_rate: rate,
               duration: f.frame_count > 0 && rate > 0 ? (f.frame_count - 1) / rate : null };
    }
    return null;
  }

  window.md5view = {
    setup, load, clear, show, focus, statsFor, targetOf, parsePath,
    views: () => V.views.map((v) => ({ id: v.id, path: v.path, kind: v.kind, label: v.label, skinned: !!v.skinned })),
    setFrame(k) { stop(); setFrameIndex(k); },
    // canvas CSS-pixel coordinates of joint j (vertex i) in the pose on screen, for tests
    project(j) {
      const v = V.view;
      if (!v || j < 0 || j >= jointCount(v)) return null;
      const p = jointPositions(v);
      return projectPoint(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
    },
    projectVertex(i) {
      const v = V.view, p = v && vertexPositions(v);
      if (!p || i < 0 || 3 * i + 2 >= p.length) return null;
      return projectPoint(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    },
    state() {
      const v = V.view, s = V.sel || {};
      return { view: v ? v.path : null, kind: v ? v.kind : null, frameIndex: V.frameIndex,
               frame: frameNumber(v), bounds: frameBounds(v), boundsFrame: s.boundsFrame ?? null,
               outside: s.outside ? s.outside.length : 0, joints: s.joints ? [...s.joints] : [],
               verts: s.verts || [], draws: V.drawCount, error: V.lastError, playing: V.playing };
    },
    whenDrawn() {
      return new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => resolve(V.drawCount))));
    },
  };
})();
