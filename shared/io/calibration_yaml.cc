#include "shared/io/calibration_yaml.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

#include <Eigen/Geometry>

namespace longmap::io::internal {

std::string YamlDouble(double value) {
  LONGMAP_CHECK(std::isfinite(value), "calibration values are validated finite before writing");
  // -0.0 (from negating a zero translation) would print as "-0.0": same value, noisier file.
  std::string text = core::FormatDouble(value == 0.0 ? 0.0 : value);
  const size_t exponent = text.find('e');
  if (text.find('.') == std::string::npos) {
    text.insert(exponent == std::string::npos ? text.size() : exponent, ".0");
  }
  return text;
}

std::string ShortDouble(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

std::string YamlDoubleList(const std::vector<double>& values) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += YamlDouble(values[i]);
  }
  return out + "]";
}

std::string YamlMatrix4Data(const Eigen::Matrix4d& T, int indent) {
  std::string out = "[";
  for (int r = 0; r < 4; ++r) {
    if (r > 0) out += ",\n" + std::string(static_cast<size_t>(indent), ' ');
    for (int c = 0; c < 4; ++c) {
      if (c > 0) out += ", ";
      out += YamlDouble(T(r, c));
    }
  }
  return out + "]";
}

std::string YamlString(const std::string& value) {
  bool plain = !value.empty();
  for (const char ch : value) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '/' || ch == '.';
    plain = plain && ok;
  }
  // Text that a YAML reader would take for a number, a boolean or null must be quoted.
  if (plain) {
    const bool numeric_start =
        (value[0] >= '0' && value[0] <= '9') || value[0] == '-' || value[0] == '.';
    static const char* kReserved[] = {"true", "false", "yes", "no", "on", "off", "null",
                                      "True", "False", "Yes", "No", "On", "Off", "Null",
                                      "TRUE", "FALSE", "YES", "NO", "ON", "OFF", "NULL",
                                      "y",    "n",     "Y",   "N",  "~"};
    bool reserved = false;
    for (const char* word : kReserved) reserved = reserved || value == word;
    if (!numeric_start && !reserved) return value;
  }
  std::string out = "\"";
  for (const char ch : value) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::string Where(const std::string& source, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? source + ":" + std::to_string(mark.line + 1) : source;
}

core::Expected<core::SE3> PoseFromRowMajor(const std::vector<double>& values,
                                           const std::string& where, const std::string& what) {
  if (values.size() != 16) {
    return core::InvalidArgument(where + ": key '" + what + "' must have 16 numbers (4x4), got " +
                                 std::to_string(values.size()));
  }
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) {
    if (!std::isfinite(values[static_cast<size_t>(i)])) {
      return core::InvalidArgument(where + ": key '" + what + "' has a non-finite entry");
    }
    T(i / 4, i % 4) = values[static_cast<size_t>(i)];
  }
  const Eigen::RowVector4d last_row = T.row(3);
  if ((last_row - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    return core::InvalidArgument(where + ": key '" + what + "' last row must be [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orthonormality_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orthonormality_error > 1e-4 || R.determinant() < 0.0) {
    return core::InvalidArgument(
        where + ": key '" + what + "' rotation block is not a rotation (|R^T R - I| = " +
        ShortDouble(orthonormality_error) + ", det = " + ShortDouble(R.determinant()) + ")");
  }
  return core::SE3::FromMatrix(T);
}

std::vector<double> ReadRowsColsData(core::YamlOptionsReader& reader, const std::string& key,
                                     int rows, int cols) {
  if (!reader.Has(key)) {
    reader.Fail(key, "is required but missing");
    return {};
  }
  core::YamlOptionsReader& matrix = reader.Child(key);
  int file_rows = -1;
  int file_cols = -1;
  std::vector<double> data;
  matrix.ReadRequired("rows", &file_rows);
  matrix.ReadRequired("cols", &file_cols);
  matrix.ReadRequired("data", &data);
  if (matrix.Has("rows") && file_rows != rows && file_rows != -1) {
    matrix.Fail("rows", "must be " + std::to_string(rows) + ", got " + std::to_string(file_rows));
    return {};
  }
  if (matrix.Has("cols") && file_cols != cols && file_cols != -1) {
    matrix.Fail("cols", "must be " + std::to_string(cols) + ", got " + std::to_string(file_cols));
    return {};
  }
  if (matrix.Has("data") && data.size() != static_cast<size_t>(rows * cols)) {
    matrix.Fail("data", "must have rows * cols = " + std::to_string(rows * cols) +
                            " numbers, got " + std::to_string(data.size()));
    return {};
  }
  return data;
}

std::vector<double> ReadColumnVector(core::YamlOptionsReader& reader, const std::string& key) {
  if (!reader.Has(key)) {
    reader.Fail(key, "is required but missing");
    return {};
  }
  core::YamlOptionsReader& matrix = reader.Child(key);
  int rows = -1;
  int cols = -1;
  std::vector<double> data;
  matrix.ReadRequired("rows", &rows);
  matrix.ReadRequired("cols", &cols);
  matrix.ReadRequired("data", &data);
  if (matrix.Has("cols") && cols != 1 && cols != -1) {
    matrix.Fail("cols", "must be 1, got " + std::to_string(cols));
    return {};
  }
  if (matrix.Has("data") && matrix.Has("rows") && rows >= 0 &&
      data.size() != static_cast<size_t>(rows)) {
    matrix.Fail("data", "must have rows = " + std::to_string(rows) + " numbers, got " +
                            std::to_string(data.size()));
    return {};
  }
  return data;
}

void TolerateKeys(core::YamlOptionsReader& reader, const std::vector<std::string>& keys) {
  for (const std::string& key : keys) reader.Raw(key);
}

core::Expected<sensors::Camera> CreateCamera(sensors::CameraModelType type, int width, int height,
                                             std::vector<double> params, const std::string& where) {
  core::Expected<sensors::Camera> camera =
      sensors::Camera::Create(type, width, height, std::move(params));
  if (!camera.ok()) {
    return core::Status(camera.status().code(), where + ": " + camera.status().message());
  }
  return camera;
}

}  // namespace longmap::io::internal
