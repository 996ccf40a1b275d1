#pragma once
// Base64 (RFC 4648, with padding): binary data inside the report's JSON.
#include <cstddef>
#include <string>

namespace popslam {

std::string base64_encode(const void* data, std::size_t size);

}  // namespace popslam
