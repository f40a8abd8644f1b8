// The wrinkles browser viewer: the desktop renderer's maths in WebGL2.
// Per frame on the CPU: the expression sliders mixed into the skeleton's local transforms, forward
// kinematics, the joint matrices, and Eq. 4 (each bone's progress toward each reference pose).
// On the GPU, face.glsl's GLSL ES variant (assembled in Python from the same file): linear blend
// skinning and Eq. 5 per vertex (the curve table is Eq. 6), Eq. 7-8 per fragment.
// Matrices are row-major Float64Array(16) here and transposed on upload (GL wants column-major).
"use strict";

const SCENE = JSON.parse(document.getElementById("wrinkles-scene").textContent);
const LOCATIONS = { in_position: 0, in_normal: 1, in_tangent: 2, in_uv: 3, in_joints: 4, in_weights: 5 };
const SIZES = { in_position: 3, in_normal: 3, in_tangent: 4, in_uv: 2, in_joints: 4, in_weights: 4 };
const UNITS = { u_curve: 2, u_base_color: 3, u_normal_map: 4, u_wrinkles: 5 };
const BACKGROUND = [0.02, 0.022, 0.027]; // linear, as the desktop renderer clears
const api = { ready: false, frames: 0, fps: 0, error: null, messages: [], timings: { scene: performance.now() } };
window.wrinkles = api;

function bytes(b64) {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}
const f32 = (b64) => new Float32Array(bytes(b64).buffer);
const i32 = (b64) => new Int32Array(bytes(b64).buffer);
const u32 = (b64) => new Uint32Array(bytes(b64).buffer);

function message(text) {
  const el = document.getElementById("message");
  el.textContent = text;
  el.hidden = false;
  api.messages.push(text);
}

// -- 4x4 row-major matrices -----------------------------------------------------------------------
function mul(a, b) {
  const o = new Float64Array(16);
  for (let r = 0; r < 4; r++)
    for (let c = 0; c < 4; c++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[r * 4 + k] * b[k * 4 + c];
      o[r * 4 + c] = s;
    }
  return o;
}
function invert(m) {
  // Gauss-Jordan with partial pivoting
  const a = Array.from(m), inv = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  for (let c = 0; c < 4; c++) {
    let p = c;
    for (let r = c + 1; r < 4; r++) if (Math.abs(a[r * 4 + c]) > Math.abs(a[p * 4 + c])) p = r;
    for (let k = 0; k < 4; k++) {
      [a[c * 4 + k], a[p * 4 + k]] = [a[p * 4 + k], a[c * 4 + k]];
      [inv[c * 4 + k], inv[p * 4 + k]] = [inv[p * 4 + k], inv[c * 4 + k]];
    }
    const d = a[c * 4 + c] || 1e-300;
    for (let k = 0; k < 4; k++) { a[c * 4 + k] /= d; inv[c * 4 + k] /= d; }
    for (let r = 0; r < 4; r++) {
      if (r === c) continue;
      const f = a[r * 4 + c];
      for (let k = 0; k < 4; k++) { a[r * 4 + k] -= f * a[c * 4 + k]; inv[r * 4 + k] -= f * inv[c * 4 + k]; }
    }
  }
  return Float64Array.from(inv);
}
function trs(t, q, s) {
  // glTF's T * R * S, q = (x, y, z, w) unit
  const [x, y, z, w] = q;
  const r = [
    1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
    2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
    2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
  ];
  return Float64Array.from([
    r[0] * s[0], r[1] * s[1], r[2] * s[2], t[0],
    r[3] * s[0], r[4] * s[1], r[5] * s[2], t[1],
    r[6] * s[0], r[7] * s[1], r[8] * s[2], t[2],
    0, 0, 0, 1,
  ]);
}
const transposed32 = (m, out, at) => { for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) out[at + c * 4 + r] = m[r * 4 + c]; };
const sub3 = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot3 = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross3 = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit3 = (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };

