// Reading and writing reference CSV files (format: reference_points.hpp).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "reference_points.hpp"

namespace relrad {

namespace {

const char* const fixed_columns[] = {"surface", "x_m", "y_m",       "z_m",    "nx",     "ny",
                                     "nz",      "weight_m2", "edge_m", "rel_se", "lit", "clear_m"};
// Every file has the first base_column_count columns; lit and clear_m (the last two) are optional.
constexpr int base_column_count = 10, all_column_count = 12;
constexpr int edge_column = 8, clear_column = 11;

int fixed_column_count(const ReferenceFile& r) {
  return r.has_surroundings ? all_column_count : base_column_count;
}

// "B<b>", the column of bin b. (Not "B" + to_string(b): gcc 12 warns falsely, -Wrestrict.)
std::string bin_column(int b) { return std::string("B").append(std::to_string(b)); }

[[noreturn]] void fail(const std::string& file, int line, const std::string& message) {
  throw ReferenceError(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                       message);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

// The whole of text as a finite double, or false.
bool to_number(const std::string& text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  const char* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

// "key: value" parts of one comment line; a line of several is split at ", ". Lines that are not
// all such parts (the provenance) give none.
std::vector<std::pair<std::string, std::string>> key_values(const std::string& comment) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& part : split(comment, ',')) {
    const std::string p = trim(part);
    const auto colon = p.find(": ");
    if (colon == std::string::npos || colon == 0) return {};
    const std::string key = p.substr(0, colon);
    if (key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      return {};
    out.emplace_back(key, trim(p.substr(colon + 2)));
  }
  return out;
}

void read_header_values(ReferenceFile& r, int column_line) {
  const std::string bins_text = r.value("bins");
  double bins = 0.0;
  if (bins_text.empty()) fail(r.file, column_line, "the header has no \"# bins: B\" line");
  if (!to_number(bins_text, bins) || bins < 1 || bins != std::floor(bins))
    fail(r.file, r.line_of("bins"), "bins must be a whole number >= 1, got \"" + bins_text + "\"");
  const int edges_line = r.line_of("bin_edges_nm");
  std::istringstream edges(r.value("bin_edges_nm"));
  for (std::string e; edges >> e;) {
    double x = 0.0;
    if (!to_number(e, x) || x <= 0.0 || (!r.bin_edges_nm.empty() && x <= r.bin_edges_nm.back()))
      fail(r.file, edges_line, "bin_edges_nm must be increasing positive numbers, got \"" + e + "\"");
    r.bin_edges_nm.push_back(x);
  }
  if (static_cast<int>(r.bin_edges_nm.size()) != static_cast<int>(bins) + 1)
    fail(r.file, edges_line ? edges_line : column_line, "bin_edges_nm has " + std::to_string(r.bin_edges_nm.size()) +
                        " edges; bins: " + bins_text + " needs " +
                        std::to_string(static_cast<int>(bins) + 1));
  const std::string noise = r.value("noise_rel_l2");
  if (!noise.empty() && (!to_number(noise, r.noise_rel_l2) || r.noise_rel_l2 < 0.0))
    fail(r.file, r.line_of("noise_rel_l2"),
         "noise_rel_l2 must be a number >= 0, got \"" + noise + "\"");
}

void check_columns(ReferenceFile& r, const std::string& line, int number) {
  const std::vector<std::string> got = split(line, ',');
  r.has_surroundings = got.size() > base_column_count && trim(got[base_column_count]) == "lit";
  std::vector<std::string> want(fixed_columns, fixed_columns + fixed_column_count(r));
  for (int b = 0; b < r.bins(); ++b) want.push_back(bin_column(b));
  for (std::size_t i = 0; i < want.size(); ++i)
    if (i >= got.size() || trim(got[i]) != want[i])
      fail(r.file, number, "expected column " + std::to_string(i + 1) + " \"" + want[i] +
                               "\", got " + (i < got.size() ? "\"" + got[i] + "\"" : "none"));
  if (got.size() != want.size())
    fail(r.file, number, "expected " + std::to_string(want.size()) + " columns for " +
                             std::to_string(r.bins()) + " bins, got " + std::to_string(got.size()));
}

ReferencePoint parse_row(const ReferenceFile& r, const std::string& line, int number) {
  const std::vector<std::string> f = split(line, ',');
  const int fixed = fixed_column_count(r);
  const std::size_t want = fixed + r.bins();
  if (f.size() != want)
    fail(r.file, number, "expected " + std::to_string(want) + " fields, got " +
                             std::to_string(f.size()));
  std::vector<double> x(want, 0.0);
  for (std::size_t i = 1; i < want; ++i) {
    // edge_m of a closed surface (a book, a box: no boundary edge) is "inf", and so is clear_m
    // of a point with no other surface.
    if ((i == edge_column || (i == clear_column && r.has_surroundings)) && trim(f[i]) == "inf") {
      x[i] = std::numeric_limits<double>::infinity();
      continue;
    }
    if (!to_number(f[i], x[i]))
      fail(r.file, number, "field " + std::to_string(i + 1) + " (" +
                               (static_cast<int>(i) < fixed ? std::string(fixed_columns[i])
                                                            : bin_column(static_cast<int>(i) - fixed)) +
                               ") is not a finite number: \"" + f[i] + "\"");
  }
  ReferencePoint p;
  p.surface = trim(f[0]);
  p.line = number;
  p.position = {x[1], x[2], x[3]};
  p.normal = {x[4], x[5], x[6]};
  p.weight_m2 = x[7], p.edge_m = x[8], p.rel_se = x[9];
  if (r.has_surroundings) p.lit = x[clear_column - 1], p.clear_m = x[clear_column];
  p.reflected = Eigen::Map<const Eigen::VectorXd>(x.data() + fixed, r.bins());
  if (p.surface.empty()) fail(r.file, number, "empty surface name");
  if (std::abs(p.normal.norm() - 1.0) > 1e-3)
    fail(r.file, number, "the normal is not a unit vector (length " +
                             std::to_string(p.normal.norm()) + ")");
  p.normal.normalize();
  if (!(p.weight_m2 > 0.0)) fail(r.file, number, "weight_m2 must be > 0");
  if (p.edge_m < 0.0 || p.rel_se < 0.0) fail(r.file, number, "edge_m and rel_se must be >= 0");
  if (r.has_surroundings && !(p.lit >= 0.0 && p.lit <= 1.0 && p.clear_m >= 0.0))
    fail(r.file, number, "lit must be in [0, 1] and clear_m >= 0");
  if (p.reflected.minCoeff() < 0.0) fail(r.file, number, "a reflected radiosity is negative");
  return p;
}

}  // namespace

Eigen::VectorXd ReferenceFile::bin_widths() const {
  Eigen::VectorXd w(bins());
  for (int b = 0; b < bins(); ++b) w[b] = bin_edges_nm[b + 1] - bin_edges_nm[b];
  return w;
}

std::string ReferenceFile::value(const std::string& key) const {
  for (const HeaderEntry& h : header)
    if (h.key == key) return h.value;
  return "";
}

int ReferenceFile::line_of(const std::string& key) const {
  for (const HeaderEntry& h : header)
    if (h.key == key) return h.line;
  return 0;
}

ReferenceFile parse_reference(std::istream& in, const std::string& name) {
  ReferenceFile r;
  r.file = name;
  std::string line;
  int number = 0;
  bool columns_seen = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    if (line[0] == '#') {
      if (columns_seen) continue;  // a comment among the rows: skipped
      const std::string c = trim(line.substr(1));
      r.comments.push_back(c);
      for (auto& [k, v] : key_values(c)) r.header.push_back({k, v, number});
    } else if (!columns_seen) {
      read_header_values(r, number);
      check_columns(r, line, number);
      columns_seen = true;
    } else {
      r.points.push_back(parse_row(r, line, number));
    }
  }
  if (in.bad()) fail(name, number, "read error");
  if (!columns_seen) fail(name, number, "no column line (\"surface,x_m,...\") found");
  if (r.points.empty()) fail(name, number, "no points");
  const std::string declared = r.value("points");
  double n = 0.0;
  if (!declared.empty() && (!to_number(declared, n) || n != static_cast<double>(r.points.size())))
    fail(name, r.line_of("points"), "the header says points: " + declared + " but the file has " +
                           std::to_string(r.points.size()) + " rows (truncated?)");
  return r;
}

ReferenceFile read_reference(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) fail(file.string(), 0, "cannot open reference file");
  return parse_reference(in, file.string());
}

