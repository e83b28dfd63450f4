// relrad web viewer, the GL part: vector helpers, the boost of view/aberration.cpp, and the
// Renderer (the visibility cube map and the full-screen pass described in viewer.js).
'use strict';

/* global RELRAD_COLOUR_GLSL, RELRAD_MODES */
/* exported V, cameraBasis, boost, viewToScene, compile, Renderer, TEX_WIDTH */

const TEX_WIDTH = 2048;  // texture rows for long arrays (WebGL2 guarantees at least 2048)

// ---------------------------------------------------------------------------------------------
// Vectors (plain arrays of 3 numbers).
const V = {
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  norm: (a) => Math.hypot(a[0], a[1], a[2]),
  unit: (a) => V.scale(a, 1 / V.norm(a)),
};

// The observer's camera in S' (view/camera.cpp): orthonormal forward, right = forward x up, up.
function cameraBasis(forward, upHint) {
  const f = V.unit(forward);
  const up = V.unit(V.sub(upHint, V.scale(f, V.dot(upHint, f))));
  return {forward: f, right: V.cross(f, up), up};
}

// Boost constants of view/aberration.cpp for velocity beta (units of c).
function boost(beta) {
  const speed = V.norm(beta);
  const gamma = 1 / Math.sqrt(1 - speed * speed);
  return {beta, speed, gamma, axis: speed > 0 ? V.scale(beta, 1 / speed) : [0, 0, 1],
          gammaMinus1: speed * speed * gamma * gamma / (gamma + 1)};
}
// Viewing direction S' -> S (Aberration::view_to_scene).
function viewToScene(b, d) {
  if (b.speed === 0) return d;
  const k = V.scale(d, -1);
  const p = V.add(k, V.scale(b.axis, b.gammaMinus1 * V.dot(k, b.axis) + b.gamma * b.speed));
  return V.scale(V.unit(p), -1);
}

// ---------------------------------------------------------------------------------------------
// GL helpers.
function compile(gl, vertexSource, fragmentSource) {
  const program = gl.createProgram();
  for (const [type, source] of [[gl.VERTEX_SHADER, vertexSource], [gl.FRAGMENT_SHADER, fragmentSource]]) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error('shader: ' + gl.getShaderInfoLog(s));
    gl.attachShader(program, s);
  }
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error('link: ' + gl.getProgramInfoLog(program));
  return program;
}

// A 2D texture of `count` texels of `channels` (1 or 4) taken from data, rows of `width`.
function dataTexture(gl, data, channels, width, integer) {
  const texels = Math.max(1, Math.ceil(data.length / channels));
  const w = Math.min(width, texels), h = Math.ceil(texels / w);
  const Type = integer ? Uint32Array : Float32Array;
  const padded = new Type(w * h * channels);
  padded.set(data);
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  const formats = integer ? [gl.R32UI, gl.RGBA32UI, gl.RED_INTEGER, gl.RGBA_INTEGER, gl.UNSIGNED_INT]
                          : [gl.R32F, gl.RGBA32F, gl.RED, gl.RGBA, gl.FLOAT];
  const one = channels === 1;
  gl.texImage2D(gl.TEXTURE_2D, 0, one ? formats[0] : formats[1], w, h, 0, one ? formats[2] : formats[3],
                formats[4], padded);
  for (const p of [gl.TEXTURE_MIN_FILTER, gl.TEXTURE_MAG_FILTER]) gl.texParameteri(gl.TEXTURE_2D, p, gl.NEAREST);
  return t;
}

// Repack rows of `columns` values into rows of 4-value texels (groups of 4, zero padded).
function packGroups(values, rows, columns) {
  const groups = Math.ceil(columns / 4);
  const out = new Float32Array(rows * groups * 4);
  for (let r = 0; r < rows; ++r)
    for (let c = 0; c < columns; ++c) out[(r * groups) * 4 + c] = values[r * columns + c];
  return out;
}
function padTo4(values, columns) { return packGroups(values, values.length / columns, columns); }

