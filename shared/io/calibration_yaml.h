#pragma once

// Pieces shared by the calibration formats (EuRoC sensor.yaml, Kalibr camchain, maplab ncamera):
// number formatting that reads back bit-exactly everywhere, strings that stay strings, and the
// readers of 4x4 poses and {rows, cols, data} matrices with file:line messages. Internal to io.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/text.h"
#include "shared/core/yaml_options.h"
#include "shared/sensors/camera.h"

namespace longmap::io::internal {

// Shortest text that parses back to the same double, always with a '.' so that YAML 1.1 readers
// (PyYAML, which Kalibr uses) see a float: 1e-05 -> "1.0e-05", 20 -> "20.0".
std::string YamlDouble(double value);
// Three significant digits, for measured discrepancies in messages ("0.0123").
std::string ShortDouble(double value);
// A flow list "[a, b, c]" of YamlDouble values.
std::string YamlDoubleList(const std::vector<double>& values);
// The 16 entries of a 4x4 matrix row-major as a flow list, one row per line, continuation lines
// indented by `indent` spaces (EuRoC's and maplab's layout).
std::string YamlMatrix4Data(const Eigen::Matrix4d& T, int indent);
// A plain scalar when it is unambiguous (labels like cam0, /cam0/image_raw), else double-quoted.
std::string YamlString(const std::string& value);

// "file:line" of `node` (line 1-based), or just the file when yaml-cpp has no mark.
std::string Where(const std::string& source, const YAML::Node& node);

// Reads the 4x4 homogeneous transform in `values` (16 numbers, row-major). The rotation block
// must be orthonormal to 1e-4 and the last row [0 0 0 1]; `what` names the key in messages.
core::Expected<core::SE3> PoseFromRowMajor(const std::vector<double>& values,
                                           const std::string& where, const std::string& what);

// Reads {rows: R, cols: C, data: [...]} under `key` of `reader`, requiring the given shape. Errors
// are recorded in the reader; the returned vector is empty then.
std::vector<double> ReadRowsColsData(core::YamlOptionsReader& reader, const std::string& key,
                                     int rows, int cols);
// As above with any row count and cols == 1 (maplab's distortion parameters).
std::vector<double> ReadColumnVector(core::YamlOptionsReader& reader, const std::string& key);

// Marks keys of a foreign format that we do not use as read, so the reader accepts them.
void TolerateKeys(core::YamlOptionsReader& reader, const std::vector<std::string>& keys);

// Camera::Create with its error prefixed by `where` ("file.yaml:12: key 'intrinsics': ...").
core::Expected<sensors::Camera> CreateCamera(sensors::CameraModelType type, int width, int height,
                                             std::vector<double> params, const std::string& where);

}  // namespace longmap::io::internal
