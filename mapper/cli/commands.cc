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

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"eval-traj", "ATE and RPE of an estimated trajectory against ground truth", RunEvalTraj},
      {"stats", "counts of a map: missions, vertices, landmarks, observations, edges", RunStats},
      {"check", "consistency check of a map; exit 1 with the first problem", RunCheck},
      {"keyframe", "keep keyframes by maplab's heuristic, merge the other vertices", RunKeyframe},
      {"filter-landmarks", "mark landmarks good/bad by maplab's quality rules", RunFilterLandmarks},
      {"retriangulate", "retriangulate every landmark, then update its quality", RunRetriangulate},
      {"join", "missions of several maps side by side in one map", RunJoin},
      {"export-traj", "a mission's vertex poses as a TUM or EuRoC trajectory", RunExportTraj},
      {"sim", "simulated datasets: a multi-session city walk, or renders along a trajectory", RunSim},
      {"devices", "the V4L2 cameras and USB IMUs present, with formats and identities", RunDevices},
      {"record", "record a live or replayed sensor source to an ASL dataset folder", RunRecord},
  };
  return commands;
}

}  // namespace longmap::cli
