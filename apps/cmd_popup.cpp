#include "commands.h"
namespace popslam::cli {
void add_popup_command(CLI::App& /*app*/) {}  // filled by the pop-up work (issue 4)
}  // namespace popslam::cli