// ---------------------------------------------------------------------------------------------
// Shaders.
const CUBE_VS = `#version 300 es
in vec3 a_position;
in uint a_face;
flat out uint v_id;
out float v_depth;
uniform vec3 u_eye, u_right, u_up, u_fwd;
uniform float u_near, u_far;
void main() {
  vec3 q = a_position - u_eye;
  float z = dot(q, u_fwd);
  v_depth = z / u_far;
  gl_Position = vec4(dot(q, u_right), dot(q, u_up),
                     z * (u_far + u_near) / (u_far - u_near) - 2.0 * u_far * u_near / (u_far - u_near), z);
  v_id = a_face + 1u;
}`;
const CUBE_FS = `#version 300 es
precision highp float;
flat in uint v_id;
in float v_depth;
out uint o_id;
// Depth linear in the distance along the face axis: the projective depth of gl_Position loses
// millimetres at a metre for a near plane of 0.1 mm (the Cornell box's lamp hangs 0.1 mm below
// the ceiling); linear float depth resolves about 1e-7 of the far distance.
void main() { o_id = v_id; gl_FragDepth = v_depth; }`;

const SCREEN_VS = `#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}`;

const SCREEN_FS = `#version 300 es
precision highp float;
precision highp int;
precision highp usampler2D;
precision highp usampler2DArray;
${RELRAD_COLOUR_GLSL}
uniform highp usampler2DArray u_cube;   // triangle id + 1 per texel, 0 = nothing
uniform highp usampler2D u_triangles;   // (a, b, c, material) per face
uniform highp usampler2D u_regions;     // planar region per face
uniform highp sampler2D u_positions;    // vertex positions, m
uniform int u_cube_size;
uniform vec3 u_eye;
uniform vec3 u_fwd, u_right, u_up;      // camera basis, S'
uniform float u_tan_half;               // tan(vfov / 2)
uniform vec2 u_size;                    // film, pixels
uniform vec3 u_beta, u_axis;
uniform float u_speed, u_gamma, u_gamma_minus_1;
uniform int u_output;                   // 0 display, 1 XYZ, 2 region id, 3 D
uniform float u_exposure;
uniform int u_curve;
out vec4 o_colour;

const vec3 FACE_FWD[6] = vec3[6](vec3(1,0,0), vec3(-1,0,0), vec3(0,1,0), vec3(0,-1,0), vec3(0,0,1), vec3(0,0,-1));
const vec3 FACE_RIGHT[6] = vec3[6](vec3(0,0,-1), vec3(0,0,1), vec3(1,0,0), vec3(1,0,0), vec3(1,0,0), vec3(-1,0,0));
const vec3 FACE_UP[6] = vec3[6](vec3(0,1,0), vec3(0,1,0), vec3(0,0,-1), vec3(0,0,1), vec3(0,1,0), vec3(0,1,0));

uint cube_lookup(vec3 d) {
  vec3 a = abs(d);
  int face = a.x >= a.y && a.x >= a.z ? (d.x > 0.0 ? 0 : 1) : (a.y >= a.z ? (d.y > 0.0 ? 2 : 3) : (d.z > 0.0 ? 4 : 5));
  float z = dot(d, FACE_FWD[face]);
  vec2 uv = vec2(dot(d, FACE_RIGHT[face]), dot(d, FACE_UP[face])) / z;
  ivec2 texel = clamp(ivec2(floor((0.5 * uv + 0.5) * float(u_cube_size))), ivec2(0), ivec2(u_cube_size - 1));
  return texelFetch(u_cube, ivec3(texel, face), 0).x;
}

vec3 vertex_position(int v) { return texelFetch(u_positions, texel_of(v), 0).xyz; }

void main() {
  vec2 film = vec2(gl_FragCoord.x, u_size.y - gl_FragCoord.y);
  float scale = 2.0 * u_tan_half / u_size.y;
  vec3 d = normalize(u_fwd + (film.x - 0.5 * u_size.x) * scale * u_right
                           + (0.5 * u_size.y - film.y) * scale * u_up);
  // Aberration::view_to_scene: the photon's S' propagation k' = -d boosted back into S.
  vec3 k = -d;
  vec3 ds = -normalize(k + (u_gamma_minus_1 * dot(k, u_axis) + u_gamma * u_speed) * u_axis);
  float doppler = u_gamma * (1.0 - dot(u_beta, d));   // Aberration::doppler_for_view
  if (u_output == 3) { o_colour = vec4(doppler, 0.0, 0.0, 1.0); return; }
  uint id = cube_lookup(ds);
  vec3 xyz = vec3(0.0);
  float region = -1.0;
  if (id > 0u) {
    uvec4 tri = texelFetch(u_triangles, texel_of(int(id - 1u)), 0);
    vec3 pa = vertex_position(int(tri.x)), e1 = vertex_position(int(tri.y)) - pa,
         e2 = vertex_position(int(tri.z)) - pa;
    vec3 n = cross(e1, e2);
    // One-sided surfaces: seen from behind they are black (renderer.cpp).
    if (dot(n, ds) < 0.0) {
      // Moeller-Trumbore: exact barycentrics of the S ray from the eye on this triangle.
      vec3 pv = cross(ds, e2);
      float inv = 1.0 / dot(e1, pv);
      vec3 tv = u_eye - pa;
      float u = dot(tv, pv) * inv;
      float v = dot(ds, cross(tv, e1)) * inv;
      // A texel at a shared edge may name the neighbour: stay on this triangle.
      u = clamp(u, 0.0, 1.0);
      v = clamp(v, 0.0, 1.0 - u);
      xyz = reflected_xyz(ivec3(tri.xyz), vec3(1.0 - u - v, u, v), doppler) + emission_xyz(int(tri.w), doppler);
      region = float(texelFetch(u_regions, texel_of(int(id - 1u)), 0).x);
    } else {
      region = -2.0;
    }
  }
  if (u_output == 1) { o_colour = vec4(xyz, 1.0); return; }
  if (u_output == 2) { o_colour = vec4(region, float(id), 0.0, 1.0); return; }
  vec3 rgb = bring_into_gamut(xyz_to_linear_srgb(xyz)) * u_exposure;
  o_colour = vec4(encode_srgb(tone_curve(rgb, u_curve)), 1.0);
}`;

