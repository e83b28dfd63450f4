// Spectrum evaluation and exact / adaptive integration. The sRGB fit lives in srgb_fit.cpp.
#include "radiosity/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace relrad {

namespace {

// CODATA 2018 exact SI constants.
constexpr double planck_h = 6.62607015e-34;   // J s
constexpr double light_c = 299792458.0;       // m / s
constexpr double boltzmann_k = 1.380649e-23;  // J / K
// hc / k_B in nm K: x = second_radiation_nm_k / (lambda_nm T) is the Planck exponent.
constexpr double second_radiation_nm_k = planck_h * light_c / boltzmann_k * 1e9;
// x of the peak of Planck's law per wavelength: root of x = 5 (1 - e^-x).
constexpr double wien_x = 4.965114231744276303698759131322893944;

/// Jakob-Hanika sigmoid S(x) = 1/2 + x / (2 sqrt(1 + x^2)), range (0, 1).
double sigmoid(double x) {
  if (std::isinf(x)) return x > 0 ? 1.0 : 0.0;
  return 0.5 + x / (2.0 * std::sqrt(1.0 + x * x));
}

// Gauss-Kronrod 7/15 on [-1, 1] (QUADPACK qk15): Kronrod abscissae, Kronrod weights and the
// Gauss weights of the odd-indexed abscissae.
constexpr double gk_x[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr double gk_wk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double gk_wg[4] = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

/// One Gauss-Kronrod panel: returns the K15 estimate and sets err = |K15 - G7|.
template <class F>
double gk15(const F& f, double a, double b, double& err) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(c);
  double k = gk_wk[7] * fc, g = gk_wg[3] * fc;
  for (int i = 0; i < 7; ++i) {
    const double s = f(c - h * gk_x[i]) + f(c + h * gk_x[i]);
    k += gk_wk[i] * s;
    if (i % 2 == 1) g += gk_wg[i / 2] * s;
  }
  err = std::abs(k - g) * h;
  return k * h;
}

template <class F>
double gk_refine(const F& f, double a, double b, double estimate, double err, double tol,
                 int depth) {
  if (err <= tol || depth >= 40) return estimate;
  const double m = 0.5 * (a + b);
  double el = 0.0, er = 0.0;
  const double l = gk15(f, a, m, el), r = gk15(f, m, b, er);
  return gk_refine(f, a, m, l, el, 0.5 * tol, depth + 1) +
         gk_refine(f, m, b, r, er, 0.5 * tol, depth + 1);
}

/// Adaptive Gauss-Kronrod over [a, b], started from `panels` equal panels so that features
/// narrower than the whole range are not missed; relative tolerance rel_tol of the total.
template <class F>
double integrate_adaptive(const F& f, double a, double b, double rel_tol, int panels = 16) {
  std::vector<double> est(panels), err(panels);
  double total = 0.0;
  const double h = (b - a) / panels;
  for (int i = 0; i < panels; ++i) {
    est[i] = gk15(f, a + i * h, a + (i + 1) * h, err[i]);
    total += std::abs(est[i]);
  }
  double sum = 0.0;
  const double tol = rel_tol * total / panels;
  for (int i = 0; i < panels; ++i)
    sum += gk_refine(f, a + i * h, a + (i + 1) * h, est[i], err[i], tol, 0);
  return sum;
}

/// P(x) = integral_0^x u^3 / (e^u - 1) du for 0 <= x < 1: Bernoulli series of u / (e^u - 1).
double planck_p_small(double x) {
  // Coefficients of u^j in u / (e^u - 1): 1, -1/2, then B_2k / (2k)! for k = 1..10.
  static constexpr double even[10] = {1.0 / 12,
                                      -1.0 / 720,
                                      1.0 / 30240,
                                      -1.0 / 1209600,
                                      1.0 / 47900160,
                                      -691.0 / 1307674368000.0,
                                      1.0 / 74724249600.0,
                                      -3617.0 / 10670622842880000.0,
                                      43867.0 / 5109094217170944000.0,
                                      -174611.0 / 802857662698291200000.0};
  const double x2 = x * x, x3 = x2 * x;
  double sum = x3 / 3.0 - x3 * x / 8.0, p = x3;
  for (int k = 0; k < 10; ++k) {
    p *= x2;
    sum += even[k] * p / (2 * k + 5);
  }
  return sum;
}

/// Q(x) = integral_x^inf u^3 / (e^u - 1) du for x >= 1: sum over n of the exact integral of
/// u^3 e^-nu; the terms fall like e^-nx, so ~40 terms reach double precision at x = 1.
double planck_q_large(double x) {
  double sum = 0.0;
  for (int n = 1; n <= 200; ++n) {
    const double dn = n;
    const double term = std::exp(-dn * x) * (x * x * x / dn + 3 * x * x / (dn * dn) +
                                             6 * x / (dn * dn * dn) + 6 / (dn * dn * dn * dn));
    sum += term;
    if (term <= 1e-18 * sum) break;
  }
  return sum;
}

constexpr double planck_p_total =
    std::numbers::pi * std::numbers::pi * std::numbers::pi * std::numbers::pi / 15.0;

/// integral_{x_a}^{x_b} u^3/(e^u - 1) du for 0 <= x_a <= x_b, using whichever of P or its
/// complement Q avoids cancellation.
double planck_u_integral(double xa, double xb) {
  if (xa >= 1.0) return planck_q_large(xa) - planck_q_large(xb);
  if (xb < 1.0) return planck_p_small(xb) - planck_p_small(xa);
  return (planck_p_total - planck_q_large(xb)) - planck_p_small(xa);
}

/// Integral of Planck's law over [lo, hi] nm, in W m^-2 sr^-1 (lo < hi, lo > 0).
double planck_integral(double lo, double hi, double temperature_k) {
  if (temperature_k <= 0.0 || hi <= 0.0) return 0.0;
  lo = std::max(lo, 0.0);
  // A narrow interval loses relative precision in the difference of two series values
  // (error ~ 1e-16 / relative width); there the integrand is smooth enough for one panel.
  if (lo > 0.0 && (hi - lo) < 1e-4 * lo) {
    double err = 0.0;
    return gk15([&](double l) { return planck_radiance(l, temperature_k); }, lo, hi, err);
  }
  const double xa = second_radiation_nm_k / (hi * temperature_k);
  const double xb = lo > 0.0 ? second_radiation_nm_k / (lo * temperature_k)
                             : std::numeric_limits<double>::infinity();
  const double kt = boltzmann_k * temperature_k;
  // lambda = hc / (x kT): integral B dlambda = 2 (kT)^4 / (h^3 c^2) * integral u^3/(e^u-1) du.
  const double factor =
      2.0 * kt * kt * kt * kt / (planck_h * planck_h * planck_h * light_c * light_c);
  return factor * (std::isinf(xb) ? planck_q_large(xa) : planck_u_integral(xa, xb));
}

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

}  // namespace

