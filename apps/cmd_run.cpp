#include "commands.h"
namespace popslam::cli {
void add_run_command(CLI::App& /*app*/) {}  // filled by the SLAM work (issue 5)
}  // namespace popslam::cli
