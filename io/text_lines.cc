#include "io/text_lines.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "io/error.h"

namespace flue::io {

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw IoError(path + ": read failed");
  return content.str();
}

std::string TimeOrder::Check(std::int64_t t_ns) {
  const std::optional<std::int64_t> previous = previous_row_ns_;
  previous_row_ns_ = t_ns;
  const std::string t = "timestamp " + std::to_string(t_ns);
  if (previous && t_ns <= *previous) {
    return t + " is not after the previous row (" + std::to_string(*previous) + ")";
  }
  if (last_accepted_ns_ && t_ns <= *last_accepted_ns_) {
    return t + " is not after an earlier row (" + std::to_string(*last_accepted_ns_) + ")";
  }
  return {};
}

std::ofstream OpenForWriting(const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path + ": cannot open for writing");
  return out;
}

void CloseChecked(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw IoError(path + ": write failed (disk full?)");
}

std::vector<TextLine> SplitLines(std::string_view content) {
  std::vector<TextLine> lines;
  int number = 0;
  std::size_t start = 0;
  while (start < content.size()) {
    std::size_t end = content.find('\n', start);
    if (end == std::string_view::npos) end = content.size();
    std::string_view text = content.substr(start, end - start);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    lines.push_back({++number, text});
    start = end + 1;
  }
  return lines;
}

std::string_view Trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitFields(std::string_view line, char delimiter) {
  std::vector<std::string_view> fields;
  if (delimiter == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > start) fields.push_back(line.substr(start, i - start));
    }
    return fields;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    fields.push_back(Trim(line.substr(start, end == std::string_view::npos ? end : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return fields;
}

std::optional<std::int64_t> ParseInt64(std::string_view s) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

std::optional<double> ParseDouble(std::string_view s) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

std::optional<std::int64_t> ParseSecondsToNs(std::string_view s) {
  s = Trim(s);
  const std::size_t exponent = s.find_first_of("eE");
  if (exponent != std::string_view::npos) {
    // Scientific notation has no exact digits to keep; go through double.
    const auto v = ParseDouble(s);
    if (!v || !std::isfinite(*v) || std::abs(*v) > 9.2e9) return std::nullopt;
    return static_cast<std::int64_t>(std::llround(*v * 1e9));
  }
  const bool negative = !s.empty() && s.front() == '-';
  if (negative) s.remove_prefix(1);
  const std::size_t dot = s.find('.');
  const std::string_view whole = s.substr(0, dot);
  std::string_view frac = dot == std::string_view::npos ? std::string_view() : s.substr(dot + 1);
  std::int64_t seconds = 0;
  if (!whole.empty()) {
    const auto w = ParseInt64(whole);
    if (!w || *w < 0 || *w > 9'200'000'000LL) return std::nullopt;
    seconds = *w;
  } else if (frac.empty()) {
    return std::nullopt;
  }
  std::int64_t nanos = 0;
  int digits = 0;
  bool round_up = false;
  for (std::size_t i = 0; i < frac.size(); ++i) {
    const char c = frac[i];
    if (c < '0' || c > '9') return std::nullopt;
    if (digits < 9) {
      nanos = nanos * 10 + (c - '0');
      ++digits;
    } else if (i == 9) {
      round_up = c >= '5';
    }
  }
  while (digits++ < 9) nanos *= 10;
  const std::int64_t total = seconds * 1'000'000'000LL + nanos + (round_up ? 1 : 0);
  return negative ? -total : total;
}

std::string FormatNsAsSeconds(std::int64_t t_ns) {
  const bool negative = t_ns < 0;
  const std::uint64_t abs_ns =
      negative ? 0ULL - static_cast<std::uint64_t>(t_ns) : static_cast<std::uint64_t>(t_ns);
  std::string frac = std::to_string(abs_ns % 1'000'000'000ULL);
  frac.insert(0, 9 - frac.size(), '0');
  std::string out = negative ? "-" : "";
  out += std::to_string(abs_ns / 1'000'000'000ULL);
  out += '.';
  out += frac;
  return out;
}

std::string FormatDouble(double value) {
  char buffer[32];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
}

}  // namespace flue::io