// -- the camera: render/camera.py's frame_points and look_at, turned by yaw and pitch -------------
function camera(aspect, yawDeg, pitchDeg, zoom) {
  const lo = SCENE.frame.lo, hi = SCENE.frame.hi, fovy = 25, margin = 1.15 / zoom;
  const centre = [0, 1, 2].map((i) => (lo[i] + hi[i]) / 2), half = [0, 1, 2].map((i) => (hi[i] - lo[i]) / 2);
  const yaw = (yawDeg * Math.PI) / 180, pitch = (pitchDeg * Math.PI) / 180;
  const width = Math.abs(Math.cos(yaw)) * half[0] + Math.abs(Math.sin(yaw)) * half[2];
  const depth = Math.abs(Math.sin(yaw)) * half[0] + Math.abs(Math.cos(yaw)) * half[2];
  const tan = Math.tan((fovy * Math.PI) / 360);
  const dist = Math.max((half[1] * margin) / tan, (width * margin) / (tan * aspect)) + depth;
  const dir = [Math.sin(yaw) * Math.cos(pitch), Math.sin(pitch), Math.cos(yaw) * Math.cos(pitch)];
  const eye = [0, 1, 2].map((i) => centre[i] + dist * dir[i]);
  const f = unit3(sub3(centre, eye)), s = unit3(cross3(f, [0, 1, 0])), u = cross3(s, f);
  const view = Float64Array.from([
    s[0], s[1], s[2], -dot3(s, eye), u[0], u[1], u[2], -dot3(u, eye), -f[0], -f[1], -f[2], dot3(f, eye), 0, 0, 0, 1,
  ]);
  const near = dist * 0.05, far = dist * 4, g = 1 / tan;
  const proj = Float64Array.from([
    g / aspect, 0, 0, 0, 0, g, 0, 0, 0, 0, (far + near) / (near - far), (2 * far * near) / (near - far), 0, 0, -1, 0,
  ]);
  return { view, proj, eye, viewProj: mul(proj, view) };
}

// -- the skeleton ---------------------------------------------------------------------------------
const nodes = SCENE.nodes;
const N = nodes.parents.length;
const pose3 = (p) => ({ t: f32(p.t), r: f32(p.r), s: f32(p.s), u: p.u });
const REST = pose3(nodes.rest);
const REST_MATRIX = f32(nodes.rest_matrix);
const EXPRESSIONS = Object.fromEntries(Object.entries(SCENE.expressions).map(([k, v]) => [k, pose3(v)]));
const ORDER = (() => {
  // parents before children
  const out = [], seen = new Uint8Array(N);
  const visit = (n) => { if (seen[n]) return; seen[n] = 1; if (nodes.parents[n] >= 0) visit(nodes.parents[n]); out.push(n); };
  for (let n = 0; n < N; n++) visit(n);
  return out;
})();

function localMatrix(n, active) {
  // the rest transform plus each active expression's change, weighted by its strength
  // (lerp of translation and scale, normalised lerp of the rotation: exact at strength 1)
  if (nodes.use_rest_matrix[n] && active.every(([e]) => e.u[n])) return Float64Array.from(REST_MATRIX.subarray(n * 16, n * 16 + 16));
  const t = [0, 1, 2].map((i) => REST.t[n * 3 + i]), s = [0, 1, 2].map((i) => REST.s[n * 3 + i]);
  const q0 = [0, 1, 2, 3].map((i) => REST.r[n * 4 + i]), q = q0.slice();
  for (const [e, w] of active) {
    const qe = [0, 1, 2, 3].map((i) => e.r[n * 4 + i]);
    const sign = qe[0] * q0[0] + qe[1] * q0[1] + qe[2] * q0[2] + qe[3] * q0[3] < 0 ? -1 : 1;
    for (let i = 0; i < 3; i++) { t[i] += w * (e.t[n * 3 + i] - REST.t[n * 3 + i]); s[i] += w * (e.s[n * 3 + i] - REST.s[n * 3 + i]); }
    for (let i = 0; i < 4; i++) q[i] += w * (sign * qe[i] - q0[i]);
  }
  const l = Math.hypot(...q) || 1;
  return trs(t, q.map((v) => v / l), s);
}

