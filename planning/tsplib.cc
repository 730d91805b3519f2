#include "planning/tsplib.h"

#include <cmath>
#include <map>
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

double GeoDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  constexpr double kRadius = 6378.388;
  const double lat_a = GeoRadians(a.x()), lon_a = GeoRadians(a.y());
  const double lat_b = GeoRadians(b.x()), lon_b = GeoRadians(b.y());
  const double q1 = std::cos(lon_a - lon_b), q2 = std::cos(lat_a - lat_b),
               q3 = std::cos(lat_a + lat_b);
  return std::trunc(kRadius * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0);
}

// The pseudo-Euclidean distance of the ATT instances (TSPLIB 95, section 2.5).
double AttDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double r = std::sqrt((a - b).head<2>().squaredNorm() / 10.0);
  const double t = Nint(r);
  return t < r ? t + 1 : t;
}

// The distance functions TSPLIB defines on coordinates (XRAY and SPECIAL need
// code the format does not give).
const std::map<std::string, int>& CoordinateTypes() {  // name -> coordinates per node
  static const std::map<std::string, int> types = {{"EUC_2D", 2},  {"EUC_3D", 3}, {"MAN_2D", 2},
                                                   {"MAN_3D", 3},  {"MAX_2D", 2}, {"MAX_3D", 3},
                                                   {"CEIL_2D", 2}, {"GEO", 2},    {"ATT", 2}};
  return types;
}

double Distance(const std::string& type, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = a - b;
  if (type == "EUC_2D" || type == "EUC_3D") return Nint(d.norm());
  if (type == "CEIL_2D") return std::ceil(d.norm());
  if (type == "MAN_2D" || type == "MAN_3D") return Nint(d.cwiseAbs().sum());
  if (type == "MAX_2D" || type == "MAX_3D") return Nint(d.cwiseAbs().maxCoeff());
  if (type == "ATT") return AttDistance(a, b);
  return GeoDistance(a, b);
}

// The specification keywords of TSPLIB 95 (section 1.1) and the data sections
// (section 1.2). Every one is read or skipped; anything else is an error.
const char* const kSpecification[] = {
    "NAME",
    "TYPE",
    "COMMENT",
    "DIMENSION",
    "CAPACITY",
    "EDGE_WEIGHT_TYPE",
    "EDGE_WEIGHT_FORMAT",
    "EDGE_DATA_FORMAT",
    "NODE_COORD_TYPE",
    "DISPLAY_DATA_TYPE",
    "OPTIMUM"};  // OPTIMUM: not in the 1995 text, written by many files
const char* const kSkippedSections[] = {"DEPOT_SECTION",        "DEMAND_SECTION",
                                        "EDGE_DATA_SECTION",    "FIXED_EDGES_SECTION",
                                        "DISPLAY_DATA_SECTION", "TOUR_SECTION"};

template <std::size_t N>
bool IsOneOf(const std::string& key, const char* const (&names)[N]) {
  for (const char* name : names)
    if (key == name) return true;
  return false;
}

struct Reader {
  std::string path;
  std::vector<io::TextLine> lines;
  std::size_t next = 0;

  [[noreturn]] void Fail(int line, const std::string& message) const {
    throw InputError(path + ":" + std::to_string(line) + ": " + message);
  }
  // True when the line ahead is a keyword (data lines hold numbers only).
  bool AtKeyword() const {
    const std::string_view text = io::Trim(lines[next].text);
    return !text.empty() && std::isalpha(static_cast<unsigned char>(text[0]));
  }
};

// A weight or coordinate: finite and small enough that a tour's length over
// kMaxTsplibNodes nodes stays finite (1e308 weights once summed to inf).
double Number(const Reader& r, int line, std::string_view field) {
  const auto v = io::ParseDouble(field);
  if (!v || !std::isfinite(*v)) r.Fail(line, std::string(field) + " is not a number");
  if (std::abs(*v) > kMaxTsplibValue)
    r.Fail(line, std::string(field) + " is beyond +-" + io::FormatDouble(kMaxTsplibValue) +
                     ", the largest weight or coordinate flue reads");
  return *v;
}

// How many numbers an EDGE_WEIGHT_FORMAT takes for n nodes, and the matrix
// entry each fills; the column-wise formats are the row-wise ones transposed,
// which is the same matrix when it is symmetric (TYPE TSP).
std::string RowFormat(const Reader& r, const std::string& format, int line) {
  static const std::map<std::string, std::string> kSame = {
      {"FULL_MATRIX", "FULL_MATRIX"},       {"UPPER_ROW", "UPPER_ROW"},
      {"LOWER_ROW", "LOWER_ROW"},           {"UPPER_DIAG_ROW", "UPPER_DIAG_ROW"},
      {"LOWER_DIAG_ROW", "LOWER_DIAG_ROW"}, {"UPPER_COL", "LOWER_ROW"},
      {"LOWER_COL", "UPPER_ROW"},           {"UPPER_DIAG_COL", "LOWER_DIAG_ROW"},
      {"LOWER_DIAG_COL", "UPPER_DIAG_ROW"}};
  const auto it = kSame.find(format);
  if (it == kSame.end())
    r.Fail(line, "EDGE_WEIGHT_FORMAT '" + format +
                     "' is not supported with EXPLICIT weights (FULL_MATRIX, UPPER_ROW, "
                     "LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW and their _COL forms)");
  return it->second;
}