const char* to_string(Extension e) {
  switch (e) {
    case Extension::Clamp:
      return "clamp";
    case Extension::Zero:
      return "zero";
    case Extension::Error:
      return "error";
  }
  return "?";
}

double planck_radiance(double wavelength_nm, double temperature_k) {
  if (wavelength_nm <= 0.0 || temperature_k <= 0.0) return 0.0;
  const double l = wavelength_nm * 1e-9;  // m
  const double x = second_radiation_nm_k / (wavelength_nm * temperature_k);
  // Per metre of wavelength, then 1e-9 m per nm.
  return 2.0 * planck_h * light_c * light_c / (l * l * l * l * l) / std::expm1(x) * 1e-9;
}

Spectrum Spectrum::uniform(double value) {
  Spectrum s;
  s.m_kind = Kind::Uniform;
  s.m_value = value;
  return s;
}

Spectrum Spectrum::tabulated(std::vector<double> wavelengths_nm, std::vector<double> values,
                             Extension extension) {
  if (wavelengths_nm.empty() || wavelengths_nm.size() != values.size())
    throw std::invalid_argument(
        "tabulated spectrum: need as many values as wavelengths, at least one");
  for (size_t i = 1; i < wavelengths_nm.size(); ++i)
    if (!(wavelengths_nm[i] > wavelengths_nm[i - 1]))
      throw std::invalid_argument("tabulated spectrum: wavelengths must be strictly increasing");
  Spectrum s;
  s.m_kind = Kind::Tabulated;
  s.m_extension = extension;
  s.m_nm = std::move(wavelengths_nm);
  s.m_values = std::move(values);
  return s;
}