function worldMatrices(strengths) {
  const active = Object.entries(strengths).filter(([k, w]) => w > 0 && EXPRESSIONS[k]).map(([k, w]) => [EXPRESSIONS[k], w]);
  const world = new Array(N);
  for (const n of ORDER) {
    const local = localMatrix(n, active);
    world[n] = nodes.parents[n] >= 0 ? mul(world[nodes.parents[n]], local) : local;
  }
  return world;
}

// Eq. 4: alpha[k][j] = clip(((B_j - A_j) . (C_kj - A_j)) / |C_kj - A_j|^2, 0, 1), bone positions in the head's frame
const RIG = SCENE.rig && {
  ...SCENE.rig, neutral: f32(SCENE.rig.neutral), ac: f32(SCENE.rig.ac), invLen2: f32(SCENE.rig.inv_len2),
  tails: SCENE.rig.tails ? f32(SCENE.rig.tails) : null,
};
const K = RIG ? RIG.references.length : 0;
function alphas(world) {
  if (!RIG) return [];
  const toHead = invert(world[RIG.head]);
  const out = Array.from({ length: K }, () => new Float32Array(N));
  for (let n = 0; n < N; n++) {
    const w = world[n];
    let p = [w[3], w[7], w[11]];
    if (RIG.tails) {
      const t = [RIG.tails[n * 3], RIG.tails[n * 3 + 1], RIG.tails[n * 3 + 2]];
      p = [0, 1, 2].map((r) => w[r * 4] * t[0] + w[r * 4 + 1] * t[1] + w[r * 4 + 2] * t[2] + w[r * 4 + 3]);
    }
    const h = [0, 1, 2].map((r) => toHead[r * 4] * p[0] + toHead[r * 4 + 1] * p[1] + toHead[r * 4 + 2] * p[2] + toHead[r * 4 + 3]);
    const ab = [h[0] - RIG.neutral[n * 3], h[1] - RIG.neutral[n * 3 + 1], h[2] - RIG.neutral[n * 3 + 2]];
    for (let k = 0; k < K; k++) {
      const o = (k * N + n) * 3;
      const a = (ab[0] * RIG.ac[o] + ab[1] * RIG.ac[o + 1] + ab[2] * RIG.ac[o + 2]) * RIG.invLen2[k * N + n];
      out[k][n] = Math.min(1, Math.max(0, a));
    }
  }
  return out;
}

// -- WebGL2 ---------------------------------------------------------------------------------------
const canvas = document.getElementById("view");
const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
const programs = {};

function program(key) {
  if (programs[key]) return programs[key];
  const src = SCENE.programs[key];
  const shader = (type, text) => {
    const s = gl.createShader(type);
    gl.shaderSource(s, text);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`shader ${key} does not compile: ${gl.getShaderInfoLog(s)}`);
    return s;
  };
  const p = gl.createProgram();
  gl.attachShader(p, shader(gl.VERTEX_SHADER, src.vertex));
  gl.attachShader(p, shader(gl.FRAGMENT_SHADER, src.fragment));
  for (const [name, loc] of Object.entries(LOCATIONS)) gl.bindAttribLocation(p, loc, name);
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`program ${key} does not link: ${gl.getProgramInfoLog(p)}`);
  const uniforms = {};
  for (let i = 0; i < gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS); i++) {
    const name = gl.getActiveUniform(p, i).name;
    uniforms[name] = gl.getUniformLocation(p, name);
  }
  for (const [block, binding] of [["Joints", 0], ["Alphas", 1]]) {
    const idx = gl.getUniformBlockIndex(p, block);
    if (idx !== gl.INVALID_INDEX) gl.uniformBlockBinding(p, idx, binding);
  }
  gl.useProgram(p);
  for (const [name, unit] of Object.entries(UNITS)) if (uniforms[name]) gl.uniform1i(uniforms[name], unit);
  return (programs[key] = { p, uniforms });
}

