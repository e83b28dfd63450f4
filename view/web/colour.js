// relrad web viewer: the colour math of `relrad view` in GLSL ES 3.0, shared by the viewer's
// full-screen pass (viewer.js) and the colour check page (colour_check.html), so that the test
// of the colour math tests the very code the viewer runs. C++ counterparts are named in comments
// (view/observed_radiance.cpp, view/emission_xyz_table.cpp, view/tonemap.cpp).
'use strict';

/* exported RELRAD_COLOUR_GLSL, RELRAD_MODES */

// Spectral law of each mode: L'(l') = D^-p L(l' / D^s) (view/view_mode.hpp).
const RELRAD_MODES = {
  full: {p: 5, shift: true},
  geometry: {p: 0, shift: false},
  doppler: {p: 0, shift: true},
  searchlight: {p: 4, shift: false},
  chang1996: {p: 1, shift: true},
};

const RELRAD_COLOUR_GLSL = `
// Textures (see viewer.js, uploadScene):
//   u_cie      RGBA32F 471 x 3 at l = 360 + i nm: row 0 the running integral C(l) of the CMFs
//              from 360 nm, row 1 the CMFs (cie.hpp: cie_cumulative, cie_xyz_bar), row 2 the
//              integral from l to 830 nm
//   u_edges    R32F: bin edges, nm, edge i at texel i (rows of u_tex_width)
//   u_radiance RGBA32F: vertex v's bins 4j..4j+3 at texel v * u_groups + j (row-major, width
//              u_tex_width), W m^-2 sr^-1 nm^-1
//   u_emission RGBA32F width u_tex_width: emitters' G(D) tables, node n at texel n
//   u_materials RGBA32F materials x 2: (emits, first node, nodes, ln D of node 0),
//              (ln D step, G(1).xyz)
uniform highp sampler2D u_cie;
uniform highp sampler2D u_edges;
uniform highp sampler2D u_radiance;
uniform highp sampler2D u_emission;
uniform highp sampler2D u_materials;
uniform int u_bins;
uniform int u_groups;
uniform int u_tex_width;
uniform int u_spectral_power;  // p of the mode
uniform bool u_shifts;          // whether the mode shifts wavelengths

const float LUMINOUS_EFFICACY = 683.0;

ivec2 texel_of(int index) { return ivec2(index % u_tex_width, index / u_tex_width); }

// The running integral of the piecewise-linear CMFs at l (cie_cumulative), both from 360 nm
// (C, first three) and up to 830 nm (R = C(830) - C, last three), exact within float32: a bin's
// weight C(hi) - C(lo) is read as R(lo) - R(hi) above 600 nm, where C nears its total of ~106 nm
// and float32 would cancel the far-red tail's tiny weights (ybar ~ 1e-4 at 800 nm) away.
struct Cumulative { vec3 c; vec3 r; };
Cumulative cie_cumulative(float nm) {
  if (!(nm > 360.0)) return Cumulative(vec3(0.0), texelFetch(u_cie, ivec2(0, 2), 0).xyz);
  if (nm >= 830.0) return Cumulative(texelFetch(u_cie, ivec2(470, 0), 0).xyz, vec3(0.0));
  int i = min(int(nm - 360.0), 469);
  float f = nm - (360.0 + float(i));
  vec3 b0 = texelFetch(u_cie, ivec2(i, 1), 0).xyz;
  vec3 b1 = texelFetch(u_cie, ivec2(i + 1, 1), 0).xyz;
  vec3 piece = b0 * f + 0.5 * (b1 - b0) * f * f;
  return Cumulative(texelFetch(u_cie, ivec2(i, 0), 0).xyz + piece, texelFetch(u_cie, ivec2(i, 2), 0).xyz - piece);
}
vec3 cie_integral(Cumulative lo, Cumulative hi, float lo_nm) {
  return lo_nm >= 600.0 ? lo.r - hi.r : hi.c - lo.c;
}

// D^-p by repeated multiplication, as the C++ renderer does.
float inverse_power(float d, int p) {
  float x = 1.0;
  for (int i = 0; i < 5; ++i) if (i < p) x *= d;
  return 1.0 / x;
}

vec4 vertex_group(int vertex, int group) {
  return texelFetch(u_radiance, texel_of(vertex * u_groups + group), 0);
}

// The number of bin edges <= nm (binary search of u_edges).
int edges_up_to(float nm) {
  int lo = 0, hi = u_bins + 1;
  while (lo < hi) {
    int mid = (lo + hi) / 2;
    if (texelFetch(u_edges, texel_of(mid), 0).x <= nm) lo = mid + 1; else hi = mid;
  }
  return lo;
}

// XYZ (Y in cd m^-2) of the barycentric mix w.x ra + w.y rb + w.z rc of three vertices'
// binned radiance seen at D: sum_i avg_i 683 D^-p (C(D^s e_i+1) - C(D^s e_i)), exact for
// piecewise-constant spectra (ObservedRadiance::reflected_weights, without its table in D).
// Only the bins whose image reaches into 360-830 nm are summed (one more on each side: their
// weights are exactly 0, so rounding in the search cannot drop light).
vec3 reflected_xyz(ivec3 v, vec3 w, float d) {
  float shift = u_shifts ? d : 1.0;
  int first = max(0, edges_up_to(360.0 / shift) - 2);
  int last = min(u_bins, edges_up_to(830.0 / shift) + 1);
  vec3 sum = vec3(0.0);
  float lo_nm = shift * texelFetch(u_edges, texel_of(first), 0).x;
  Cumulative c_lo = cie_cumulative(lo_nm);
  vec4 r = vec4(0.0);
  for (int bin = first; bin < last; ++bin) {
    int j = bin / 4, l = bin - 4 * j;
    if (bin == first || l == 0)
      r = w.x * vertex_group(v.x, j) + w.y * vertex_group(v.y, j) + w.z * vertex_group(v.z, j);
    float hi_nm = shift * texelFetch(u_edges, texel_of(bin + 1), 0).x;
    Cumulative c_hi = cie_cumulative(hi_nm);
    sum += r[l] * cie_integral(c_lo, c_hi, lo_nm);
    c_lo = c_hi;
    lo_nm = hi_nm;
  }
  return LUMINOUS_EFFICACY * inverse_power(d, u_spectral_power) * sum;
}

// XYZ of material m's exact emission spectrum seen at D: 683 D^-p G(D^s), G from the exported
// table by linear interpolation in ln D (its error is the table's max_error), or G(1) exact.
vec3 emission_xyz(int m, float d) {
  vec4 a = texelFetch(u_materials, ivec2(m, 0), 0);
  if (a.x == 0.0) return vec3(0.0);
  vec4 b = texelFetch(u_materials, ivec2(m, 1), 0);
  vec3 g = b.yzw;
  if (u_shifts) {
    float x = clamp((log(d) - a.w) / b.x, 0.0, a.z - 1.0);
    int i = min(int(x), int(a.z) - 2);
    float t = x - float(i);
    int first = int(a.y);
    g = mix(texelFetch(u_emission, texel_of(first + i), 0).xyz,
            texelFetch(u_emission, texel_of(first + i + 1), 0).xyz, t);
  }
  return LUMINOUS_EFFICACY * inverse_power(d, u_spectral_power) * g;
}

// XYZ -> linear sRGB (D65, IEC 61966-2-1; cie.cpp: xyz_to_linear_srgb).
vec3 xyz_to_linear_srgb(vec3 c) {
  return vec3( 3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z,
              -0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z,
               0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z);
}

// Desaturate toward the grey of equal luminance until no component is negative (tonemap.cpp).
vec3 bring_into_gamut(vec3 rgb) {
  float lowest = min(rgb.r, min(rgb.g, rgb.b));
  if (lowest >= 0.0) return rgb;
  float y = dot(rgb, vec3(0.2126, 0.7152, 0.0722));
  if (y <= 0.0) return vec3(0.0);
  float t = y / (y - lowest);
  return vec3(y) + t * (rgb - vec3(y));
}

// Tone curves: 0 clamp, 1 reinhard, 2 filmic (tonemap.cpp: curve).
vec3 tone_curve(vec3 x, int curve) {
  x = max(x, vec3(0.0));
  if (curve == 1) return x / (1.0 + x);
  if (curve == 2) return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
  return min(x, vec3(1.0));
}

vec3 encode_srgb(vec3 linear) {
  linear = clamp(linear, 0.0, 1.0);
  vec3 lo = 12.92 * linear;
  vec3 hi = 1.055 * pow(linear, vec3(1.0 / 2.4)) - 0.055;
  return mix(hi, lo, vec3(lessThanEqual(linear, vec3(0.0031308))));
}
`;