// The six cube faces (must match FACE_* in SCREEN_FS).
const FACES = [
  {fwd: [1, 0, 0], right: [0, 0, -1], up: [0, 1, 0]}, {fwd: [-1, 0, 0], right: [0, 0, 1], up: [0, 1, 0]},
  {fwd: [0, 1, 0], right: [1, 0, 0], up: [0, 0, -1]}, {fwd: [0, -1, 0], right: [1, 0, 0], up: [0, 0, 1]},
  {fwd: [0, 0, 1], right: [1, 0, 0], up: [0, 1, 0]}, {fwd: [0, 0, -1], right: [-1, 0, 0], up: [0, 1, 0]},
];

// ---------------------------------------------------------------------------------------------
// The renderer: GL state for one scene.
class Renderer {
  constructor(gl, scene, cubeSize) {
    this.gl = gl;
    this.scene = scene;
    const h = scene.header, a = scene.arrays;
    if (!gl.getExtension('EXT_color_buffer_float')) throw new Error('WebGL2 without EXT_color_buffer_float');
    this.cubeSize = Math.min(cubeSize, gl.getParameter(gl.MAX_TEXTURE_SIZE));
    this.cubeProgram = compile(gl, CUBE_VS, CUBE_FS);
    this.screenProgram = compile(gl, SCREEN_VS, SCREEN_FS);
    // Unshared triangles with a flat face id (WebGL2 has no gl_PrimitiveID).
    const faces = h.faces, pos = a.positions, tri = a.triangles;
    const vertices = new Float32Array(faces * 9), ids = new Uint32Array(faces * 3);
    for (let f = 0; f < faces; ++f)
      for (let k = 0; k < 3; ++k) {
        const v = tri[3 * f + k];
        vertices.set(pos.subarray(3 * v, 3 * v + 3), 9 * f + 3 * k);
        ids[3 * f + k] = f;
      }
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    const buffer = (data, location, integer) => {
      const b = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(location);
      if (integer) gl.vertexAttribIPointer(location, 1, gl.UNSIGNED_INT, 0, 0);
      else gl.vertexAttribPointer(location, 3, gl.FLOAT, false, 0, 0);
    };
    buffer(vertices, gl.getAttribLocation(this.cubeProgram, 'a_position'), false);
    buffer(ids, gl.getAttribLocation(this.cubeProgram, 'a_face'), true);
    gl.bindVertexArray(null);
    this.emptyVao = gl.createVertexArray();
    this.uploadScene();
    this.makeCube();
    // Scene size: sets the cube map's near and far planes.
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < pos.length; ++i) {
      lo[i % 3] = Math.min(lo[i % 3], pos[i]);
      hi[i % 3] = Math.max(hi[i % 3], pos[i]);
    }
    this.bounds = {lo, hi, size: V.norm(V.sub(hi, lo))};
    this.cubeEye = null;
    this.targets = {};
  }

  uploadScene() {
    const gl = this.gl, h = this.scene.header, a = this.scene.arrays;
    const cie = new Float32Array(471 * 3 * 4);
    for (let i = 0; i < 471; ++i)
      for (let c = 0; c < 3; ++c) {
        cie[4 * i + c] = a.cie_cumulative[3 * i + c];
        cie[4 * (471 + i) + c] = a.cie_bar[3 * i + c];
        cie[4 * (942 + i) + c] = a.cie_remaining[3 * i + c];
      }
    const materials = new Float32Array(h.materials.length * 2 * 4);
    const n = h.materials.length;
    h.materials.forEach((m, i) => {
      if (!m.emits) return;
      materials.set([1, m.table_offset, m.table_nodes, m.log_d_min], 4 * i);
      materials.set([m.log_step, ...m.unshifted], 4 * (n + i));
    });
    const triangles = new Uint32Array(h.faces * 4);
    for (let f = 0; f < h.faces; ++f) {
      triangles.set(a.triangles.subarray(3 * f, 3 * f + 3), 4 * f);
      triangles[4 * f + 3] = a.face_material[f];
    }
    this.textures = {
      u_cie: dataTexture(gl, cie, 4, 471, false),
      u_edges: dataTexture(gl, new Float32Array(h.bin_edges_nm), 1, TEX_WIDTH, false),
      u_radiance: dataTexture(gl, packGroups(a.vertex_radiance, h.vertices, h.bins), 4, TEX_WIDTH, false),
      u_emission: dataTexture(gl, padTo4(a.emission.length ? a.emission : new Float32Array(3), 3), 4, TEX_WIDTH, false),
      u_materials: dataTexture(gl, materials, 4, n, false),
      u_positions: dataTexture(gl, padTo4(a.positions, 3), 4, TEX_WIDTH, false),
      u_triangles: dataTexture(gl, triangles, 4, TEX_WIDTH, true),
      u_regions: dataTexture(gl, a.face_region, 1, TEX_WIDTH, true),
    };
  }

  makeCube() {
    const gl = this.gl, n = this.cubeSize;
    this.cube = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.cube);
    gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, gl.R32UI, n, n, 6);
    for (const p of [gl.TEXTURE_MIN_FILTER, gl.TEXTURE_MAG_FILTER]) gl.texParameteri(gl.TEXTURE_2D_ARRAY, p, gl.NEAREST);
    this.cubeDepth = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, this.cubeDepth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT32F, n, n);
    this.cubeFbo = gl.createFramebuffer();
  }

  // Redraw the visibility cube map at eye (S, m) if it moved.
  updateCube(eye) {
    if (this.cubeEye && V.norm(V.sub(eye, this.cubeEye)) === 0) return false;
    const gl = this.gl, n = this.cubeSize, p = this.cubeProgram;
    this.cubeEye = eye.slice();
    gl.useProgram(p);
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.cubeFbo);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, this.cubeDepth);
    gl.viewport(0, 0, n, n);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    gl.bindVertexArray(this.vao);
    // Near plane: 1e-4 of the scene's size (what is closer is clipped); far: beyond everything.
    const near = 1e-4 * this.bounds.size, far = 4 * this.bounds.size + 4 * V.norm(V.sub(eye, this.bounds.lo));
    gl.uniform3fv(gl.getUniformLocation(p, 'u_eye'), eye);
    gl.uniform1f(gl.getUniformLocation(p, 'u_near'), near);
    gl.uniform1f(gl.getUniformLocation(p, 'u_far'), far);
    FACES.forEach((face, layer) => {
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, this.cube, 0, layer);
      gl.clearBufferuiv(gl.COLOR, 0, new Uint32Array([0, 0, 0, 0]));
      gl.clearBufferfv(gl.DEPTH, 0, new Float32Array([1]));
      gl.uniform3fv(gl.getUniformLocation(p, 'u_fwd'), face.fwd);
      gl.uniform3fv(gl.getUniformLocation(p, 'u_right'), face.right);
      gl.uniform3fv(gl.getUniformLocation(p, 'u_up'), face.up);
      gl.drawArrays(gl.TRIANGLES, 0, this.scene.header.faces * 3);
    });
    gl.bindVertexArray(null);
    gl.disable(gl.DEPTH_TEST);
    return true;
  }

  // A float render target of w x h (for XYZ read-back and exposure).
  target(w, h) {
    const key = w + 'x' + h;
    if (this.targets[key]) return this.targets[key];
    const gl = this.gl;
    const texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, w, h);
    const fbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
    return (this.targets[key] = {fbo, w, h});
  }

  // The full-screen pass for view {eye, beta, forward, up, fovDeg, mode, exposure, curve} into
  // fbo (null: the canvas) of w x h; output: 0 display, 1 XYZ, 2 region id, 3 D.
  draw(view, fbo, w, h, output) {
    const gl = this.gl, p = this.screenProgram;
    this.updateCube(view.eye);
    gl.useProgram(p);
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.viewport(0, 0, w, h);
    const u = (name) => gl.getUniformLocation(p, name);
    let unit = 0;
    const bind = (name, target, texture) => {
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(target, texture);
      gl.uniform1i(u(name), unit++);
    };
    for (const [name, t] of Object.entries(this.textures)) bind(name, gl.TEXTURE_2D, t);
    bind('u_cube', gl.TEXTURE_2D_ARRAY, this.cube);
    const h0 = this.scene.header, mode = RELRAD_MODES[view.mode];
    gl.uniform1i(u('u_bins'), h0.bins);
    gl.uniform1i(u('u_groups'), Math.ceil(h0.bins / 4));
    gl.uniform1i(u('u_tex_width'), TEX_WIDTH);
    gl.uniform1i(u('u_spectral_power'), mode.p);
    gl.uniform1i(u('u_shifts'), mode.shift ? 1 : 0);
    gl.uniform1i(u('u_cube_size'), this.cubeSize);
    const cam = cameraBasis(view.forward, view.up), b = boost(view.beta);
    gl.uniform3fv(u('u_eye'), view.eye);
    gl.uniform3fv(u('u_fwd'), cam.forward);
    gl.uniform3fv(u('u_right'), cam.right);
    gl.uniform3fv(u('u_up'), cam.up);
    gl.uniform1f(u('u_tan_half'), Math.tan(0.5 * view.fovDeg * Math.PI / 180));
    gl.uniform2f(u('u_size'), w, h);
    gl.uniform3fv(u('u_beta'), view.beta);
    gl.uniform3fv(u('u_axis'), b.axis);
    gl.uniform1f(u('u_speed'), b.speed);
    gl.uniform1f(u('u_gamma'), b.gamma);
    gl.uniform1f(u('u_gamma_minus_1'), b.gammaMinus1);
    gl.uniform1i(u('u_output'), output);
    gl.uniform1f(u('u_exposure'), view.exposure || 1);
    gl.uniform1i(u('u_curve'), {clamp: 0, reinhard: 1, filmic: 2}[view.curve] || 0);
    gl.bindVertexArray(this.emptyVao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
  }

  // Float pixels (RGBA, rows from the top) of `output` for view at w x h.
  readFloat(view, w, h, output) {
    const gl = this.gl, t = this.target(w, h);
    this.draw(view, t.fbo, w, h, output);
    const raw = new Float32Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.FLOAT, raw);
    const out = new Float32Array(w * h * 4);
    for (let y = 0; y < h; ++y) out.set(raw.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
    return out;
  }

  // tonemap.cpp auto_exposure: 0.18 over the log-average luminance, from a copy of at most 320
  // pixels a side (as io/cli/observer_options.cpp rest_exposure); at beta = 0 for 'rest'.
  autoExposure(view, w, h, rest) {
    const s = Math.max(1, Math.floor(Math.max(w, h) / 320));
    const rw = Math.max(1, Math.floor(w / s)), rh = Math.max(1, Math.floor(h / s));
    const v = Object.assign({}, view, rest ? {beta: [0, 0, 0]} : {});
    const px = this.readFloat(v, rw, rh, 1);
    let sum = 0, count = 0;
    for (let i = 1; i < px.length; i += 4)
      if (px[i] > 0 && isFinite(px[i])) { sum += Math.log(px[i]); ++count; }
    return count ? 0.18 / Math.exp(sum / count) : 1;
  }
}

