// Images as the run reads them: colour frames (cut short or not), floor masks, depth maps.
#include "fuzz_input.h"
#include "popslam/io/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fz = popslam::fuzz;
  if (size > 1 << 16) return 0;  // the decoders' own limits are not ours to fuzz
  const std::string path = fz::write_file("image.png", {reinterpret_cast<const char*>(data), size});
  fz::parse([&] { popslam::load_rgb_if_complete(path); });
  fz::parse([&] { popslam::load_mask(path); });
  fz::parse([&] { popslam::load_depth(path); });
  fz::parse([&] { popslam::image_file_size(path); });
  return 0;
}