std::size_t NumbersNeeded(const std::string& row_format, std::size_t n) {
  if (row_format == "FULL_MATRIX") return n * n;
  if (row_format == "UPPER_ROW" || row_format == "LOWER_ROW") return n * (n - 1) / 2;
  return n * (n + 1) / 2;
}

// Fills the matrix from EDGE_WEIGHT_SECTION numbers in the given format. The
// numbers are counted before the n x n matrix is made, so a DIMENSION the file
// cannot back allocates nothing.
void FillExplicit(Reader& r, const std::string& format, int n, Eigen::MatrixXd& m,
                  int section_line) {
  const std::string row_format = RowFormat(r, format, section_line);
  std::vector<double> values;
  while (r.next < r.lines.size() && !r.AtKeyword()) {
    const int number = r.lines[r.next].number;
    for (const std::string_view field : io::SplitFields(io::Trim(r.lines[r.next].text), ' ')) {
      if (field.empty()) continue;
      values.push_back(Number(r, number, field));
      if (values.back() < 0) r.Fail(number, std::string(field) + " is a negative weight");
    }
    ++r.next;
  }
  const std::size_t needed = NumbersNeeded(row_format, static_cast<std::size_t>(n));
  if (values.size() != needed)
    r.Fail(section_line, "EDGE_WEIGHT_SECTION holds " + std::to_string(values.size()) +
                             " numbers: " + (values.size() < needed ? "too few" : "too many") +
                             " numbers for " + format + " over DIMENSION " + std::to_string(n) +
                             ", which needs " + std::to_string(needed));
  std::size_t k = 0;
  m.setZero(n, n);
  for (int i = 0; i < n; ++i) {
    if (row_format == "FULL_MATRIX") {
      for (int j = 0; j < n; ++j) m(i, j) = values[k++];
    } else if (row_format == "UPPER_ROW" || row_format == "UPPER_DIAG_ROW") {
      for (int j = row_format == "UPPER_ROW" ? i + 1 : i; j < n; ++j)
        m(i, j) = m(j, i) = values[k++];
    } else {
      const int end = row_format == "LOWER_ROW" ? i : i + 1;
      for (int j = 0; j < end; ++j) m(i, j) = m(j, i) = values[k++];
    }
  }
}

// NODE_COORD_SECTION: exactly n lines "node x y [z]", every node once.
std::vector<Eigen::Vector3d> ReadCoordinates(Reader& r, int n, int per_node, int section_line) {
  std::vector<Eigen::Vector3d> coords(n, Eigen::Vector3d::Zero());
  std::vector<bool> seen(n, false);
  const std::string expected = per_node == 3 ? "expected 'node x y z'" : "expected 'node x y'";
  for (int i = 0; i < n; ++i) {
    if (r.next >= r.lines.size() || r.AtKeyword())
      r.Fail(section_line, "NODE_COORD_SECTION ends after " + std::to_string(i) + " of " +
                               std::to_string(n) + " nodes");
    const io::TextLine& row = r.lines[r.next++];
    const auto fields = io::SplitFields(io::Trim(row.text), ' ');
    if (fields.empty() || (fields.size() == 1 && fields[0].empty())) {
      --i;  // a blank line
      continue;
    }
    if (fields.size() != static_cast<std::size_t>(1 + per_node)) r.Fail(row.number, expected);
    const auto id = io::ParseInt64(fields[0]);
    if (!id || !io::ParseDouble(fields[1]) || !io::ParseDouble(fields[2]))
      r.Fail(row.number, expected);
    if (*id < 1 || *id > n || seen[*id - 1])
      r.Fail(row.number, "node number " + std::to_string(*id) + " is out of range or repeated");
    seen[*id - 1] = true;
    for (int k = 0; k < per_node; ++k)
      coords[*id - 1][k] = Number(r, row.number, fields[static_cast<std::size_t>(1 + k)]);
  }
  while (r.next < r.lines.size() && io::Trim(r.lines[r.next].text).empty()) ++r.next;
  if (r.next < r.lines.size() && !r.AtKeyword())
    r.Fail(r.lines[r.next].number,
           "NODE_COORD_SECTION holds more than DIMENSION's " + std::to_string(n) + " nodes");
  return coords;
}

}  // namespace

