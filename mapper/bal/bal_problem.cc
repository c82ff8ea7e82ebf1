#include "mapper/bal/bal_problem.h"

#include <sstream>
#include <string_view>

#include "shared/core/atomic_file.h"
#include "shared/core/text.h"

namespace longmap::bal {

namespace {

// Whitespace-separated tokens with the line each is on: BAL files have one number per line in
// places and four in others, so the reader goes by tokens and names the line in errors.
class Tokens {
 public:
  Tokens(std::string_view text, std::string name) : text_(text), name_(std::move(name)) {}

  core::Expected<double> Number(const std::string& field) {
    LONGMAP_ASSIGN_OR_RETURN(const std::string_view token, Next(field));
    core::Expected<double> value = core::ParseDouble(token);
    if (!value.ok()) return Error(field, value.status().message());
    return value;
  }
  // An integer in [0, end).
  core::Expected<int> Index(const std::string& field, int64_t end) {
    LONGMAP_ASSIGN_OR_RETURN(const std::string_view token, Next(field));
    const core::Expected<int64_t> value = core::ParseInt64(token);
    if (!value.ok()) return Error(field, value.status().message());
    if (*value < 0 || *value >= end) {
      return Error(field,
                   std::to_string(*value) + " is out of range [0, " + std::to_string(end) + ")");
    }
    return static_cast<int>(*value);
  }
  core::Expected<int> Count(const std::string& field) {
    LONGMAP_ASSIGN_OR_RETURN(const std::string_view token, Next(field));
    const core::Expected<int64_t> value = core::ParseInt64(token);
    if (!value.ok()) return Error(field, value.status().message());
    // 2^31: every index must fit an int (Ceres' sizes are ints).
    if (*value < 0 || *value > 2147483647) {
      return Error(field, "expected a count in [0, 2^31), got " + std::to_string(*value));
    }
    return static_cast<int>(*value);
  }
  core::Status ExpectEnd() {
    SkipSpace();
    if (position_ >= text_.size()) return core::Status::Ok();
    return core::ParseError(name_ + ":" + std::to_string(line_) +
                            ": unexpected text after the last point");
  }

 private:
  void SkipSpace() {
    while (position_ < text_.size()) {
      const char c = text_[position_];
      if (c == '\n') ++line_;
      if (c != ' ' && c != '\t' && c != '\r' && c != '\n') break;
      ++position_;
    }
  }
  core::Expected<std::string_view> Next(const std::string& field) {
    SkipSpace();
    if (position_ >= text_.size()) {
      return core::ParseError(name_ + ":" + std::to_string(line_) + ": " + field +
                              ": the file ends here");
    }
    const size_t begin = position_;
    while (position_ < text_.size() && text_[position_] != ' ' && text_[position_] != '\t' &&
           text_[position_] != '\r' && text_[position_] != '\n') {
      ++position_;
    }
    return text_.substr(begin, position_ - begin);
  }
  core::Status Error(const std::string& field, const std::string& message) const {
    return core::ParseError(name_ + ":" + std::to_string(line_) + ": " + field + ": " + message);
  }

  std::string_view text_;
  std::string name_;
  size_t position_ = 0;
  int line_ = 1;
};

constexpr const char* kCameraNames[kCameraParameters] = {"r1", "r2", "r3", "t1", "t2",
                                                         "t3", "f",  "k1", "k2"};
constexpr const char* kPointNames[kPointParameters] = {"x", "y", "z"};

}  // namespace

core::Expected<BalProblem> ParseBalProblem(const std::string& text, const std::string& name) {
  Tokens tokens(text, name);
  LONGMAP_ASSIGN_OR_RETURN(const int num_cameras, tokens.Count("header num_cameras"));
  LONGMAP_ASSIGN_OR_RETURN(const int num_points, tokens.Count("header num_points"));
  LONGMAP_ASSIGN_OR_RETURN(const int num_observations, tokens.Count("header num_observations"));
  BalProblem problem;
  problem.observations.resize(static_cast<size_t>(num_observations));
  problem.cameras.resize(static_cast<size_t>(num_cameras));
  problem.points.resize(static_cast<size_t>(num_points));
  for (int k = 0; k < num_observations; ++k) {
    BalObservation& o = problem.observations[static_cast<size_t>(k)];
    const std::string field = "observation " + std::to_string(k);
    LONGMAP_ASSIGN_OR_RETURN(o.camera, tokens.Index(field + " camera", num_cameras));
    LONGMAP_ASSIGN_OR_RETURN(o.point, tokens.Index(field + " point", num_points));
    LONGMAP_ASSIGN_OR_RETURN(o.xy_px.x(), tokens.Number(field + " x"));
    LONGMAP_ASSIGN_OR_RETURN(o.xy_px.y(), tokens.Number(field + " y"));
  }
  for (int c = 0; c < num_cameras; ++c) {
    for (int k = 0; k < kCameraParameters; ++k) {
      LONGMAP_ASSIGN_OR_RETURN(
          problem.cameras[static_cast<size_t>(c)][static_cast<size_t>(k)],
          tokens.Number("camera " + std::to_string(c) + " " + kCameraNames[k]));
    }
  }
  for (int p = 0; p < num_points; ++p) {
    for (int k = 0; k < kPointParameters; ++k) {
      LONGMAP_ASSIGN_OR_RETURN(problem.points[static_cast<size_t>(p)][static_cast<size_t>(k)],
                               tokens.Number("point " + std::to_string(p) + " " + kPointNames[k]));
    }
  }
  LONGMAP_RETURN_IF_ERROR(tokens.ExpectEnd());
  return problem;
}

core::Expected<BalProblem> ReadBalProblem(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const std::string text, core::ReadFileToString(path));
  return ParseBalProblem(text, path);
}

std::string FormatBalProblem(const BalProblem& problem) {
  std::ostringstream out;
  out << problem.cameras.size() << ' ' << problem.points.size() << ' '
      << problem.observations.size() << '\n';
  for (const BalObservation& o : problem.observations) {
    out << o.camera << ' ' << o.point << ' ' << core::FormatDouble(o.xy_px.x()) << ' '
        << core::FormatDouble(o.xy_px.y()) << '\n';
  }
  for (const auto& camera : problem.cameras) {
    for (const double v : camera) out << core::FormatDouble(v) << '\n';
  }
  for (const auto& point : problem.points) {
    for (const double v : point) out << core::FormatDouble(v) << '\n';
  }
  return out.str();
}

core::Status WriteBalProblem(const BalProblem& problem, const std::string& path) {
  return core::WriteFileAtomically(path, FormatBalProblem(problem));
}

}  // namespace longmap::bal
