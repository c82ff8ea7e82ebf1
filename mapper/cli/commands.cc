#include "mapper/cli/command.h"

namespace longmap::cli {

int RunEvalTraj(int argc, char** argv);

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"eval-traj", "align an estimated trajectory to ground truth; ATE and RPE", RunEvalTraj},
  };
  return commands;
}

}  // namespace longmap::cli
