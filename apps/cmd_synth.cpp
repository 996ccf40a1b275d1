#include "commands.h"
namespace popslam::cli {
void add_synth_command(CLI::App& /*app*/) {}  // filled by the synth work (issue 3)
}  // namespace popslam::cli