async function bitmap(png) {
  return createImageBitmap(new Blob([bytes(png)], { type: "image/png" }), { premultiplyAlpha: "none", colorSpaceConversion: "none" });
}

function mipmapped(target) {
  gl.generateMipmap(target);
  gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
  gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
}

async function textures() {
  gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
  gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
  const out = {};
  for (const [key, t] of Object.entries(SCENE.textures)) {
    const img = await bitmap(t.png);
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, t.srgb ? gl.SRGB8_ALPHA8 : gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, img);
    mipmapped(gl.TEXTURE_2D);
    out[key] = tex;
  }
  const layers = await Promise.all(SCENE.wrinkles.map(bitmap));
  const arr = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D_ARRAY, arr);
  if (layers.length) {
    const { width, height } = layers[0];
    gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGBA8, width, height, layers.length, 0, gl.RGBA, gl.UNSIGNED_BYTE, null);
    layers.forEach((img, z) => gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, 0, 0, 0, z, width, height, 1, gl.RGBA, gl.UNSIGNED_BYTE, img));
  } else {
    gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGBA8, 1, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array([128, 128, 128, 128]));
  }
  mipmapped(gl.TEXTURE_2D_ARRAY);
  out.wrinkles = arr;
  const curve = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, curve);
  const table = f32(SCENE.curve);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.R32F, table.length, 1, 0, gl.RED, gl.FLOAT, table);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  out.curve = curve;
  return out;
}

function meshes() {
  return SCENE.prims.map((p) => {
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    for (const [name, loc] of Object.entries(LOCATIONS)) {
      const buf = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      const integer = name === "in_joints";
      gl.bufferData(gl.ARRAY_BUFFER, integer ? i32(p.attributes[name]) : f32(p.attributes[name]), gl.STATIC_DRAW);
      gl.enableVertexAttribArray(loc);
      if (integer) gl.vertexAttribIPointer(loc, SIZES[name], gl.INT, 0, 0);
      else gl.vertexAttribPointer(loc, SIZES[name], gl.FLOAT, false, 0, 0);
    }
    const ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, u32(p.indices), gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    return { ...p, vao };
  });
}

const srgb = (c) => (c <= 0.0031308 ? c * 12.92 : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);
const SKINS = SCENE.skins.map((s) => ({ joints: s.joints, inverseBind: f32(s.inverse_bind) }));

