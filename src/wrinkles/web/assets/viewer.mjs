// The page `wrinkles web` writes: the glb it carries, drawn by three.js with the wrinkles-three
// module (js/src, inlined with three.js by page.py, so the one file works offline from disk).
//
// window.wrinkles: {ready, frames, fps, error, messages, timings, state, set(patch)}; set() changes
// the state as the controls do: {strengths: {name: s}, wrinkles, view, blend, yaw, pitch, zoom}.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { WrinklesPlugin, VIEWS, BLENDS, replacePlaceholderTextures } from 'wrinkles-three';

const CONFIG = JSON.parse(document.getElementById('wrinkles-config').textContent);
const api = { ready: false, frames: 0, fps: 0, error: null, messages: [], timings: { scene: performance.now() } };
window.wrinkles = api;
const canvas = document.getElementById('view');

function message(text) {
  api.messages.push(text);
  const el = document.getElementById('message');
  el.textContent = api.messages.join('\n');
  el.hidden = false;
}

function glbBytes() {
  const raw = atob(document.getElementById('download').href.split(',', 2)[1]);
  const out = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
  return out.buffer;
}

function stateFromUrl(names) {
  const q = new URLSearchParams(location.search);
  const num = (k, d) => (q.has(k) && Number.isFinite(Number(q.get(k))) ? Number(q.get(k)) : d);
  const state = {
    strengths: Object.fromEntries(names.map((k) => [k, 0])),
    wrinkles: q.get('wrinkles') !== '0', view: q.get('view') || 'shaded', blend: q.get('blend') || 'whiteout',
    yaw: num('yaw', 0), pitch: num('pitch', 0), zoom: Math.min(20, Math.max(0.1, num('zoom', 1))),
  };
  const asked = (q.get('expression') || '').split(',').filter(Boolean);
  const strengths = (q.get('strength') || '1').split(',').map(Number);
  asked.forEach((name, i) => {
    if (!names.includes(name)) {
      message(`unknown expression '${name}': this character has ${names.length ? names.join(', ') : 'none'}`);
      return;
    }
    const s = strengths[Math.min(i, strengths.length - 1)];
    state.strengths[name] = Number.isFinite(s) ? Math.min(1, Math.max(0, s)) : 1;
  });
  if (!VIEWS.includes(state.view)) { message(`unknown view '${state.view}': use ${VIEWS.join(', ')}`); state.view = 'shaded'; }
  if (!BLENDS.includes(state.blend)) { message(`unknown blend '${state.blend}': use ${BLENDS.join(' or ')}`); state.blend = 'whiteout'; }
  return state;
}

function controls(state, names) {
  const box = document.getElementById('controls');
  const row = (label, input) => {
    const l = document.createElement('label');
    l.textContent = label;
    l.appendChild(input);
    box.appendChild(l);
    return input;
  };
  for (const name of names) {
    const s = document.createElement('input');
    Object.assign(s, { type: 'range', min: 0, max: 1, step: 0.01, value: state.strengths[name], id: `expression-${name}` });
    s.oninput = () => { state.strengths[name] = Number(s.value); };
    row(name, s);
  }
  const w = document.createElement('input');
  Object.assign(w, { type: 'checkbox', checked: state.wrinkles, id: 'wrinkles' });
  w.onchange = () => { state.wrinkles = w.checked; };
  row('wrinkles', w);
  for (const [id, options] of [['view', VIEWS], ['blend', BLENDS]]) {
    const sel = document.createElement('select');
    sel.id = `${id}-select`;
    for (const o of options) sel.add(new Option(o, o, false, o === state[id]));
    sel.onchange = () => { state[id] = sel.value; };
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

// the camera `wrinkles render` frames the head with, turned by yaw and pitch about its centre
function placeCamera(camera, state) {
  const c = new THREE.Vector3(...CONFIG.camera.centre);
  const offset = new THREE.Vector3(...CONFIG.camera.eye).sub(c).divideScalar(state.zoom);
  offset.applyAxisAngle(new THREE.Vector3(1, 0, 0), THREE.MathUtils.degToRad(-state.pitch));
  offset.applyAxisAngle(new THREE.Vector3(0, 1, 0), THREE.MathUtils.degToRad(state.yaw));
  camera.position.copy(c).add(offset);
  camera.lookAt(c);
}

async function main() {
  const size = Math.min(4096, Math.max(64, Number(new URLSearchParams(location.search).get('size')) || 512));
  canvas.width = canvas.height = size;
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
  } catch (e) {
    message('WebGL2 is not available in this browser');
    api.error = 'no webgl2';
    return;
  }
  renderer.setPixelRatio(1);
  renderer.setSize(size, size, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x000000);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.2));
  const key = new THREE.DirectionalLight(0xffffff, 2.0);
  key.position.set(0.6, 0.8, 1.0);
  scene.add(key);
  const cam = CONFIG.camera;
  const camera = new THREE.PerspectiveCamera(cam.fovy, 1, cam.near, cam.far);

  const loader = new GLTFLoader();
  loader.register((parser) => new WrinklesPlugin(parser));
  const gltf = await loader.parseAsync(glbBytes(), '');
  scene.add(gltf.scene);
  replacePlaceholderTextures(gltf.scene, CONFIG.skin, { untextured: CONFIG.untextured }); // as the desktop renderer draws them
  const wrinkles = gltf.userData.wrinkles;
  if (!wrinkles) throw new Error('the glb carries no wrinkles (extras.wrinkles)');
  wrinkles.mode = CONFIG.mode;
  api.timings.uploaded = performance.now();
  const names = wrinkles.expressions;
  const state = stateFromUrl(names);
  api.state = state;
  api.set = (patch) => {
    for (const [k, v] of Object.entries(patch)) {
      if (k === 'strengths') Object.assign(state.strengths, v);
      else state[k] = v;
    }
  };
  controls(state, names);
  const fpsEl = document.getElementById('fps');
  let since = performance.now(), count = 0, posed = '';
  const frame = () => {
    try {
      const key = JSON.stringify(state.strengths);
      if (key !== posed) { wrinkles.setExpressions(state.strengths); posed = key; }
      wrinkles.enabled = state.wrinkles;
      wrinkles.view = state.view;
      if (wrinkles.blend !== state.blend) wrinkles.blend = state.blend;
      wrinkles.update();
      placeCamera(camera, state);
      renderer.render(scene, camera);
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

main().catch((e) => { api.error = String(e && e.message || e); message(api.error); });
