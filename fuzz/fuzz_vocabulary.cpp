// The place-recognition vocabulary file (loop_closure.vocabulary): a binary
// format with a header, a node table and a checksum.
#include "fuzz_input.h"
#include "popslam/core/error.h"
#include "popslam/place/vocabulary.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = popslam::fuzz::write_file("vocabulary.bin", {reinterpret_cast<const char*>(data), size});
  try {
    popslam::Vocabulary::load(path);
  } catch (const popslam::Error&) {
  }
  return 0;
}