void write_reference(const std::filesystem::path& file, const ReferenceFile& r) {
  std::ofstream out(file);
  for (const std::string& c : r.comments) out << "# " << c << '\n';
  for (int i = 0; i < fixed_column_count(r); ++i) out << (i ? "," : "") << fixed_columns[i];
  for (int b = 0; b < r.bins(); ++b) out << ",B" << b;
  out << '\n';
  out.precision(9);
  for (const ReferencePoint& p : r.points) {
    out << p.surface;
    for (double x : {p.position.x(), p.position.y(), p.position.z(), p.normal.x(), p.normal.y(),
                     p.normal.z(), p.weight_m2, p.edge_m, p.rel_se})
      out << ',' << x;
    if (r.has_surroundings) out << ',' << p.lit << ',' << p.clear_m;
    for (double x : p.reflected) out << ',' << x;
    out << '\n';
  }
  if (!out.flush()) throw std::runtime_error(file.string() + ": cannot write");
}

void check_grid(const ReferenceFile& r, const WavelengthGrid& grid) {
  auto grid_text = [](std::size_t bins, double lo, double hi) {
    char text[96];
    std::snprintf(text, sizeof text, "%zu bins on %.6g-%.6g nm", bins, lo, hi);
    return std::string(text);
  };
  const std::vector<double>& e = grid.edges_nm();
  const std::string what = r.file + ": the reference's " +
                           grid_text(r.bins(), r.bin_edges_nm.front(), r.bin_edges_nm.back()) +
                           " are not the solution's " +
                           grid_text(grid.bins(), e.front(), e.back());
  if (r.bins() != grid.bins()) throw ReferenceError(what + ": wrong scene?");
  for (int i = 0; i <= grid.bins(); ++i)
    if (std::abs(r.bin_edges_nm[i] - e[i]) > 1e-4 * e[i]) {
      char edge[96];
      std::snprintf(edge, sizeof edge, ": edge %d is %.9g nm, not %.9g (wrong scene?)", i,
                    r.bin_edges_nm[i], e[i]);
      throw ReferenceError(what + edge);
    }
}

