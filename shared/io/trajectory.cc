#include "shared/io/trajectory.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "shared/core/atomic_file.h"
#include "shared/core/check.h"
#include "shared/core/text.h"

namespace longmap::io {
namespace {

// One data line of a file: its 1-based number and its text without comments or '\r'.
struct Line {
  int number = 0;
  std::string_view text;
};

// Data lines only: blank lines and '#' comments (the EuRoC header is one) are skipped.
std::vector<Line> DataLines(std::string_view text) {
  std::vector<Line> lines;
  int number = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    const std::string_view line = core::Trim(text.substr(start, end - start));
    if (!line.empty() && line.front() != '#') lines.push_back({number, line});
    start = end + 1;
  }
  return lines;
}

std::string Where(const std::string& path, const Line& line) {
  return path + ":" + std::to_string(line.number) + ": ";
}

// "file:12: field 3 'ty': expected a finite number, got 'x'".
core::Expected<double> ParseField(const std::string& path, const Line& line, int index,
                                  const char* name, std::string_view field) {
  core::Expected<double> value = core::ParseDouble(field);
  if (!value.ok()) {
    return core::ParseError(Where(path, line) + "field " + std::to_string(index + 1) + " '" + name +
                            "': " + value.status().message());
  }
  return value;
}

// Seconds as written in TUM files ("1403636579.763555527") to ns without going through a double,
// which holds only ~16 significant digits and would move such a stamp by up to ~200 ns. Digits
// beyond the 9th decimal are rounded. Anything else (an exponent) goes through ParseDouble.
core::Expected<core::TimeNs> ParseSeconds(std::string_view field) {
  std::string_view s = field;
  bool negative = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  const size_t dot = s.find('.');
  const std::string_view whole = s.substr(0, dot);
  const std::string_view frac =
      dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
  const auto all_digits = [](std::string_view d) {
    for (char c : d) {
      if (c < '0' || c > '9') return false;
    }
    return true;
  };
  if (whole.size() + frac.size() == 0 || !all_digits(whole) || !all_digits(frac) ||
      whole.size() > 10) {
    LONGMAP_ASSIGN_OR_RETURN(const double seconds, core::ParseDouble(field));
    if (std::abs(seconds) > 9.2e9)
      return core::ParseError("time out of range: '" + std::string(field) + "'");
    return core::SecondsToNs(seconds);
  }
  int64_t ns = 0;
  for (char c : whole) ns = ns * 10 + (c - '0');
  if (ns > 9'223'372'035)
    return core::ParseError("time out of range: '" + std::string(field) + "'");
  int64_t frac_ns = 0;
  for (size_t i = 0; i < 9; ++i) frac_ns = frac_ns * 10 + (i < frac.size() ? frac[i] - '0' : 0);
  if (frac.size() > 9 && frac[9] >= '5') ++frac_ns;  // round half up on the 10th decimal
  ns = ns * core::kNsPerSecond + frac_ns;
  return negative ? -ns : ns;
}

core::Expected<Eigen::Quaterniond> CheckedQuaternion(const std::string& path, const Line& line,
                                                     double w, double x, double y, double z) {
  const Eigen::Quaterniond q(w, x, y, z);
  if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
    return core::ParseError(Where(path, line) + "quaternion (w " + std::to_string(w) + ", x " +
                            std::to_string(x) + ", y " + std::to_string(y) + ", z " +
                            std::to_string(z) + ") has norm " + std::to_string(q.norm()) +
                            ", expected 1");
  }
  return q;
}

// Exact: "<seconds>.<9 digits>" from the integer ns.
void AppendSeconds(std::string& out, core::TimeNs t_ns) {
  if (t_ns < 0) out.push_back('-');
  const uint64_t magnitude = t_ns < 0 ? -static_cast<uint64_t>(t_ns) : static_cast<uint64_t>(t_ns);
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%llu.%09llu",
                static_cast<unsigned long long>(magnitude / core::kNsPerSecond),
                static_cast<unsigned long long>(magnitude % core::kNsPerSecond));
  out += buffer;
}

// A timestamp as the file wrote it: TUM in seconds, EuRoC in ns.
std::string TimeText(core::TimeNs t_ns, bool in_seconds) {
  if (!in_seconds) return std::to_string(t_ns) + " ns";
  std::string text;
  AppendSeconds(text, t_ns);
  return text + " s";
}