Spectrum Spectrum::blackbody(double temperature_k, double scale) {
  if (!(temperature_k > 0.0)) throw std::invalid_argument("blackbody: temperature must be > 0 K");
  Spectrum s;
  s.m_kind = Kind::Blackbody;
  s.m_temperature_k = temperature_k;
  s.m_scale = scale;
  return s;
}

double Spectrum::operator()(double wavelength_nm) const {
  switch (m_kind) {
    case Kind::Uniform:
      return m_value;
    case Kind::Blackbody:
      return m_scale * planck_radiance(wavelength_nm, m_temperature_k);
    case Kind::Tabulated: {
      // Extension::Error behaves like Clamp: io rejects scenes that would need it.
      if (wavelength_nm < m_nm.front() || wavelength_nm > m_nm.back()) {
        if (m_extension == Extension::Zero) return 0.0;
        return wavelength_nm < m_nm.front() ? m_values.front() : m_values.back();
      }
      const auto it = std::upper_bound(m_nm.begin(), m_nm.end(), wavelength_nm);
      if (it == m_nm.end()) return m_values.back();
      const size_t i = static_cast<size_t>(it - m_nm.begin()) - 1;
      const double f = (wavelength_nm - m_nm[i]) / (m_nm[i + 1] - m_nm[i]);
      return m_values[i] + f * (m_values[i + 1] - m_values[i]);
    }
    case Kind::Srgb: {
      if (wavelength_nm < 360.0 || wavelength_nm > 830.0) {
        if (m_extension == Extension::Zero) return 0.0;
        wavelength_nm = std::clamp(wavelength_nm, 360.0, 830.0);
      }
      if (m_rgb[0] == m_rgb[1] && m_rgb[1] == m_rgb[2]) return m_scale * m_rgb[0];
      const double t = (wavelength_nm - 360.0) / 470.0;
      return m_scale * sigmoid((m_coeff[0] * t + m_coeff[1]) * t + m_coeff[2]);
    }
  }
  return 0.0;
}

double Spectrum::integral(double lo_nm, double hi_nm) const {
  if (lo_nm == hi_nm) return 0.0;
  if (lo_nm > hi_nm) return -integral(hi_nm, lo_nm);
  switch (m_kind) {
    case Kind::Uniform:
      return m_value * (hi_nm - lo_nm);
    case Kind::Blackbody:
      return m_scale * planck_integral(lo_nm, hi_nm, m_temperature_k);
    case Kind::Tabulated:
    case Kind::Srgb:
      break;
  }
  // Tabulated and sRGB: the part outside the data is the extension, constant or zero.
  const double d0 = data_min_nm(), d1 = data_max_nm();
  double sum = 0.0;
  if (m_extension != Extension::Zero) {
    if (lo_nm < d0) sum += (*this)(d0) * (std::min(hi_nm, d0) - lo_nm);
    if (hi_nm > d1) sum += (*this)(d1) * (hi_nm - std::max(lo_nm, d1));
  }
  const double a = std::max(lo_nm, d0), b = std::min(hi_nm, d1);
  if (a >= b) return sum;
  if (m_kind == Kind::Srgb)
    return sum + integrate_adaptive([this](double l) { return (*this)(l); }, a, b, 1e-12);
  // Piecewise linear: trapezoids between the samples, exact.
  size_t i = static_cast<size_t>(std::upper_bound(m_nm.begin(), m_nm.end(), a) - m_nm.begin()) - 1;
  double x = a, fx = (*this)(a);
  while (x < b) {
    const double xn = std::min(b, m_nm[i + 1]);
    const double fn = xn == m_nm[i + 1] ? m_values[i + 1] : (*this)(xn);
    sum += 0.5 * (fx + fn) * (xn - x);
    x = xn;
    fx = fn;
    ++i;
  }
  return sum;
}

