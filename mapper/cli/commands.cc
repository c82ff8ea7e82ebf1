#include "mapper/cli/command.h"

namespace longmap::cli {

int RunEvalTraj(int argc, char** argv);  // eval_traj.cc
int RunStats(int argc, char** argv);          // stats.cc
int RunCheck(int argc, char** argv);          // check.cc
int RunKeyframe(int argc, char** argv);       // keyframe.cc
int RunFilterLandmarks(int argc, char** argv);  // filter_landmarks.cc
int RunRetriangulate(int argc, char** argv);  // retriangulate.cc
int RunJoin(int argc, char** argv);           // join.cc
int RunExportTraj(int argc, char** argv);     // export_traj.cc
int RunSim(int argc, char** argv);            // sim.cc
int RunDevices(int argc, char** argv);        // devices.cc
int RunRecord(int argc, char** argv);         // record.cc
int RunEcho(int argc, char** argv);           // echo.cc
int RunIngest(int argc, char** argv);         // ingest.cc
int RunTrainProjection(int argc, char** argv);  // train_projection.cc
int RunExportLoc(int argc, char** argv);        // export_loc.cc
int RunLocalize(int argc, char** argv);         // localize.cc
int RunBenchLoc(int argc, char** argv);         // bench_loc.cc
int RunOptimize(int argc, char** argv);         // optimize.cc
int RunBenchBa(int argc, char** argv);          // bench_ba.cc
int RunSummarize(int argc, char** argv);        // summarize.cc
int RunAlign(int argc, char** argv);            // align.cc
int RunRelax(int argc, char** argv);            // relax.cc
int RunMergeLandmarks(int argc, char** argv);   // merge_landmarks.cc
int RunBuild(int argc, char** argv);            // build.cc
int RunPosegraph(int argc, char** argv);        // posegraph.cc
int RunBal(int argc, char** argv);              // bal.cc

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"eval-traj", "ATE and RPE of an estimated trajectory against ground truth", RunEvalTraj},
      {"stats", "counts of a map: missions, vertices, landmarks, observations, edges", RunStats},
      {"check", "consistency check of a map; exit 1 with the first problem", RunCheck},
      {"keyframe", "keep keyframes by maplab's heuristic, merge the other vertices", RunKeyframe},
      {"filter-landmarks", "mark landmarks good/bad by maplab's quality rules", RunFilterLandmarks},
      {"retriangulate", "retriangulate every landmark, then update its quality", RunRetriangulate},
      {"join", "missions of several maps side by side in one map", RunJoin},
      {"align", "anchor missions in the global frame by localizing them against each other", RunAlign},
      {"relax", "loop closure + pose-graph relaxation with switchable constraints", RunRelax},
      {"posegraph", "robust optimization of a 2D/3D g2o pose graph (switchable, Cauchy, chordal init)", RunPosegraph},
      {"bal", "bundle adjustment of a BAL (Bundle Adjustment in the Large) problem", RunBal},
      {"merge-landmarks", "merge landmarks the loop detector matched across missions and revisits", RunMergeLandmarks},
      {"build", "the multi-session pipeline: join, keyframe, align, relax, merge, optimize, ...", RunBuild},
      {"export-traj", "a mission's vertex poses as a TUM or EuRoC trajectory", RunExportTraj},
      {"sim", "simulated datasets: a multi-session city walk, or renders along a trajectory", RunSim},
      {"devices", "the V4L2 cameras and USB IMUs present, with formats and identities", RunDevices},
      {"record", "record a live or replayed sensor source to an ASL dataset folder", RunRecord},
      {"echo", "subscribe to longmapd's DDS poses / odometry / status and print them", RunEcho},
      {"ingest", "VIO over an ASL dataset into a single-session map", RunIngest},
      {"train-projection", "learn the descriptor projection from a map's feature tracks", RunTrainProjection},
      {"export-loc", "the localization map (landmarks, projected descriptors, index) of a map", RunExportLoc},
      {"localize", "localize every frame of a dataset against a localization map, and score it", RunLocalize},
      {"bench-loc", "localization speed and recall on a paper-scale synthetic map", RunBenchLoc},
      {"optimize", "full-batch visual-inertial optimization (reprojection + IMU terms)", RunOptimize},
      {"bench-ba", "full-batch VI optimization speed and memory at the paper's scale", RunBenchBa},
      {"summarize", "keep the N landmarks most useful for localization (ILP)", RunSummarize},
  };
  return commands;
}

}  // namespace longmap::cli
