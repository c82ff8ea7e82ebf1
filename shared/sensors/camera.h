#pragma once

// A camera intrinsic model as a value type: model, image size and parameter vector. Projection
// dispatches on the model to the formulas in pinhole_radtan.h, pinhole_equidistant.h and fov.h,
// each of which states its formula and its Jacobians. Parameters are always [fx, fy, cx, cy, ...]:
//   kPinholeRadtan       fx fy cx cy k1 k2 p1 p2   EuRoC, Kalibr "pinhole-radtan", maplab
//                                                  "radial-tangential"
//   kPinholeEquidistant  fx fy cx cy k1 k2 k3 k4   Kalibr "pinhole-equi", maplab "equidistant"
//   kFov                 fx fy cx cy w             Devernay-Faugeras FOV / ATAN (Tango, ZR300
//                                                  fisheye), maplab "fisheye"
// Pixel convention: the centre of the top-left pixel is (0, 0) (OpenCV, Kalibr).

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sensors/fov.h"
#include "shared/sensors/pinhole_equidistant.h"
#include "shared/sensors/pinhole_radtan.h"

namespace longmap::sensors {

enum class CameraModelType { kPinholeRadtan, kPinholeEquidistant, kFov };

// "pinhole-radtan", "pinhole-equidistant", "fov".
const char* CameraModelName(CameraModelType type);
core::Expected<CameraModelType> CameraModelFromName(const std::string& name);
int NumCameraParams(CameraModelType type);
// The name of parameter `index` of a model ("fx", "k1", "w", ...), as used in error messages.
const char* CameraParamName(CameraModelType type, int index);

using ProjectionJacobianPoint = Eigen::Matrix<double, 2, 3>;
using ProjectionJacobianParams = Eigen::Matrix<double, 2, Eigen::Dynamic>;

class Camera {
 public:
  // Validates the parameter count, positive focal lengths and image size, a principal point
  // inside the image, and a finite, usable distortion: all parameters finite, w in (0, pi) for
  // fov, and a distortion that can be inverted at every corner pixel of the image (so that
  // Unproject succeeds on the whole image and the lens model does not fold back inside it).
  static core::Expected<Camera> Create(CameraModelType type, int width, int height,
                                       std::vector<double> params);

  CameraModelType type() const { return type_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& params() const { return params_; }
  double fx() const { return params_[0]; }
  double fy() const { return params_[1]; }
  double cx() const { return params_[2]; }
  double cy() const { return params_[3]; }

  // Projects a point in the camera frame to a pixel. Returns false where the model is undefined
  // (behind the camera, or outside the range where the distortion is monotonic); *uv is then
  // unspecified. The pixel may lie outside the image: use IsInImage. Jacobians are d uv / d p_C
  // and d uv / d params, computed only when asked for.
  bool Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
               ProjectionJacobianPoint* J_point = nullptr,
               ProjectionJacobianParams* J_params = nullptr) const;

  // The unit bearing vector in the camera frame of a pixel; false where the model cannot be
  // inverted. Project(Unproject(uv)) == uv to 1e-6 px over the whole image for valid models.
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const;

  // The image is the union of its pixels' squares, [-0.5, width - 0.5) x [-0.5, height - 0.5)
  // in the pixel-centre convention above; margin_px shrinks it on every side.
  bool IsInImage(const Eigen::Vector2d& uv, double margin_px = 0.0) const;

  // Mean focal length (px), e.g. to turn a pixel threshold into an angle.
  double MeanFocalLength() const { return 0.5 * (fx() + fy()); }

 private:
  // The model's formulas with their precomputed domain; built once from params_, which it
  // duplicates (Camera is immutable, so the two never diverge).
  using Model = std::variant<PinholeRadtanModel, PinholeEquidistantModel, FovModel>;

  Camera(CameraModelType type, int width, int height, std::vector<double> params, Model model)
      : type_(type),
        width_(width),
        height_(height),
        params_(std::move(params)),
        model_(std::move(model)) {}

  CameraModelType type_;
  int width_;
  int height_;
  std::vector<double> params_;
  Model model_;
};

}  // namespace longmap::sensors