void write_point_values(const std::filesystem::path& file, const ReferenceFile& r,
                        const PointValues& v) {
  const Eigen::VectorXd w = r.bin_widths();
  std::ofstream out(file);
  out << "# per point: bin sums sum_b width_b B_b (W m^-2) of the reference (" << r.file
      << ") and of the solution's element value and vertex reconstruction (view); found_by: 0 the short ray, 1 "
         "the longer ray, 2 the nearest face, 3 the same after a ray hit another surface; "
         "distance_m: point to where it was evaluated\n"
      << "line,surface,x_m,y_m,z_m,edge_m,rel_se,face,reference_w_m2,element_w_m2,view_w_m2,"
         "element_ratio,view_ratio,found_by,distance_m\n";
  out.precision(7);
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const ReferencePoint& p = r.points[k];
    const double ref = p.reflected.dot(w);
    const double el = v.element.row(k).dot(w), vw = v.view.row(k).dot(w);
    out << p.line << ',' << p.surface << ',' << p.position.x() << ',' << p.position.y() << ','
        << p.position.z() << ',' << p.edge_m << ',' << p.rel_se << ',' << v.face[k] << ',' << ref
        << ',' << el << ',' << vw << ',' << el / ref << ',' << vw / ref << ',' << v.found_by[k] << ','
        << v.distance_m[k] << '\n';
  }
  if (!out.flush()) throw std::runtime_error(file.string() + ": cannot write");
}

}  // namespace relrad