core::Status CheckIncreasing(const std::string& path, const Line& line,
                             const std::vector<StampedPose>& poses, core::TimeNs t_ns,
                             bool in_seconds) {
  if (!poses.empty() && t_ns <= poses.back().t_ns) {
    return core::ParseError(Where(path, line) + "timestamp " + TimeText(t_ns, in_seconds) +
                            " is not after the previous one (" +
                            TimeText(poses.back().t_ns, in_seconds) + ")");
  }
  return core::Status::Ok();
}

core::Expected<std::vector<StampedPose>> ParseTum(const std::vector<Line>& lines,
                                                  const std::string& path) {
  static const char* kNames[] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  std::vector<StampedPose> poses;
  poses.reserve(lines.size());
  for (const Line& line : lines) {
    const std::vector<std::string_view> fields = core::SplitWhitespace(line.text);
    if (fields.size() != 8) {
      return core::ParseError(Where(path, line) +
                              "TUM: expected 8 fields 't tx ty tz qx qy qz qw', got " +
                              std::to_string(fields.size()));
    }
    core::Expected<core::TimeNs> t_ns = ParseSeconds(fields[0]);
    if (!t_ns.ok()) {
      return core::ParseError(Where(path, line) + "field 1 't': " + t_ns.status().message());
    }
    double v[8];
    for (int i = 1; i < 8; ++i) {
      LONGMAP_ASSIGN_OR_RETURN(v[i], ParseField(path, line, i, kNames[i], fields[i]));
    }
    LONGMAP_RETURN_IF_ERROR(CheckIncreasing(path, line, poses, *t_ns, /*in_seconds=*/true));
    LONGMAP_ASSIGN_OR_RETURN(const Eigen::Quaterniond q,
                             CheckedQuaternion(path, line, v[7], v[4], v[5], v[6]));
    StampedPose pose;
    pose.t_ns = *t_ns;
    pose.T_W_B = core::SE3(q, Eigen::Vector3d(v[1], v[2], v[3]));
    poses.push_back(pose);
  }
  return poses;
}

core::Expected<std::vector<StampedPose>> ParseKitti(const std::vector<Line>& lines,
                                                    const std::string& path) {
  static const char* kNames[] = {"r11", "r12", "r13", "tx",  "r21", "r22",
                                 "r23", "ty",  "r31", "r32", "r33", "tz"};
  std::vector<StampedPose> poses;
  poses.reserve(lines.size());
  for (const Line& line : lines) {
    const std::vector<std::string_view> fields = core::SplitWhitespace(line.text);
    if (fields.size() != 12) {
      return core::ParseError(Where(path, line) +
                              "KITTI: expected 12 numbers (row-major 3x4 [R|t]), got " +
                              std::to_string(fields.size()));
    }
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) {
      LONGMAP_ASSIGN_OR_RETURN(T(i / 4, i % 4), ParseField(path, line, i, kNames[i], fields[i]));
    }
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
    if (orthogonality > kRotationTolerance || R.determinant() <= 0.0) {
      return core::ParseError(
          Where(path, line) + "KITTI: the 3x3 block is not a rotation (|R^T R - I| = " +
          std::to_string(orthogonality) + ", det = " + std::to_string(R.determinant()) + ")");
    }
    StampedPose pose;
    pose.t_ns = static_cast<core::TimeNs>(poses.size());
    pose.T_W_B = core::SE3::FromMatrix(T);
    poses.push_back(pose);
  }
  return poses;
}

