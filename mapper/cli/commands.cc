#include "mapper/cli/command.h"

namespace longmap::cli {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {};
  return commands;
}

}  // namespace longmap::cli
