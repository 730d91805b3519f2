#include "planning/tsplib.h"

#include <cmath>
#include <sstream>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::plan {

namespace {

// TSPLIB's own rounding: nint(x) = (int)(x + 0.5).
double Nint(double x) { return std::floor(x + 0.5); }

// Latitude or longitude in radians from TSPLIB's DDD.MM (degrees, minutes).
double GeoRadians(double x) {
  constexpr double kPi = 3.141592;  // the value the TSPLIB definition uses
  const double degrees = std::trunc(x);
  const double minutes = x - degrees;
  return kPi * (degrees + 5.0 * minutes / 3.0) / 180.0;
}

double GeoDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  constexpr double kRadius = 6378.388;
  const double lat_a = GeoRadians(a.x()), lon_a = GeoRadians(a.y());
  const double lat_b = GeoRadians(b.x()), lon_b = GeoRadians(b.y());
  const double q1 = std::cos(lon_a - lon_b), q2 = std::cos(lat_a - lat_b),
               q3 = std::cos(lat_a + lat_b);
  return std::trunc(kRadius * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0);
}

struct Reader {
  std::string path;
  std::vector<io::TextLine> lines;
  std::size_t next = 0;

  [[noreturn]] void Fail(int line, const std::string& message) const {
    throw InputError(path + ":" + std::to_string(line) + ": " + message);
  }
};

// Fills the matrix from EDGE_WEIGHT_SECTION numbers in the given format.
void FillExplicit(Reader& r, const std::string& format, int n, Eigen::MatrixXd& m,
                  int section_line) {
  std::vector<double> values;
  while (r.next < r.lines.size()) {
    const std::string_view text = io::Trim(r.lines[r.next].text);
    if (text == "EOF" || (!text.empty() && std::isalpha(static_cast<unsigned char>(text[0]))))
      break;
    for (const std::string_view field : io::SplitFields(text, ' ')) {
      const auto v = io::ParseDouble(field);
      if (!v || !std::isfinite(*v)) {
        std::string message(field);
        message += " is not a number";
        r.Fail(r.lines[r.next].number, message);
      }
      values.push_back(*v);
    }
    ++r.next;
  }
  std::size_t k = 0;
  auto take = [&]() {
    if (k >= values.size())
      r.Fail(section_line, "EDGE_WEIGHT_SECTION holds too few numbers for " + format);
    return values[k++];
  };
  m.setZero(n, n);
  for (int i = 0; i < n; ++i) {
    if (format == "FULL_MATRIX") {
      for (int j = 0; j < n; ++j) m(i, j) = take();
    } else if (format == "UPPER_ROW" || format == "UPPER_DIAG_ROW") {
      for (int j = format == "UPPER_ROW" ? i + 1 : i; j < n; ++j) m(i, j) = m(j, i) = take();
    } else if (format == "LOWER_ROW" || format == "LOWER_DIAG_ROW") {
      const int end = format == "LOWER_ROW" ? i : i + 1;
      for (int j = 0; j < end; ++j) m(i, j) = m(j, i) = take();
    } else {
      r.Fail(section_line, "EDGE_WEIGHT_FORMAT '" + format + "' is not supported");
    }
  }
  if (k != values.size())
    r.Fail(section_line, "EDGE_WEIGHT_SECTION holds more numbers than " + format + " needs");
}

}  // namespace