core::Expected<std::vector<StampedPose>> ParseEuroc(const std::vector<Line>& lines,
                                                    const std::string& path) {
  static const char* kNames[] = {
      "timestamp",  "p_RS_R_x",   "p_RS_R_y",   "p_RS_R_z",   "q_RS_w",    "q_RS_x",
      "q_RS_y",     "q_RS_z",     "v_RS_R_x",   "v_RS_R_y",   "v_RS_R_z",  "b_w_RS_S_x",
      "b_w_RS_S_y", "b_w_RS_S_z", "b_a_RS_S_x", "b_a_RS_S_y", "b_a_RS_S_z"};
  std::vector<StampedPose> poses;
  poses.reserve(lines.size());
  size_t columns = 0;  // of the first line; every line must have the same
  int first_line = 0;
  for (const Line& line : lines) {
    const std::vector<std::string_view> fields = core::SplitAndTrim(line.text, ',');
    if (fields.size() != 8 && fields.size() != 17) {
      return core::ParseError(Where(path, line) +
                              "EuRoC: expected 17 comma-separated fields (ground truth) or 8 "
                              "(timestamp, position, quaternion w x y z), got " +
                              std::to_string(fields.size()));
    }
    if (columns == 0) {
      columns = fields.size();
      first_line = line.number;
    } else if (fields.size() != columns) {
      return core::ParseError(Where(path, line) + "EuRoC: " + std::to_string(fields.size()) +
                              " fields, but line " + std::to_string(first_line) + " has " +
                              std::to_string(columns));
    }
    core::Expected<int64_t> t_ns = core::ParseInt64(fields[0]);
    if (!t_ns.ok()) {
      return core::ParseError(Where(path, line) +
                              "field 1 'timestamp' [ns]: " + t_ns.status().message());
    }
    double v[17];
    for (size_t i = 1; i < fields.size(); ++i) {
      LONGMAP_ASSIGN_OR_RETURN(v[i],
                               ParseField(path, line, static_cast<int>(i), kNames[i], fields[i]));
    }
    LONGMAP_RETURN_IF_ERROR(CheckIncreasing(path, line, poses, *t_ns, /*in_seconds=*/false));
    LONGMAP_ASSIGN_OR_RETURN(const Eigen::Quaterniond q,
                             CheckedQuaternion(path, line, v[4], v[5], v[6], v[7]));
    StampedPose pose;
    pose.t_ns = *t_ns;
    pose.T_W_B = core::SE3(q, Eigen::Vector3d(v[1], v[2], v[3]));
    if (columns == 17) {
      pose.v_W = Eigen::Vector3d(v[8], v[9], v[10]);
      pose.gyro_bias = Eigen::Vector3d(v[11], v[12], v[13]);
      pose.accel_bias = Eigen::Vector3d(v[14], v[15], v[16]);
    }
    poses.push_back(pose);
  }
  return poses;
}

void AppendNumber(std::string& out, double value) { out += core::FormatDouble(value); }

void AppendVector(std::string& out, const Eigen::Vector3d& v, char separator) {
  for (int i = 0; i < 3; ++i) {
    out.push_back(separator);
    AppendNumber(out, v[i]);
  }
}

}  // namespace

std::optional<core::SE3> InterpolatePose(const Trajectory& trajectory, core::TimeNs t_ns,
                                         core::TimeNs max_gap_ns) {
  const std::vector<StampedPose>& poses = trajectory.poses;
  const auto after = std::lower_bound(
      poses.begin(), poses.end(), t_ns,
      [](const StampedPose& p, core::TimeNs t) { return p.t_ns < t; });
  if (after == poses.end()) return std::nullopt;
  if (after->t_ns == t_ns) return after->T_W_B;
  if (after == poses.begin()) return std::nullopt;
  const StampedPose& before = *(after - 1);
  if (after->t_ns - before.t_ns > max_gap_ns) return std::nullopt;
  const double alpha =
      static_cast<double>(t_ns - before.t_ns) / static_cast<double>(after->t_ns - before.t_ns);
  return core::Interpolate(before.T_W_B, after->T_W_B, alpha);
}

const char* TrajectoryFormatName(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kKitti:
      return "kitti";
    case TrajectoryFormat::kEuroc:
      return "euroc";
  }
  return "unknown";
}

core::Expected<TrajectoryFormat> TrajectoryFormatFromName(const std::string& name) {
  for (TrajectoryFormat format :
       {TrajectoryFormat::kTum, TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc}) {
    if (name == TrajectoryFormatName(format)) return format;
  }
  return core::InvalidArgument("unknown trajectory format '" + name +
                               "', expected tum, kitti or euroc");
}

core::Expected<TrajectoryFormat> DetectTrajectoryFormatFromText(std::string_view text,
                                                                const std::string& path) {
  const std::vector<Line> lines = DataLines(text);
  if (lines.empty()) return core::ParseError(path + ": no poses");
  const Line& line = lines.front();
  if (line.text.find(',') != std::string_view::npos) return TrajectoryFormat::kEuroc;
  const size_t fields = core::SplitWhitespace(line.text).size();
  if (fields == 12) return TrajectoryFormat::kKitti;
  if (fields == 8) return TrajectoryFormat::kTum;
  return core::ParseError(Where(path, line) +
                          "cannot detect the trajectory format: " + std::to_string(fields) +
                          " whitespace-separated fields, expected 8 (TUM) or 12 (KITTI), or "
                          "comma-separated fields (EuRoC)");
}