function draw(state, gpu) {
  const { viewName, pose } = parseView(state.view);
  const key = `${viewName}/${state.wrinkles && K > 0 ? 1 : 0}/${state.blend}`;
  const prog = program(key), u = prog.uniforms;
  const world = worldMatrices(state.strengths);
  const alpha = alphas(world);
  const cam = camera(canvas.width / canvas.height, state.yaw, state.pitch, state.zoom);
  const rot = [0, 1, 2].map((c) => [cam.view[c], cam.view[4 + c], cam.view[8 + c]]); // camera-to-world
  const toWorld = (v) => unit3([0, 1, 2].map((r) => rot[r][0] * v[0] + rot[r][1] * v[1] + rot[r][2] * v[2]));
  gl.useProgram(prog.p);
  const m32 = new Float32Array(16);
  transposed32(cam.viewProj, m32, 0);
  const set = (name, fn, ...v) => { if (u[name]) gl[fn](u[name], ...v); };
  set("u_view_proj", "uniformMatrix4fv", false, m32);
  set("u_mode", "uniform1i", SCENE.mode === "weighted" ? 1 : 0);
  set("u_point_grid", "uniform1i", 0);
  set("u_viewport", "uniform2f", canvas.width, canvas.height);
  set("u_view_pose", "uniform1i", pose);
  set("u_beta_override", "uniform4f", -1, -1, -1, -1);
  set("u_eye", "uniform3fv", cam.eye);
  set("u_key_dir", "uniform3fv", toWorld([-0.45, 0.55, 0.7]));
  set("u_fill_dir", "uniform3fv", toWorld([0.6, -0.1, 0.8]));
  set("u_key_color", "uniform3f", 1.0, 0.96, 0.9);
  set("u_fill_color", "uniform3f", 0.28, 0.32, 0.4);
  set("u_ambient", "uniform3f", 0.08, 0.08, 0.09);
  set("u_specular", "uniform1f", 0.18);
  set("u_weight_joint", "uniform1i", -1);
  gl.viewport(0, 0, canvas.width, canvas.height);
  gl.clearColor(...BACKGROUND.map(srgb), 1);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  gl.frontFace(gl.CCW);
  gl.activeTexture(gl.TEXTURE0 + UNITS.u_curve);
  gl.bindTexture(gl.TEXTURE_2D, gpu.textures.curve);
  gl.activeTexture(gl.TEXTURE0 + UNITS.u_wrinkles);
  gl.bindTexture(gl.TEXTURE_2D_ARRAY, gpu.textures.wrinkles);
  const joints = new Float32Array(SCENE.max_joints * 16), al = new Float32Array(SCENE.max_joints * 4);
  for (const m of gpu.meshes) {
    const skin = SKINS[m.skin];
    skin.joints.forEach((j, i) => {
      transposed32(mul(world[j], skin.inverseBind.subarray(i * 16, i * 16 + 16)), joints, i * 16);
      for (let k = 0; k < K; k++) al[i * 4 + k] = alpha[k][j];
    });
    gl.bindBuffer(gl.UNIFORM_BUFFER, gpu.ubo[0]);
    gl.bufferSubData(gl.UNIFORM_BUFFER, 0, joints);
    gl.bindBuffer(gl.UNIFORM_BUFFER, gpu.ubo[1]);
    gl.bufferSubData(gl.UNIFORM_BUFFER, 0, al);
    set("u_base_factor", "uniform4fv", m.factor);
    set("u_normal_scale", "uniform1f", m.normal_scale);
    gl.activeTexture(gl.TEXTURE0 + UNITS.u_base_color);
    gl.bindTexture(gl.TEXTURE_2D, gpu.textures[m.base]);
    gl.activeTexture(gl.TEXTURE0 + UNITS.u_normal_map);
    gl.bindTexture(gl.TEXTURE_2D, gpu.textures[m.normal]);
    if (m.double_sided) gl.disable(gl.CULL_FACE);
    else gl.enable(gl.CULL_FACE);
    gl.bindVertexArray(m.vao);
    gl.drawElements(gl.TRIANGLES, m.count, gl.UNSIGNED_INT, 0);
  }
  gl.bindVertexArray(null);
}

// -- state: the URL, the controls ------------------------------------------------------------------
const VIEWS = ["shaded", "normals", "influence", ...Array.from({ length: K }, (_, k) => `coefficients:${k + 1}`)];
function parseView(v) {
  const m = /^coefficients:(\d+)$/.exec(v);
  return m ? { viewName: "coefficients", pose: Number(m[1]) - 1 } : { viewName: v, pose: 0 };
}

function stateFromUrl() {
  const q = new URLSearchParams(location.search);
  const num = (k, d) => (q.has(k) && Number.isFinite(Number(q.get(k))) ? Number(q.get(k)) : d);
  const state = {
    strengths: Object.fromEntries(Object.keys(EXPRESSIONS).map((k) => [k, 0])),
    wrinkles: q.get("wrinkles") !== "0", view: q.get("view") || "shaded", blend: q.get("blend") || "whiteout",
    yaw: num("yaw", 0), pitch: num("pitch", 0), zoom: Math.min(20, Math.max(0.1, num("zoom", 1))),
  };
  const names = (q.get("expression") || "").split(",").filter(Boolean);
  const strengths = (q.get("strength") || "1").split(",").map(Number);
  names.forEach((name, i) => {
    if (!(name in EXPRESSIONS)) {
      const known = Object.keys(EXPRESSIONS);
      message(`unknown expression '${name}': this character has ${known.length ? known.join(", ") : "none"}`);
      return;
    }
    const s = strengths[Math.min(i, strengths.length - 1)];
    state.strengths[name] = Number.isFinite(s) ? Math.min(1, Math.max(0, s)) : 1;
  });
  if (!VIEWS.includes(state.view)) { message(`unknown view '${state.view}': use ${VIEWS.join(", ")}`); state.view = "shaded"; }
  if (!["whiteout", "rnm"].includes(state.blend)) { message(`unknown blend '${state.blend}': use whiteout or rnm`); state.blend = "whiteout"; }
  return state;
}

