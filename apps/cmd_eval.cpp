#include "commands.h"
namespace popslam::cli {
void add_eval_commands(CLI::App& /*app*/) {}  // filled by the eval work (issue 2)
}  // namespace popslam::cli