core::Expected<TrajectoryFormat> DetectTrajectoryFormat(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const std::string text, core::ReadFileToString(path));
  return DetectTrajectoryFormatFromText(text, path);
}

core::Expected<Trajectory> ParseTrajectory(std::string_view text, const std::string& path,
                                           TrajectoryFormat format) {
  const std::vector<Line> lines = DataLines(text);
  if (lines.empty()) return core::ParseError(path + ": no poses");
  Trajectory trajectory;
  trajectory.source_format = format;
  switch (format) {
    case TrajectoryFormat::kTum: {
      LONGMAP_ASSIGN_OR_RETURN(trajectory.poses, ParseTum(lines, path));
      break;
    }
    case TrajectoryFormat::kKitti: {
      LONGMAP_ASSIGN_OR_RETURN(trajectory.poses, ParseKitti(lines, path));
      break;
    }
    case TrajectoryFormat::kEuroc: {
      LONGMAP_ASSIGN_OR_RETURN(trajectory.poses, ParseEuroc(lines, path));
      break;
    }
  }
  return trajectory;
}

core::Expected<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  LONGMAP_ASSIGN_OR_RETURN(const std::string text, core::ReadFileToString(path));
  return ParseTrajectory(text, path, format);
}

core::Expected<Trajectory> ReadTrajectoryDetectingFormat(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const std::string text, core::ReadFileToString(path));
  LONGMAP_ASSIGN_OR_RETURN(const TrajectoryFormat format,
                           DetectTrajectoryFormatFromText(text, path));
  return ParseTrajectory(text, path, format);
}

std::string FormatTrajectoryHeader(TrajectoryFormat format, bool full_euroc) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return "# t tx ty tz qx qy qz qw\n";
    case TrajectoryFormat::kKitti:
      return "";  // the format has no comments
    case TrajectoryFormat::kEuroc:
      break;
  }
  std::string out =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
      "q_RS_y [], q_RS_z []";
  if (full_euroc) {
    out +=
        ", v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
        "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], "
        "b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]";
  }
  return out + "\n";
}

void AppendTrajectoryLine(const StampedPose& pose, TrajectoryFormat format, bool full_euroc,
                          std::string* out) {
  const Eigen::Quaterniond& q = pose.T_W_B.q();
  const Eigen::Vector3d& t = pose.T_W_B.t();
  switch (format) {
    case TrajectoryFormat::kTum:
      AppendSeconds(*out, pose.t_ns);
      AppendVector(*out, t, ' ');
      AppendVector(*out, q.vec(), ' ');
      out->push_back(' ');
      AppendNumber(*out, q.w());
      break;
    case TrajectoryFormat::kKitti: {
      const Eigen::Matrix<double, 3, 4> T = pose.T_W_B.Matrix3x4();
      for (int i = 0; i < 12; ++i) {
        if (i > 0) out->push_back(' ');
        AppendNumber(*out, T(i / 4, i % 4));
      }
      break;
    }
    case TrajectoryFormat::kEuroc:
      *out += std::to_string(pose.t_ns);
      AppendVector(*out, t, ',');
      out->push_back(',');
      AppendNumber(*out, q.w());
      AppendVector(*out, q.vec(), ',');
      if (full_euroc) {
        LONGMAP_CHECK(pose.v_W && pose.gyro_bias && pose.accel_bias,
                      "a full EuRoC line needs velocity and biases");
        AppendVector(*out, *pose.v_W, ',');
        AppendVector(*out, *pose.gyro_bias, ',');
        AppendVector(*out, *pose.accel_bias, ',');
      }
      break;
  }
  out->push_back('\n');
}

std::string FormatTrajectory(const Trajectory& trajectory, TrajectoryFormat format) {
  bool full_euroc = !trajectory.poses.empty();
  for (const StampedPose& pose : trajectory.poses) {
    full_euroc = full_euroc && pose.v_W && pose.gyro_bias && pose.accel_bias;
  }
  std::string out = FormatTrajectoryHeader(format, full_euroc);
  out.reserve(out.size() + trajectory.poses.size() * 160);
  for (const StampedPose& pose : trajectory.poses) {
    AppendTrajectoryLine(pose, format, full_euroc, &out);
  }
  return out;
}

core::Status WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                             TrajectoryFormat format) {
  return core::WriteFileAtomically(path, FormatTrajectory(trajectory, format));
}

}  // namespace longmap::io
