#include "shared/sensors/camera.h"

#include <array>
#include <cmath>
#include <numbers>
#include <span>

#include "shared/core/check.h"
#include "shared/core/text.h"

namespace longmap::sensors {
namespace {

constexpr std::array<const char*, 8> kRadtanParamNames = {"fx", "fy", "cx", "cy",
                                                          "k1", "k2", "p1", "p2"};
constexpr std::array<const char*, 8> kEquidistantParamNames = {"fx", "fy", "cx", "cy",
                                                               "k1", "k2", "k3", "k4"};
constexpr std::array<const char*, 5> kFovParamNames = {"fx", "fy", "cx", "cy", "w"};

std::span<const char* const> ParamNames(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinholeRadtan:
      return kRadtanParamNames;
    case CameraModelType::kPinholeEquidistant:
      return kEquidistantParamNames;
    case CameraModelType::kFov:
      return kFovParamNames;
  }
  LONGMAP_CHECK(false, "unknown CameraModelType " + std::to_string(static_cast<int>(type)));
  return {};
}

// "k1 = -0.28, k2 = 0.07, p1 = 0, p2 = 0": the parameters after fx fy cx cy.
std::string DistortionText(CameraModelType type, const std::vector<double>& params) {
  std::string text;
  for (size_t i = 4; i < params.size(); ++i) {
    if (!text.empty()) text += ", ";
    text += std::string(CameraParamName(type, static_cast<int>(i))) + " = " +
            core::FormatDouble(params[i]);
  }
  return text;
}

// Round trip at a corner pixel: what Create requires of every corner.
constexpr double kCornerRoundTripTolerancePx = 1e-6;

}  // namespace

const char* CameraModelName(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinholeRadtan:
      return "pinhole-radtan";
    case CameraModelType::kPinholeEquidistant:
      return "pinhole-equidistant";
    case CameraModelType::kFov:
      return "fov";
  }
  LONGMAP_CHECK(false, "unknown CameraModelType " + std::to_string(static_cast<int>(type)));
  return "";
}

core::Expected<CameraModelType> CameraModelFromName(const std::string& name) {
  for (const CameraModelType type : {CameraModelType::kPinholeRadtan,
                                     CameraModelType::kPinholeEquidistant, CameraModelType::kFov}) {
    if (name == CameraModelName(type)) return type;
  }
  // No aliases on purpose: "fisheye" is the FOV model in maplab and the equidistant one in
  // OpenCV, so the calibration readers map their format's names explicitly.
  return core::Unsupported("unknown camera model '" + name +
                           "': expected one of pinhole-radtan, pinhole-equidistant, fov");
}

int NumCameraParams(CameraModelType type) { return static_cast<int>(ParamNames(type).size()); }

const char* CameraParamName(CameraModelType type, int index) {
  const std::span<const char* const> names = ParamNames(type);
  LONGMAP_CHECK(index >= 0 && index < static_cast<int>(names.size()),
                "parameter index " + std::to_string(index) + " out of range");
  return names[index];
}

core::Expected<Camera> Camera::Create(CameraModelType type, int width, int height,
                                      std::vector<double> params) {
  const std::string prefix = std::string(CameraModelName(type)) + " camera: ";
  if (width <= 0 || height <= 0) {
    return core::InvalidArgument(prefix + "image size " + std::to_string(width) + "x" +
                                 std::to_string(height) + ": expected width and height > 0");
  }
  const int num_params = NumCameraParams(type);
  if (static_cast<int>(params.size()) != num_params) {
    std::string names;
    for (int i = 0; i < num_params; ++i) {
      names += std::string(i ? " " : "") + CameraParamName(type, i);
    }
    return core::InvalidArgument(prefix + "expected " + std::to_string(num_params) +
                                 " parameters (" + names + "), got " +
                                 std::to_string(params.size()));
  }
  for (int i = 0; i < num_params; ++i) {
    if (!std::isfinite(params[i])) {
      return core::InvalidArgument(prefix + "parameter " + CameraParamName(type, i) + " = " +
                                   core::FormatDouble(params[i]) + ": expected a finite number");
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (!(params[i] > 0.0)) {
      return core::InvalidArgument(prefix + "parameter " + CameraParamName(type, i) + " = " +
                                   core::FormatDouble(params[i]) + ": expected > 0");
    }
  }
  const std::array<int, 2> size = {width, height};
  for (int i = 0; i < 2; ++i) {
    const double c = params[2 + i];
    if (!(c >= -0.5 && c < size[i] - 0.5)) {
      return core::InvalidArgument(prefix + "principal point " + CameraParamName(type, 2 + i) +
                                   " = " + core::FormatDouble(c) +
                                   ": expected inside the image, in [-0.5, " +
                                   core::FormatDouble(size[i] - 0.5) + ")");
    }
  }

  if (type == CameraModelType::kFov && !(params[4] > 0.0 && params[4] < std::numbers::pi)) {
    return core::InvalidArgument(prefix + "parameter w = " + core::FormatDouble(params[4]) +
                                 ": expected in (0, pi)");
  }

  const std::span<const double> p(params);
  Model model = [&]() -> Model {
    switch (type) {
      case CameraModelType::kPinholeRadtan:
        return PinholeRadtanModel(p);
      case CameraModelType::kPinholeEquidistant:
        return PinholeEquidistantModel(p);
      case CameraModelType::kFov:
        return FovModel(p);
    }
    LONGMAP_CHECK(false, "unknown CameraModelType");
    return PinholeRadtanModel(p);
  }();

  Camera camera(type, width, height, std::move(params), std::move(model));
  // The corners are the pixels farthest from the principal point; with a monotonic radial
  // profile, inverting them means the whole image inverts (the tests check the full grid).
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(width - 1, 0), Eigen::Vector2d(0, height - 1),
        Eigen::Vector2d(width - 1, height - 1)}) {
    Eigen::Vector3d bearing;
    Eigen::Vector2d uv;
    if (!camera.Unproject(corner, &bearing) || !camera.Project(bearing, &uv) ||
        !((uv - corner).norm() <= kCornerRoundTripTolerancePx)) {
      return core::InvalidArgument(
          prefix + "distortion " + DistortionText(type, camera.params_) +
          " is not invertible at image corner (" + core::FormatDouble(corner.x()) + ", " +
          core::FormatDouble(corner.y()) + "): the lens model folds back or ends inside the " +
          std::to_string(width) + "x" + std::to_string(height) + " image");
    }
  }
  return camera;
}

bool Camera::Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                     ProjectionJacobianPoint* J_point, ProjectionJacobianParams* J_params) const {
  return std::visit([&](const auto& model) { return model.Project(p_C, uv, J_point, J_params); },
                    model_);
}

bool Camera::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const {
  return std::visit([&](const auto& model) { return model.Unproject(uv, bearing_C); }, model_);
}

bool Camera::IsInImage(const Eigen::Vector2d& uv, double margin_px) const {
  return uv.x() >= margin_px - 0.5 && uv.y() >= margin_px - 0.5 &&
         uv.x() < width_ - 0.5 - margin_px && uv.y() < height_ - 0.5 - margin_px;
}

}  // namespace longmap::sensors
