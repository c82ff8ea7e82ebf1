// `longmap eval-traj` end to end: the built binary (LONGMAP_BIN_DIR) on trajectories written in
// the test, with the truth known by construction.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/QR>
#include <nlohmann/json.hpp>

#include "shared/core/atomic_file.h"
#include "shared/core/so3.h"
#include "shared/io/trajectory.h"
#include "shared/map/storage.h"
#include "tests/testing/cli_test.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap {
namespace {

using testing::RunResult;

class EvalTrajCliTest : public testing::CliTest {
 protected:
  RunResult Run(const std::string& args) { return CliTest::Run("eval-traj " + args); }

  std::string WriteTrajectory(const std::string& name, const io::Trajectory& trajectory,
                              io::TrajectoryFormat format) {
    const std::string path = Path(name);
    EXPECT_TRUE(io::WriteTrajectory(path, trajectory, format).ok());
    return path;
  }
};

// 3000 poses at 200 Hz (15 s) on a 3D curve with a turning, rolling body.
io::Trajectory GroundTruth(int n = 3000) {
  io::Trajectory trajectory;
  for (int i = 0; i < n; ++i) {
    const double s = 0.005 * i;
    io::StampedPose pose;
    pose.t_ns = 1403636579763555527 + i * 5'000'000;
    pose.T_W_B = core::SE3(
        core::ExpSO3(Eigen::Vector3d(0.3 * std::sin(s), 0.2 * std::cos(0.5 * s), 0.9 * s)),
        Eigen::Vector3d(6 * std::sin(0.4 * s), 4 * std::sin(0.9 * s), 0.5 * std::cos(0.3 * s)));
    trajectory.poses.push_back(pose);
  }
  return trajectory;
}

// The estimate's frame: p_E = 2.5 R p_G + t, so the alignment onto the ground truth has s = 0.4.
constexpr double kScaleEstimateFromGt = 2.5;

io::Trajectory Sim3Copy(const io::Trajectory& trajectory) {
  const Eigen::Quaterniond q = core::ExpSO3(Eigen::Vector3d(0.7, -0.4, 2.2));
  const Eigen::Vector3d t(30.0, -12.0, 4.0);
  io::Trajectory out = trajectory;
  for (io::StampedPose& pose : out.poses) {
    pose.T_W_B = core::SE3(q * pose.T_W_B.q(), kScaleEstimateFromGt * (q * pose.T_W_B.t()) + t);
  }
  return out;
}

TEST_F(EvalTrajCliTest, Sim3CopyReportsInverseScaleAndZeroError) {
  const io::Trajectory gt = GroundTruth();
  const std::string gt_path = WriteTrajectory("gt.tum", gt, io::TrajectoryFormat::kTum);
  const std::string est_path =
      WriteTrajectory("est.csv", Sim3Copy(gt), io::TrajectoryFormat::kEuroc);
  const RunResult run =
      Run("--gt " + gt_path + " --est " + est_path + " --align sim3 --rpe-delta-m 2 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = LastJsonLine(run.out);
  EXPECT_EQ(j["poses"], 3000);  // TUM seconds and EuRoC ns associate exactly
  EXPECT_NEAR(j["scale"].get<double>(), 1.0 / kScaleEstimateFromGt, /*max_scale_error=*/1e-12);
  EXPECT_NEAR(j["alignment"]["scale"].get<double>(), 0.4, 1e-12);
  EXPECT_LT(j["ate_rmse_m"].get<double>(), /*max_ate_m=*/1e-9);
  EXPECT_LT(j["ate_max_m"].get<double>(), 1e-9);
  EXPECT_GT(j["rpe_pairs"].get<int>(), 5);
  EXPECT_LT(j["rpe_trans_rmse_m"].get<double>(), 1e-9);  // scale applied before RPE
  EXPECT_LT(j["rpe_rot_rmse_deg"].get<double>(), 1e-6);
  // The transform maps the estimate into the ground truth: apply it to an estimated position.
  const nlohmann::json& m = j["alignment"]["matrix"];
  const Eigen::Vector3d p_E = Sim3Copy(gt).poses[1234].T_W_B.t();
  for (int r = 0; r < 3; ++r) {
    const double p_G = m[r][0].get<double>() * p_E.x() + m[r][1].get<double>() * p_E.y() +
                       m[r][2].get<double>() * p_E.z() + m[r][3].get<double>();
    EXPECT_NEAR(p_G, gt.poses[1234].T_W_B.t()[r], 1e-9);
  }
  EXPECT_NE(run.out.find("alignment sim3: scale 0.400000000"), std::string::npos) << run.out;
}

// Zero-mean noise m_i orthogonal to [1, z - mean(z)]: then the least-squares Sim3 of the noisy
// copy onto the clean one is exactly the identity (the Umeyama cross-covariance is the symmetric
// positive covariance of z), so the ATE after alignment is |m_i| and its RMSE is known exactly.
std::vector<Eigen::Vector3d> AlignmentNeutralNoise(const std::vector<Eigen::Vector3d>& z,
                                                   double rmse_m, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Index n = static_cast<Eigen::Index>(z.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : z) mean += p / double(n);
  Eigen::MatrixXd basis(n, 4), noise(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    basis.row(i) << 1.0, (z[i] - mean).transpose();
    noise.row(i) << normal(rng), normal(rng), normal(rng);
  }
  const Eigen::MatrixXd q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(basis).householderQ() * Eigen::MatrixXd::Identity(n, 4);
  noise -= q * (q.transpose() * noise);
  noise *= rmse_m / std::sqrt(noise.squaredNorm() / double(n));
  std::vector<Eigen::Vector3d> m;
  for (Eigen::Index i = 0; i < n; ++i) m.push_back(noise.row(i).transpose());
  return m;
}

TEST_F(EvalTrajCliTest, NoisyCopyReportsTheNoiseRmse) {
  constexpr double kNoiseRmseM = 0.05;
  const io::Trajectory clean = GroundTruth();
  std::vector<Eigen::Vector3d> z;
  for (const io::StampedPose& pose : clean.poses) z.push_back(pose.T_W_B.t());
  const std::vector<Eigen::Vector3d> m = AlignmentNeutralNoise(z, kNoiseRmseM, 42);
  io::Trajectory gt = clean;  // the ground truth carries the noise, the estimate is exact + Sim3
  double sum_m = 0.0, max_m = 0.0;
  for (size_t i = 0; i < m.size(); ++i) {
    gt.poses[i].T_W_B = core::SE3(clean.poses[i].T_W_B.q(), z[i] - m[i]);
    sum_m += m[i].norm();
    max_m = std::max(max_m, m[i].norm());
  }
  const std::string gt_path = WriteTrajectory("gt.csv", gt, io::TrajectoryFormat::kEuroc);
  const std::string est_path =
      WriteTrajectory("est.tum", Sim3Copy(clean), io::TrajectoryFormat::kTum);
  const RunResult run = Run("--gt " + gt_path + " --est " + est_path + " --align sim3 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = LastJsonLine(run.out);
  EXPECT_EQ(j["poses"], 3000);
  EXPECT_NEAR(j["ate_rmse_m"].get<double>(), kNoiseRmseM, /*max_rmse_error_m=*/1e-9);
  EXPECT_NEAR(j["ate_mean_m"].get<double>(), sum_m / double(m.size()), 1e-9);
  EXPECT_NEAR(j["ate_max_m"].get<double>(), max_m, 1e-9);
  EXPECT_NEAR(j["scale"].get<double>(), 1.0 / kScaleEstimateFromGt, 1e-12);
}

// longmapd's map-frame poses are scored through the map's own ground-truth alignment: a map of
// a corridor whose frame G is T_W_G away from the ground-truth world W, and an estimate in G that
// is the keyframes' truth shifted by a constant 2 cm. --locmap aligns G from the keyframes, not
// the estimate, so the 2 cm stay in the score; an se3 fit of the estimate would absorb them.
TEST_F(EvalTrajCliTest, LocmapScoresMapFramePosesThroughTheMapsGroundTruthAlignment) {
  const core::SE3 T_W_G(core::ExpSO3(Eigen::Vector3d(0.0, 0.0, 0.8)),
                        Eigen::Vector3d(40.0, -15.0, 1.0));
  map::IdGenerator ids(5);
  testing::SyntheticMapOptions options;
  options.vertices_per_mission = 40;
  testing::SyntheticMap synthetic = testing::BuildSyntheticMap(options, &ids);
  for (auto& [id, landmark] : synthetic.map.landmarks()) {
    synthetic.map.MutableLandmark(id).quality = map::LandmarkQuality::kGood;  // export-loc keeps
  }
  io::Trajectory gt, est;
  const Eigen::Vector3d offset_G(0.02, 0.0, 0.0);  // the estimate's error, in G
  for (const auto& [id, vertex] : synthetic.map.vertices()) {
    // One mission with a known base frame: its M is G, T_G_I = T_M_I.
    const core::SE3 T_W_I = T_W_G * vertex.T_M_I;
    synthetic.map.MutableVertex(id).T_W_I_ground_truth = T_W_I;
    gt.poses.push_back({vertex.t_ns, T_W_I, std::nullopt, std::nullopt, std::nullopt});
    est.poses.push_back({vertex.t_ns, core::SE3(vertex.T_M_I.q(), vertex.T_M_I.t() + offset_G),
                         std::nullopt, std::nullopt, std::nullopt});
  }
  const auto by_time = [](const io::StampedPose& a, const io::StampedPose& b) {
    return a.t_ns < b.t_ns;
  };
  std::sort(gt.poses.begin(), gt.poses.end(), by_time);
  std::sort(est.poses.begin(), est.poses.end(), by_time);
  const std::string map_path = Path("corridor.lmap");
  ASSERT_TRUE(map::SaveMap(synthetic.map, map_path).ok());
  const std::string loc = Path("corridor.loc");
  const RunResult exported = CliTest::Run("export-loc '" + map_path + "' -o '" + loc + "'");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const std::string gt_path = WriteTrajectory("gt.csv", gt, io::TrajectoryFormat::kEuroc);
  const std::string est_path = WriteTrajectory("poses.csv", est, io::TrajectoryFormat::kEuroc);

  RunResult run = Run("--gt " + gt_path + " --est " + est_path + " --locmap " + loc + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json j = LastJsonLine(run.out);
  EXPECT_EQ(j["align"], "map_ground_truth");
  EXPECT_EQ(j["locmap"], loc);
  EXPECT_EQ(j["poses"], 40);
  EXPECT_NEAR(j["ate_rmse_m"].get<double>(), offset_G.norm(), /*max_ate_error_m=*/1e-6);
  EXPECT_NEAR(j["ate_max_m"].get<double>(), offset_G.norm(), 1e-6);
  // The reported transform is the map's T_W_G.
  EXPECT_NEAR(j["alignment"]["translation_m"][0].get<double>(), T_W_G.t().x(), 1e-6);
  EXPECT_NEAR(j["alignment"]["translation_m"][1].get<double>(), T_W_G.t().y(), 1e-6);
  EXPECT_NE(run.out.find("alignment map_ground_truth (se3 on " + loc), std::string::npos)
      << run.out;

  // A rigid fit of the estimate itself absorbs the constant error.
  run = Run("--gt " + gt_path + " --est " + est_path + " --align se3 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_LT(LastJsonLine(run.out)["ate_rmse_m"].get<double>(), 1e-6);

  // The map is aligned rigidly, never by Sim(3) or not at all.
  run = Run("--gt " + gt_path + " --est " + est_path + " --locmap " + loc + " --align sim3");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--align must be se3 or yaw, got sim3"), std::string::npos) << run.err;
}

TEST_F(EvalTrajCliTest, KittiFilesAssociateByIndex) {
  const io::Trajectory gt = GroundTruth(200);
  const std::string gt_path = WriteTrajectory("gt.txt", gt, io::TrajectoryFormat::kKitti);
  const std::string est_path =
      WriteTrajectory("est.txt", Sim3Copy(gt), io::TrajectoryFormat::kKitti);
  const RunResult run = Run("--gt " + gt_path + " --est " + est_path + " --align sim3 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = LastJsonLine(run.out);
  EXPECT_EQ(j["association"], "index");
  EXPECT_EQ(j["gt_format"], "kitti");
  EXPECT_EQ(j["poses"], 200);
  EXPECT_LT(j["ate_rmse_m"].get<double>(), 1e-9);
}

TEST_F(EvalTrajCliTest, MissingFileFailsNamingIt) {
  const std::string gt_path =
      WriteTrajectory("gt.tum", GroundTruth(10), io::TrajectoryFormat::kTum);
  const std::string missing = dir_ / "missing.tum";
  const RunResult run = Run("--gt " + gt_path + " --est " + missing + " --json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(run.err, "longmap eval-traj: estimate: not found: " + missing + ": cannot open file\n");
  EXPECT_EQ(run.out, "");
}

TEST_F(EvalTrajCliTest, BadLineFailsNamingFileAndLine) {
  const std::string est_path =
      WriteTrajectory("est.tum", GroundTruth(10), io::TrajectoryFormat::kTum);
  const std::string gt_path = dir_ / "gt.tum";
  ASSERT_TRUE(core::WriteFileAtomically(gt_path,
                                        "# t x y z qx qy qz qw\n"
                                        "0 0 0 0 0 0 0 1\n"
                                        "1 0 0 zero 0 0 0 1\n")
                  .ok());
  const RunResult run = Run("--gt " + gt_path + " --est " + est_path);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(run.err, "longmap eval-traj: ground truth: parse error: " + gt_path +
                         ":3: field 4 'tz': expected a finite number, got 'zero'\n");
}

TEST_F(EvalTrajCliTest, BadOptionsFail) {
  EXPECT_NE(Run("--gt a --est b --align se2").exit_code, 0);
  EXPECT_NE(Run("--est b").exit_code, 0);  // --gt is required
  EXPECT_NE(Run("--gt a --est b --rpe-delta-m -1").exit_code, 0);
}

TEST_F(EvalTrajCliTest, HelpStatesTheDefinitions) {
  const RunResult run = Run("--help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* definition : {"rmse = sqrt(mean e_i^2)", "E_ij = (G_i^-1 G_j)^-1 (A_i^-1 A_j)",
                                 "whenever it reaches\n              D (>= D) mark the pose",
                                 "an estimate\n              2.5 times too large has scale 0.4"}) {
    EXPECT_NE(run.out.find(definition), std::string::npos) << definition;
  }
}

}  // namespace
}  // namespace longmap
