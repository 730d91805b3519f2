#pragma once

// Reading of the line-based text files at flue's boundaries (EuRoC CSV, TUM):
// lines with their numbers, fields split on a delimiter, numbers parsed without
// locale and with every failure reported instead of thrown.

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flue::io {

struct TextLine {
  int number = 0;         // 1-based line number in the file
  std::string_view text;  // without the line break and a trailing '\r'
};

// Whole file content; throws flue::IoError when it cannot be read.
std::string ReadTextFile(const std::string& path);

// Splits content into lines; a last line without a newline is kept.
std::vector<TextLine> SplitLines(std::string_view content);

// Fields separated by `delimiter` (',' for CSV; ' ' splits on runs of blanks and
// tabs, as TUM files are written), each trimmed of surrounding blanks.
std::vector<std::string_view> SplitFields(std::string_view line, char delimiter);

std::string_view Trim(std::string_view s);

std::optional<std::int64_t> ParseInt64(std::string_view s);
// Finite or not: the caller decides what a NaN means.
std::optional<double> ParseDouble(std::string_view s);
// Seconds with a decimal fraction ("1403636580.838555648") to nanoseconds, exactly
// for up to 9 decimals; more decimals are rounded.
std::optional<std::int64_t> ParseSecondsToNs(std::string_view s);
// Row times in a time-ordered file must increase from row to row and past every
// row that was accepted. Feed each row's time to Check, and Accept the rows kept.
class TimeOrder {
 public:
  // Empty when t_ns may follow; else the message for the row.
  std::string Check(std::int64_t t_ns);
  void Accept(std::int64_t t_ns) { last_accepted_ns_ = t_ns; }

 private:
  std::optional<std::int64_t> previous_row_ns_;
  std::optional<std::int64_t> last_accepted_ns_;
};

// A file opened for writing, truncated; throws flue::IoError when it cannot be.
std::ofstream OpenForWriting(const std::string& path);
// Closes and throws flue::IoError when anything written was lost.
void CloseChecked(std::ofstream& out, const std::string& path);

// Nanoseconds as "seconds.nnnnnnnnn".
std::string FormatNsAsSeconds(std::int64_t t_ns);
// Shortest text that parses back to the same double.
std::string FormatDouble(double value);

}  // namespace flue::io
