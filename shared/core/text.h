#pragma once

// Strict parsing of text fields for the file readers (csv, TUM, KITTI, g2o, BAL): the whole field
// must be a number, or the caller gets a message it can wrap with file, line and column.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/status.h"

namespace longmap::core {

std::string_view Trim(std::string_view s);
// Splits on `delimiter`, trimming each field; "a, b,,c" -> {"a", "b", "", "c"}.
std::vector<std::string_view> SplitAndTrim(std::string_view s, char delimiter);
// Splits on runs of spaces and tabs; empty fields are skipped.
std::vector<std::string_view> SplitWhitespace(std::string_view s);

// The shortest text that parses back to the same double ("458.654", not "458.65399999999999";
// "8", "1e-05", "nan", "-inf"): for error messages and for the text files the writers produce.
std::string FormatDouble(double value);

// Expected<double> with the message "expected a number, got 'x'".
Expected<double> ParseDouble(std::string_view field);
Expected<int64_t> ParseInt64(std::string_view field);

}  // namespace longmap::core