function controls(state) {
  const box = document.getElementById("controls");
  const row = (label, input) => {
    const l = document.createElement("label");
    l.textContent = label;
    l.appendChild(input);
    box.appendChild(l);
    return input;
  };
  for (const name of Object.keys(EXPRESSIONS)) {
    const s = document.createElement("input");
    Object.assign(s, { type: "range", min: 0, max: 1, step: 0.01, value: state.strengths[name], id: `expression-${name}` });
    s.oninput = () => { state.strengths[name] = Number(s.value); };
    row(name, s);
  }
  const w = document.createElement("input");
  Object.assign(w, { type: "checkbox", checked: state.wrinkles, id: "wrinkles" });
  w.onchange = () => { state.wrinkles = w.checked; };
  row("wrinkles", w);
  for (const [id, options, keyName] of [["view", VIEWS, "view"], ["blend", ["whiteout", "rnm"], "blend"]]) {
    const sel = document.createElement("select");
    sel.id = `${id}-select`;
    for (const o of options) sel.add(new Option(o, o, false, o === state[keyName]));
    sel.onchange = () => { state[keyName] = sel.value; };
    row(id, sel);
  }
  let drag = null;
  canvas.onpointerdown = (e) => { drag = [e.clientX, e.clientY, state.yaw, state.pitch]; canvas.setPointerCapture(e.pointerId); };
  canvas.onpointermove = (e) => {
    if (!drag) return;
    state.yaw = drag[2] - (e.clientX - drag[0]) * 0.4;
    state.pitch = Math.max(-80, Math.min(80, drag[3] + (e.clientY - drag[1]) * 0.4));
  };
  canvas.onpointerup = () => { drag = null; };
  canvas.onwheel = (e) => { e.preventDefault(); state.zoom = Math.min(20, Math.max(0.1, state.zoom * Math.exp(-e.deltaY * 0.001))); };
}

async function main() {
  if (!gl) { message("WebGL2 is not available in this browser"); api.error = "no webgl2"; return; }
  const size = Math.min(4096, Math.max(64, Number(new URLSearchParams(location.search).get("size")) || 512));
  canvas.width = canvas.height = size;
  const state = stateFromUrl();
  api.state = state;
  api.set = (patch) => {
    // change the state as the controls do (tests and scripts): {strengths: {name: s}, wrinkles, view, blend, yaw, ...}
    for (const [k, v] of Object.entries(patch)) {
      if (k === "strengths") Object.assign(state.strengths, v);
      else state[k] = v;
    }
  };
  controls(state);
  const ubo = [0, 1].map((b) => {
    const buf = gl.createBuffer();
    gl.bindBuffer(gl.UNIFORM_BUFFER, buf);
    gl.bufferData(gl.UNIFORM_BUFFER, SCENE.max_joints * (b === 0 ? 64 : 16), gl.DYNAMIC_DRAW);
    gl.bindBufferBase(gl.UNIFORM_BUFFER, b, buf);
    return buf;
  });
  const gpu = { textures: await textures(), meshes: meshes(), ubo };
  api.timings.uploaded = performance.now();
  const fpsEl = document.getElementById("fps");
  let since = performance.now(), count = 0;
  const frame = () => {
    try {
      draw(state, gpu);
    } catch (e) {
      api.error = String(e);
      message(String(e));
      throw e;
    }
    api.frames++;
    if (api.frames === 1) api.timings.first_frame = performance.now();
    count++;
    const now = performance.now();
    if (now - since >= 1000) {
      api.fps = (count * 1000) / (now - since);
      fpsEl.textContent = `${api.fps.toFixed(1)} fps`;
      since = now;
      count = 0;
    }
    api.ready = true;
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}
main();
