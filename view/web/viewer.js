// relrad web viewer: what an observer moving through a relrad solution sees, per pixel with the
// physics of `relrad view` (view/renderer.cpp). Plain WebGL2, no dependencies.
//
// Per frame: (1) a visibility cube map at the observer's event, in the scene frame S: each texel
// holds the id of the triangle seen along its direction (only redrawn when the position moves;
// the scene is static, so the picture of S seen from a point is the same at every time and for
// every velocity). (2) One full-screen pass: pixel -> S' viewing direction -> inverse aberration
// -> S direction -> cube-map texel -> that triangle, intersected exactly along the S direction
// (exact barycentrics) -> the vertices' binned radiance -> XYZ at the pixel's D (colour.js) ->
// tone mapping. The cube map decides only which triangle a pixel sees, so its resolution matters
// only at silhouettes.
'use strict';

/* global RELRAD_MODES, V, cameraBasis, boost, viewToScene, Renderer */

let relradSceneData = null;
// Called by scene.js: the container of io/formats/web/web_scene.hpp, base64.
function relradScene(base64) { relradSceneData = base64; }

function decodeScene(base64) {
  const text = atob(base64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
  const magic = String.fromCharCode(...bytes.subarray(0, 8));
  if (magic !== 'RELRADW1') throw new Error('scene.js is not a relrad web scene');
  const view = new DataView(bytes.buffer);
  const length = view.getUint32(8, true);
  const header = JSON.parse(new TextDecoder().decode(bytes.subarray(12, 12 + length)));
  if (header.format_version !== 1) throw new Error('unsupported scene format ' + header.format_version);
  const base = 12 + length;
  const arrays = {};
  for (const [name, a] of Object.entries(header.arrays)) {
    const Type = a.type === 'float32' ? Float32Array : Uint32Array;
    arrays[name] = new Type(bytes.buffer, base + a.offset, a.count);
  }
  return {header, arrays};
}

// ---------------------------------------------------------------------------------------------
// URL parameters: pos, beta, forward, up, fov, mode, exposure (number | rest | self), tone,
// size=WxH, cube (face size), ui=0 (no overlay or controls), dump=xyz|timing (write XYZ,
// regions and timings, or timings only, as JSON into <pre id="relrad-dump"> for tests).
function parseParams(header) {
  const q = new URLSearchParams(location.search);
  const vec = (name, fallback) => {
    if (!q.has(name)) return fallback.slice();
    const v = q.get(name).split(',').map(Number);
    if (v.length !== 3 || !v.every(isFinite)) throw new Error(`URL parameter ${name}: needs x,y,z`);
    return v;
  };
  const pose = header.pose;
  const p = {
    eye: vec('pos', pose.position_m), beta: vec('beta', pose.beta), forward: vec('forward', pose.forward),
    up: vec('up', pose.up), fovDeg: q.has('fov') ? Number(q.get('fov')) : pose.fov_deg,
    mode: q.get('mode') || 'full', exposureSetting: q.get('exposure') || 'rest', curve: q.get('tone') || 'clamp',
    ui: q.get('ui') !== '0', dump: q.get('dump'), cube: q.has('cube') ? Number(q.get('cube')) : 1024,
    size: q.has('size') ? q.get('size').split('x').map(Number) : null,
  };
  if (!RELRAD_MODES[p.mode]) throw new Error('URL parameter mode: one of ' + Object.keys(RELRAD_MODES).join(', '));
  if (!(p.fovDeg > 0 && p.fovDeg < 180)) throw new Error('URL parameter fov: in (0, 180) degrees');
  if (!(V.norm(p.beta) < 1)) throw new Error('URL parameter beta: |beta| must be < 1');
  return p;
}

function shareLink(view, exposureSetting) {
  const f = (v) => v.map((x) => +x.toPrecision(7)).join(',');
  const q = new URLSearchParams({pos: f(view.eye), beta: f(view.beta), forward: f(view.forward),
                                 up: f(view.up), fov: String(view.fovDeg), mode: view.mode,
                                 exposure: exposureSetting});
  return location.pathname + '?' + q.toString();
}

window.addEventListener('load', () => {
  try {
    start();
  } catch (e) {
    document.body.insertAdjacentHTML('beforeend', `<pre id="relrad-error">relrad viewer: ${e.message}</pre>`);
    throw e;
  }
});

function start() {
  const canvas = document.getElementById('view');
  if (!canvas) return;  // another page (colour_check.html) uses the renderer itself
  if (!relradSceneData) throw new Error('scene.js did not load');
  const scene = decodeScene(relradSceneData);
  const params = parseParams(scene.header);
  const [w, h] = params.size || [window.innerWidth, window.innerHeight];
  canvas.width = w;
  canvas.height = h;
  canvas.style.width = w + 'px';
  canvas.style.height = h + 'px';
  const gl = canvas.getContext('webgl2', {antialias: false, preserveDrawingBuffer: true, alpha: false});
  if (!gl) throw new Error('this browser has no WebGL2');
  const renderer = new Renderer(gl, scene, params.cube);
  const view = {eye: params.eye, beta: params.beta, forward: params.forward, up: params.up,
                fovDeg: params.fovDeg, mode: params.mode, curve: params.curve, exposure: 1};
  if (params.dump) return dump(renderer, view, params, w, h);
  interactive(renderer, view, params, canvas);
  // Without a size parameter the canvas follows the window.
  if (!params.size)
    window.addEventListener('resize', () => {
      canvas.width = window.innerWidth;
      canvas.height = window.innerHeight;
      canvas.style.width = canvas.width + 'px';
      canvas.style.height = canvas.height + 'px';
      canvas.dispatchEvent(new Event('relrad-redraw'));
    });
}

// The GPU (or software rasteriser) behind the context, where the browser tells it.
function rendererName(gl) {
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
}

// Mean time of n display frames on the canvas, ms: each ends with a 1-pixel read-back, which
// waits for the GPU, so the figure includes the GPU's work (not only the JS that issues it).
function timeFrames(renderer, view, w, h, n) {
  const gl = renderer.gl, px = new Uint8Array(4);
  const frame = () => {
    renderer.draw(view, null, w, h, 0);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  };
  frame();  // warm-up: shader compilation, texture upload
  const t0 = performance.now();
  for (let i = 0; i < n; ++i) frame();
  return (performance.now() - t0) / n;
}

// Test output (dump=xyz): the absolute XYZ, the planar region per pixel, the exposures and frame
// times; dump=timing: the timings alone (for large sizes).
function dump(renderer, view, params, w, h) {
  const gl = renderer.gl;
  view.exposure = exposureFor(renderer, view, params, w, h);
  renderer.cubeEye = null;
  let t0 = performance.now();
  renderer.updateCube(view.eye);
  renderer.readFloat(view, 1, 1, 1);
  const out = {
    width: w, height: h, cube_size: renderer.cubeSize, renderer: rendererName(gl),
    faces: renderer.scene.header.faces, bins: renderer.scene.header.bins,
    cube_ms: performance.now() - t0, frame_ms: timeFrames(renderer, view, w, h, 3),
    exposure: view.exposure,
  };
  if (params.dump === 'xyz') {
    const xyz = renderer.readFloat(view, w, h, 1), regions = renderer.readFloat(view, w, h, 2);
    const pick = (px, c) => Array.from({length: w * h}, (_, i) => px[4 * i + c]);
    Object.assign(out, {
      exposure_rest: renderer.autoExposure(view, w, h, true), exposure_self: renderer.autoExposure(view, w, h, false),
      x: pick(xyz, 0), y: pick(xyz, 1), z: pick(xyz, 2), region: pick(regions, 0),
    });
  }
  // What a screenshot of the same page shows: the display pass on the canvas.
  renderer.draw(view, null, w, h, 0);
  const pre = document.createElement('pre');
  pre.id = 'relrad-dump';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
}

function exposureFor(renderer, view, params, w, h) {
  const s = params.exposureSetting;
  if (s === 'rest' || s === 'self') return renderer.autoExposure(view, w, h, s === 'rest');
  const e = Number(s);
  if (!(e > 0)) throw new Error('URL parameter exposure: a number > 0, rest or self');
  return e;
}

// ---------------------------------------------------------------------------------------------
// Interactive use: controls, overlay, the animation loop.
function interactive(renderer, view, params, canvas) {
  const header = renderer.scene.header;
  const ui = document.getElementById('ui');
  ui.hidden = !params.ui;
  const $ = (id) => document.getElementById(id);
  const slider = $('beta'), along = $('along'), modeSelect = $('mode'), exposureSelect = $('exposure');
  const speed0 = V.norm(view.beta);
  slider.max = header.max_beta;
  slider.value = speed0;
  // Along the view direction unless the URL's beta points elsewhere.
  let fixedDirection = speed0 > 0 ? V.unit(view.beta) : V.unit(view.forward);
  along.checked = speed0 === 0 || V.dot(fixedDirection, V.unit(view.forward)) > 1 - 1e-9;
  modeSelect.value = view.mode;
  let exposureSetting = params.exposureSetting;
  if (exposureSetting !== 'rest' && exposureSetting !== 'self') {
    $('manual').value = Math.log10(Number(exposureSetting));
    exposureSetting = 'manual';
  }
  exposureSelect.value = exposureSetting;
  let dirty = true, poseChanged = true, lastExposure = 1;
  const changed = (pose) => { dirty = true; poseChanged = poseChanged || pose; };
  canvas.addEventListener('relrad-redraw', () => changed(true));

  const updateBeta = () => {
    if (!along.checked && V.norm(view.beta) > 0) fixedDirection = V.unit(view.beta);
    const dir = along.checked ? V.unit(view.forward) : fixedDirection;
    view.beta = V.scale(dir, Math.min(Number(slider.value), 0.999999));
    changed(false);
  };
  slider.oninput = updateBeta;
  along.onchange = () => { if (!along.checked) fixedDirection = V.unit(view.forward); updateBeta(); };
  modeSelect.onchange = () => { view.mode = modeSelect.value; changed(true); };
  exposureSelect.onchange = () => { exposureSetting = exposureSelect.value; changed(true); };
  $('manual').oninput = () => { if (exposureSetting === 'manual') changed(true); };

  // Look: drag rotates forward about the camera's up (yaw) and right (pitch) axes.
  const rotate = (dx, dy) => {
    const cam = cameraBasis(view.forward, view.up), k = view.fovDeg * Math.PI / 180 / canvas.height;
    let f = V.unit(V.add(cam.forward, V.add(V.scale(cam.right, dx * k), V.scale(cam.up, -dy * k))));
    view.forward = f;
    view.up = cameraBasis(f, cam.up).up;
    if (along.checked) updateBeta();
    changed(true);
  };
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag || (e.pointerType === 'touch' && touches > 1)) return;
    rotate(e.clientX - drag[0], e.clientY - drag[1]);
    drag = [e.clientX, e.clientY];
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    view.fovDeg = Math.min(150, Math.max(5, view.fovDeg * Math.exp(0.001 * e.deltaY)));
    changed(true);
  }, {passive: false});
  // Two fingers: move forward (spread apart) or back (pinch).
  let touches = 0, pinch = null;
  canvas.addEventListener('touchstart', (e) => { touches = e.touches.length; pinch = null; }, {passive: true});
  canvas.addEventListener('touchend', (e) => { touches = e.touches.length; pinch = null; }, {passive: true});
  canvas.addEventListener('touchmove', (e) => {
    if (e.touches.length !== 2) return;
    const d = Math.hypot(e.touches[0].clientX - e.touches[1].clientX, e.touches[0].clientY - e.touches[1].clientY);
    if (pinch !== null) move([0, 0, (d - pinch) * 0.002 * renderer.bounds.size]);
    pinch = d;
  }, {passive: true});
  // Keys: W/S or arrows forward/back, A/D sideways, Q/E down/up; Shift is 4x faster.
  const keys = new Set();
  window.addEventListener('keydown', (e) => { keys.add(e.key.toLowerCase()); });
  window.addEventListener('keyup', (e) => { keys.delete(e.key.toLowerCase()); });
  // Moves in S along the scene-frame directions of the camera axes (right, up, forward) by m.
  const move = (amount) => {
    const cam = cameraBasis(view.forward, view.up), b = boost(view.beta);
    const axes = [viewToScene(b, cam.right), viewToScene(b, cam.up), viewToScene(b, cam.forward)];
    for (let i = 0; i < 3; ++i) view.eye = V.add(view.eye, V.scale(axes[i], amount[i]));
    changed(true);
  };
  $('link').onclick = () => {
    history.replaceState(null, '', shareLink(view, exposureSetting === 'manual'
      ? String(Math.pow(10, Number($('manual').value))) : exposureSetting));
  };

  let last = performance.now(), frameMs = 0;
  const frame = (now) => {
    const dt = Math.min(0.1, (now - last) / 1000);
    last = now;
    const rate = 0.25 * renderer.bounds.size * dt * (keys.has('shift') ? 4 : 1);
    const step = [0, 0, 0];
    if (keys.has('w') || keys.has('arrowup')) step[2] += rate;
    if (keys.has('s') || keys.has('arrowdown')) step[2] -= rate;
    if (keys.has('d') || keys.has('arrowright')) step[0] += rate;
    if (keys.has('a') || keys.has('arrowleft')) step[0] -= rate;
    if (keys.has('e')) step[1] += rate;
    if (keys.has('q')) step[1] -= rate;
    if (step.some((x) => x !== 0)) move(step);
    if (dirty) {
      const t0 = performance.now();
      if (exposureSetting === 'manual') view.exposure = Math.pow(10, Number($('manual').value));
      else if (exposureSetting === 'self' || poseChanged) {
        lastExposure = renderer.autoExposure(view, canvas.width, canvas.height, exposureSetting === 'rest');
        view.exposure = lastExposure;
      }
      renderer.draw(view, null, canvas.width, canvas.height, 0);
      renderer.gl.finish();
      frameMs = performance.now() - t0;
      dirty = poseChanged = false;
      const b = boost(view.beta);
      const dCentre = b.gamma * (1 - V.dot(view.beta, V.unit(view.forward)));
      $('overlay').textContent =
        `beta ${b.speed.toFixed(3)}  gamma ${b.gamma.toFixed(3)}  D(centre) ${dCentre.toFixed(4)}\n` +
        `mode ${view.mode}  exposure ${view.exposure.toPrecision(3)} per cd/m^2  frame ${frameMs.toFixed(1)} ms` +
        // relrad view refuses such a speed; here the grid's missing wavelengths count as zero.
        (b.speed > header.max_beta_supported ? `\nbeyond the solution's max_beta ${header.max_beta_supported.toFixed(3)}: ` +
          'wavelengths outside its grid count as zero (relrad view --truncate)' : '');
    }
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}