TsplibProblem ReadTsplib(const std::string& path) {
  Reader r{path, {}, 0};
  const std::string content = io::ReadTextFile(path);
  r.lines = io::SplitLines(content);
  TsplibProblem problem;
  int n = 0;
  std::string format, coord_type;
  std::vector<Eigen::Vector3d> coords;
  bool have_weights = false;
  std::map<std::string, int> seen;  // keyword or section -> its line
  int data_line = 0;                // the first data section's line
  while (r.next < r.lines.size()) {
    const io::TextLine& line = r.lines[r.next++];
    const std::string_view text = io::Trim(line.text);
    if (text.empty()) continue;
    if (text == "EOF") break;
    const std::size_t colon = text.find(':');
    const std::string key(io::Trim(text.substr(0, colon)));
    const std::string value(colon == std::string_view::npos ? ""
                                                            : io::Trim(text.substr(colon + 1)));
    const bool specification = IsOneOf(key, kSpecification);
    const bool section = key.size() > 8 && key.compare(key.size() - 8, 8, "_SECTION") == 0;
    if (!specification &&
        !(section && (IsOneOf(key, kSkippedSections) || key == "NODE_COORD_SECTION" ||
                      key == "EDGE_WEIGHT_SECTION")))
      r.Fail(line.number, "unknown keyword '" + key + "'");
    if (const auto it = seen.find(key); it != seen.end() && key != "COMMENT")
      r.Fail(line.number, key + " given again (first on line " + std::to_string(it->second) + ")");
    seen[key] = line.number;
    if (specification && data_line != 0)
      r.Fail(line.number, key + " after the data began on line " + std::to_string(data_line) +
                              " (the specification part comes first)");
    if (section && data_line == 0) data_line = line.number;

    if (key == "NAME") {
      problem.name = value;
    } else if (key == "TYPE") {
      if (value != "TSP") r.Fail(line.number, "TYPE '" + value + "' is not supported (only TSP)");
    } else if (key == "DIMENSION") {
      const auto d = io::ParseInt64(value);
      if (!d || *d < 1 || *d > kMaxTsplibNodes)
        r.Fail(line.number, "DIMENSION '" + value + "' is not a node count in 1.." +
                                std::to_string(kMaxTsplibNodes));
      n = static_cast<int>(*d);
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (value != "EXPLICIT" && CoordinateTypes().count(value) == 0)
        r.Fail(line.number, "EDGE_WEIGHT_TYPE '" + value +
                                "' is not supported (EXPLICIT, EUC_2D, EUC_3D, MAN_2D, MAN_3D, "
                                "MAX_2D, MAX_3D, CEIL_2D, GEO, ATT)");
      problem.edge_weight_type = value;
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      format = value;
    } else if (key == "NODE_COORD_TYPE") {
      if (value != "TWOD_COORDS" && value != "THREED_COORDS" && value != "NO_COORDS")
        r.Fail(line.number, "NODE_COORD_TYPE '" + value + "' is not one TSPLIB defines");
      coord_type = value;
    } else if (key == "NODE_COORD_SECTION") {
      if (n == 0) r.Fail(line.number, "NODE_COORD_SECTION before DIMENSION");
      const auto type = CoordinateTypes().find(problem.edge_weight_type);
      const int per_node = coord_type == "THREED_COORDS"     ? 3
                           : coord_type == "TWOD_COORDS"     ? 2
                           : type != CoordinateTypes().end() ? type->second
                                                             : 2;
      coords = ReadCoordinates(r, n, per_node, line.number);
    } else if (key == "EDGE_WEIGHT_SECTION") {
      if (n == 0) r.Fail(line.number, "EDGE_WEIGHT_SECTION before DIMENSION");
      FillExplicit(r, format.empty() ? "FULL_MATRIX" : format, n, problem.distances, line.number);
      have_weights = true;
    } else if (section) {
      // Depots, demands, fixed edges, display coordinates, tours: numbers a
      // TSP tour does not need, skipped up to the next keyword.
      while (r.next < r.lines.size() && !r.AtKeyword()) ++r.next;
    }
    // COMMENT, CAPACITY, EDGE_DATA_FORMAT, DISPLAY_DATA_TYPE, OPTIMUM: nothing
    // a tour needs.
  }
  if (n == 0) throw InputError(path + ": no DIMENSION");
  if (problem.edge_weight_type.empty()) throw InputError(path + ": no EDGE_WEIGHT_TYPE");
  if (problem.edge_weight_type == "EXPLICIT") {
    if (!have_weights) throw InputError(path + ": EXPLICIT weights but no EDGE_WEIGHT_SECTION");
    return problem;
  }
  if (coords.empty()) throw InputError(path + ": no NODE_COORD_SECTION");
  problem.distances.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      problem.distances(i, j) =
          i == j ? 0 : Distance(problem.edge_weight_type, coords[i], coords[j]);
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
