#include "mapper/cli/command.h"

namespace longmap::cli {

int RunEvalTraj(int argc, char** argv);  // eval_traj.cc

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"eval-traj", "ATE and RPE of an estimated trajectory against ground truth", RunEvalTraj},
  };
  return commands;
}

}  // namespace longmap::cli
