// The renderer's YAML inputs: a scene file (`synth --scene`) and its options
// (`synth --config`), which go through the same option reader as `run --config`.
#include "fuzz_input.h"
#include "popslam/core/error.h"
#include "popslam/core/yaml_config.h"
#include "popslam/synth/scene.h"
#include "popslam/synth/synth_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = popslam::fuzz::write_file("scene.yaml", {reinterpret_cast<const char*>(data), size});
  try {
    popslam::synth::load_scene(path);
  } catch (const popslam::Error&) {
  }
  try {
    popslam::synth::SynthOptions opt;
    popslam::load_options(path, opt);
    popslam::check_options_from(path, [&] { opt.check(); });
  } catch (const popslam::Error&) {
  }
  return 0;
}
