#pragma once
// Replay CSV format: header t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c (chip frame).
#include <cstdio>
#include <optional>
#include <string>

#include "attitude/types.hpp"

namespace att {

class RawCsvReader {
 public:
  // `name` is used in errors ("file:line: ..."). Reads from `in` (not owned).
  RawCsvReader(std::FILE* in, std::string name);
  // Next sample; false at end of input or on error (check error()).
  bool next(ImuSample* out);
  const std::string& error() const { return error_; }
  std::size_t line() const { return line_; }

 private:
  std::FILE* in_;
  std::string name_;
  std::string error_;
  std::size_t line_ = 0;
  bool header_done_ = false;
  std::string buf_;
};

// Parse one data row (no newline). Returns an error message or empty.
std::string parse_raw_csv_row(std::string_view row, ImuSample* out);
inline constexpr const char* kRawCsvHeader = "t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c";

}  // namespace att