double Spectrum::average(double lo_nm, double hi_nm) const {
  if (lo_nm == hi_nm) return (*this)(lo_nm);
  return integral(lo_nm, hi_nm) / (hi_nm - lo_nm);
}

bool Spectrum::analytic() const { return m_kind == Kind::Uniform || m_kind == Kind::Blackbody; }

double Spectrum::data_min_nm() const {
  if (m_kind == Kind::Tabulated) return m_nm.front();
  if (m_kind == Kind::Srgb) return 360.0;
  return -std::numeric_limits<double>::infinity();
}

double Spectrum::data_max_nm() const {
  if (m_kind == Kind::Tabulated) return m_nm.back();
  if (m_kind == Kind::Srgb) return 830.0;
  return std::numeric_limits<double>::infinity();
}

namespace {

/// Smallest and largest value of an sRGB spectrum over its data 360-830 nm: S is monotone, so
/// the extremes of the quadratic on t in [0, 1] (the ends or the vertex) give them.
/// Peak of Planck's law per wavelength (Wien's displacement), W m^-2 sr^-1 nm^-1; the
/// infimum over (0, inf) is 0, approached at both ends.
double planck_peak(double temperature_k) {
  return planck_radiance(second_radiation_nm_k / (wien_x * temperature_k), temperature_k);
}

std::pair<double, double> srgb_extremes(const Spectrum& s) {
  const auto& c = s.coefficients();
  const double vertex_t = c[0] != 0.0 ? std::clamp(-c[1] / (2.0 * c[0]), 0.0, 1.0) : 0.0;
  const double v[3] = {s(360.0), s(830.0), s(360.0 + 470.0 * vertex_t)};
  return {std::min({v[0], v[1], v[2]}), std::max({v[0], v[1], v[2]})};
}

}  // namespace

double Spectrum::min_value() const {
  switch (m_kind) {
    case Kind::Uniform:
      return m_value;
    case Kind::Tabulated:
      return *std::min_element(m_values.begin(), m_values.end());
    case Kind::Blackbody:
      return std::min(0.0, m_scale * planck_peak(m_temperature_k));
    case Kind::Srgb:
      return srgb_extremes(*this).first;
  }
  return 0.0;
}

double Spectrum::max_value() const {
  switch (m_kind) {
    case Kind::Uniform:
      return m_value;
    case Kind::Tabulated:
      return *std::max_element(m_values.begin(), m_values.end());
    case Kind::Blackbody:
      return std::max(0.0, m_scale * planck_peak(m_temperature_k));
    case Kind::Srgb:
      return srgb_extremes(*this).second;
  }
  return 0.0;
}

Spectrum Spectrum::scaled(double factor) const {
  Spectrum s = *this;
  switch (m_kind) {
    case Kind::Uniform:
      s.m_value *= factor;
      break;
    case Kind::Tabulated:
      for (double& v : s.m_values) v *= factor;
      break;
    case Kind::Blackbody:
    case Kind::Srgb:
      s.m_scale *= factor;
      break;
  }
  return s;
}

std::string Spectrum::describe() const {
  const std::string ext = std::string(", extend=") + to_string(m_extension);
  switch (m_kind) {
    case Kind::Uniform:
      return format("uniform %g (analytic)", m_value);
    case Kind::Blackbody:
      return format("blackbody %g K x %g (analytic)", m_temperature_k, m_scale);
    case Kind::Tabulated:
      return format("tabulated %g-%g nm, %g samples", m_nm.front(), m_nm.back(),
                    static_cast<double>(m_nm.size())) +
             ext;
    case Kind::Srgb:
      return format("srgb (%g, %g, %g)", m_rgb[0], m_rgb[1], m_rgb[2]) +
             format(" sigmoid [%.9g, %.9g, %.9g]", m_coeff[0], m_coeff[1], m_coeff[2]) +
             format(" x %g, 360-830 nm", m_scale) + ext;
  }
  return "?";
}

}  // namespace relrad