TsplibProblem ReadTsplib(const std::string& path) {
  Reader r{path, {}, 0};
  const std::string content = io::ReadTextFile(path);
  r.lines = io::SplitLines(content);
  TsplibProblem problem;
  int n = 0;
  std::string format;
  std::vector<Eigen::Vector2d> coords;
  bool have_weights = false;
  while (r.next < r.lines.size()) {
    const io::TextLine& line = r.lines[r.next++];
    const std::string_view text = io::Trim(line.text);
    if (text.empty()) continue;
    if (text == "EOF") break;
    const std::size_t colon = text.find(':');
    const std::string key(io::Trim(text.substr(0, colon)));
    const std::string value(colon == std::string_view::npos ? ""
                                                            : io::Trim(text.substr(colon + 1)));
    if (key == "NAME") {
      problem.name = value;
    } else if (key == "TYPE") {
      if (value != "TSP") r.Fail(line.number, "TYPE '" + value + "' is not supported (only TSP)");
    } else if (key == "DIMENSION") {
      const auto d = io::ParseInt64(value);
      if (!d || *d < 1 || *d > 100000)
        r.Fail(line.number, "DIMENSION '" + value + "' is not a node count");
      n = static_cast<int>(*d);
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (value != "EUC_2D" && value != "CEIL_2D" && value != "GEO" && value != "EXPLICIT") {
        r.Fail(line.number, "EDGE_WEIGHT_TYPE '" + value +
                                "' is not supported (EUC_2D, CEIL_2D, GEO, EXPLICIT)");
      }
      problem.edge_weight_type = value;
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      format = value;
    } else if (key == "NODE_COORD_SECTION") {
      if (n == 0) r.Fail(line.number, "NODE_COORD_SECTION before DIMENSION");
      coords.assign(n, Eigen::Vector2d::Zero());
      std::vector<bool> seen(n, false);
      for (int i = 0; i < n; ++i) {
        if (r.next >= r.lines.size())
          r.Fail(line.number, "NODE_COORD_SECTION ends after " + std::to_string(i) + " of " +
                                  std::to_string(n) + " nodes");
        const io::TextLine& row = r.lines[r.next++];
        const auto fields = io::SplitFields(io::Trim(row.text), ' ');
        if (fields.size() < 3) r.Fail(row.number, "expected 'node x y'");
        const auto id = io::ParseInt64(fields[0]);
        const double x = io::ParseDouble(fields[1]).value_or(NAN);
        const double y = io::ParseDouble(fields[2]).value_or(NAN);
        if (!id || !std::isfinite(x) || !std::isfinite(y))
          r.Fail(row.number, "expected 'node x y'");
        if (*id < 1 || *id > n || seen[*id - 1]) {
          r.Fail(row.number, "node number " + std::to_string(*id) + " is out of range or repeated");
        }
        seen[*id - 1] = true;
        coords[*id - 1] = {x, y};
      }
    } else if (key == "EDGE_WEIGHT_SECTION") {
      if (n == 0) r.Fail(line.number, "EDGE_WEIGHT_SECTION before DIMENSION");
      FillExplicit(r, format.empty() ? "FULL_MATRIX" : format, n, problem.distances, line.number);
      have_weights = true;
    } else if (key == "COMMENT" || key == "DISPLAY_DATA_TYPE" || key == "OPTIMUM" ||
               key == "NODE_COORD_TYPE") {
      continue;
    } else {
      r.Fail(line.number, "unknown keyword '" + key + "'");
    }
  }
  if (n == 0) throw InputError(path + ": no DIMENSION");
  if (problem.edge_weight_type.empty()) throw InputError(path + ": no EDGE_WEIGHT_TYPE");
  if (problem.edge_weight_type == "EXPLICIT") {
    if (!have_weights) throw InputError(path + ": EXPLICIT weights but no EDGE_WEIGHT_SECTION");
    return problem;
  }
  if (coords.empty()) throw InputError(path + ": no NODE_COORD_SECTION");
  problem.distances.resize(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double e = (coords[i] - coords[j]).norm();
      problem.distances(i, j) = i == j                                 ? 0
                                : problem.edge_weight_type == "EUC_2D" ? Nint(e)
                                : problem.edge_weight_type == "CEIL_2D"
                                    ? std::ceil(e)
                                    : GeoDistance(coords[i], coords[j]);
    }
  }
  return problem;
}

void WriteTsplibTour(const std::string& path, const std::string& name, const std::vector<int>& tour,
                     double length) {
  std::ofstream out = io::OpenForWriting(path);
  out << "NAME : " << name << ".tour\nTYPE : TOUR\nCOMMENT : length " << io::FormatDouble(length)
      << " (flue)\nDIMENSION : " << tour.size() << "\nTOUR_SECTION\n";
  for (const int node : tour) out << node + 1 << "\n";
  out << "-1\nEOF\n";
  io::CloseChecked(out, path);
}

}  // namespace flue::plan
