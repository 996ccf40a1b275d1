#include "popslam/io/image_io.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"

namespace popslam {

namespace {

void require_file(const std::string& path) {
  std::error_code ec;  // a name too long for the file system is not there either, not a filesystem_error
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, "image file does not exist");
}

// imread or imdecode of path's bytes, its failures as InputError naming path.
template <class Decode>
cv::Mat decode_or_throw(const std::string& path, Decode decode) {
  cv::Mat m;
  try {
    m = decode();
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, std::string("cannot decode image: ") + e.what());
  }
  if (m.empty()) throw InputError(path, 0, "not a readable image");
  return m;
}

std::vector<uchar> read_bytes(const std::string& path) {
  require_file(path);
  std::ifstream in(path, std::ios::binary);
  std::vector<uchar> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (b.empty()) throw InputError(path, 0, "empty file");  // imdecode's own message is an assertion
  return b;
}

// Only the formats the datasets use reach OpenCV's decoders: given other bytes
// imdecode tries every codec it was built with, and Debian's DICOM one (gdcm)
// aborts the process on some garbage (found by fuzz_images).
void require_known_format(const std::vector<uchar>& b, const std::string& path) {
  const auto at = [&](const char* sig, std::size_t n) { return b.size() >= n && std::memcmp(b.data(), sig, n) == 0; };
  const bool pnm = b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6';
  if (!(at("\x89PNG", 4) || at("\xFF\xD8\xFF", 3) || at("BM", 2) || pnm || at("II*\0", 4) || at("MM\0*", 4)))
    throw InputError(path, 0, "not a readable image (not PNG, JPEG, BMP, PNM or TIFF)");
}

cv::Mat decode_image(const std::vector<uchar>& b, const std::string& path) {
  require_known_format(b, path);
  return decode_or_throw(path, [&] { return cv::imdecode(b, cv::IMREAD_UNCHANGED); });
}

cv::Mat read_any(const std::string& path) { return decode_image(read_bytes(path), path); }

std::string type_name(const cv::Mat& m) {
  const int d = m.depth();
  const char* names[] = {"8U", "8S", "16U", "16S", "32S", "32F", "64F", "16F"};
  return std::to_string(m.channels()) + "-channel " + (d >= 0 && d < 8 ? names[d] : "?");
}

cv::Mat to_8bit(const cv::Mat& m, const std::string& path) {
  if (m.depth() == CV_8U) return m;
  if (m.depth() == CV_16U) {
    cv::Mat o;
    m.convertTo(o, CV_8U, 1.0 / 257.0);
    return o;
  }
  throw InputError(path, 0, "unsupported image type " + type_name(m));
}

// 8-bit (16-bit scaled) grey, BGR or BGRA as BGR.
cv::Mat to_bgr(const cv::Mat& raw, const std::string& path) {
  const cv::Mat m = to_8bit(raw, path);
  cv::Mat out;
  if (m.channels() == 1) cv::cvtColor(m, out, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, out, cv::COLOR_BGRA2BGR);
  else if (m.channels() == 3) out = m;
  else throw InputError(path, 0, "unsupported channel count " + std::to_string(m.channels()));
  return out;
}

// See image_file_complete.
bool bytes_complete(const std::vector<uchar>& b) {
  const auto u = [&](std::size_t i) -> std::size_t { return b[i]; };
  const auto be16 = [&](std::size_t i) { return (u(i) << 8) | u(i + 1); };
  const auto at = [&](std::size_t i, const char* s, std::size_t n) { return std::memcmp(b.data() + i, s, n) == 0; };
  if (b.size() >= 8 && at(0, "\x89PNG\r\n\x1a\n", 8)) {
    for (std::size_t i = 8; i + 8 <= b.size();) {  // chunks: length, type, data, CRC
      if (at(i + 4, "IEND", 4)) return true;
      i += 12 + ((be16(i) << 16) | be16(i + 2));
    }
    return false;
  }
  if (b.size() < 2 || u(0) != 0xFF || u(1) != 0xD8) return true;
  // Walk the segments to the first scan: an EXIF thumbnail before it has its
  // own end marker, and entropy-coded data never holds FF D9 (an FF there is
  // followed by 00 or a restart marker), so the image ends at the first FF D9
  // after it; data appended after that end is tolerated.
  std::size_t i = 2;
  for (;;) {
    if (i + 1 >= b.size() || u(i) != 0xFF) return false;
    while (i + 1 < b.size() && u(i + 1) == 0xFF) ++i;  // fill bytes
    if (i + 1 >= b.size()) return false;
    const std::size_t m = u(i + 1);
    if (m == 0xDA) break;
    if (m == 0xD9) return false;  // no scan at all
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) {  // markers without a length
      i += 2;
      continue;
    }
    if (i + 3 >= b.size()) return false;
    i += 2 + be16(i + 2);
  }
  for (std::size_t j = i + 2; j + 1 < b.size(); ++j)
    if (b[j] == 0xFF && b[j + 1] == 0xD9) return true;
  return false;
}

}  // namespace

cv::Mat load_rgb(const std::string& path) { return to_bgr(read_any(path), path); }

cv::Mat load_rgb_if_complete(const std::string& path) {
  const std::vector<uchar> b = read_bytes(path);
  if (!bytes_complete(b)) return {};  // true for formats it cannot judge: decode_image refuses the unknown ones
  return to_bgr(decode_image(b, path), path);
}

cv::Mat load_gray(const std::string& path) {
  cv::Mat m = to_8bit(read_any(path), path);
  cv::Mat out;
  if (m.channels() == 3) cv::cvtColor(m, out, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4) cv::cvtColor(m, out, cv::COLOR_BGRA2GRAY);
  else if (m.channels() == 1) out = m;
  else throw InputError(path, 0, "unsupported channel count " + std::to_string(m.channels()));
  return out;
}

cv::Mat load_depth(const std::string& path, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) throw Error("load_depth: scale must be positive");
  const cv::Mat m = read_any(path);
  if (m.type() != CV_16UC1)
    throw InputError(path, 0, "depth must be a 16-bit single-channel PNG, got " + type_name(m));
  cv::Mat out;
  m.convertTo(out, CV_32F, 1.0 / scale);
  return out;
}

void write_depth_png(const std::string& path, const cv::Mat& depth_m, double scale) {
  if (depth_m.type() != CV_32FC1) throw Error("write_depth_png: depth must be CV_32FC1 metres");
  if (!(scale > 0) || !std::isfinite(scale)) throw Error("write_depth_png: scale must be positive");
  cv::Mat raw(depth_m.size(), CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* s = depth_m.ptr<float>(r);
    uint16_t* d = raw.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double v = static_cast<double>(s[c]) * scale;
      // !(v > 0) also catches NaN; inf is no measurement either: missing.
      if (!(v > 0) || !std::isfinite(v)) d[c] = 0;
      else d[c] = static_cast<uint16_t>(std::min(65535.0, std::round(v)));
    }
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, raw);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path, 0, "cannot write depth image");
}

cv::Mat load_mask(const std::string& path) {
  const cv::Mat m = read_any(path);
  if (m.depth() != CV_8U) throw InputError(path, 0, "mask must be an 8-bit image, got " + type_name(m));
  cv::Mat g;
  if (m.channels() == 1) g = m;
  else if (m.channels() == 3) cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4) cv::cvtColor(m, g, cv::COLOR_BGRA2GRAY);
  else throw InputError(path, 0, "unsupported channel count " + std::to_string(m.channels()));
  cv::Mat out;
  cv::compare(g, 0, out, cv::CMP_GT);  // 255 where non-zero
  return out;
}

std::optional<cv::Size> image_file_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24];
  if (!in.read(reinterpret_cast<char*>(h), 2)) return std::nullopt;
  const auto be16 = [](const unsigned char* p) { return (p[0] << 8) | p[1]; };
  const auto be32 = [&](const unsigned char* p) { return (be16(p) << 16) | be16(p + 2); };
  if (h[0] == 0x89 && h[1] == 'P') {  // PNG: the signature, then IHDR with width and height
    if (!in.read(reinterpret_cast<char*>(h + 2), 22) || std::memcmp(h + 12, "IHDR", 4) != 0) return std::nullopt;
    return cv::Size(be32(h + 16), be32(h + 20));
  }
  if (h[0] != 0xFF || h[1] != 0xD8) return std::nullopt;
  for (;;) {  // JPEG: segments up to the first frame header (SOF0-15 but DHT, JPG, DAC)
    if (in.get() != 0xFF) return std::nullopt;
    int m = in.get();
    while (m == 0xFF) m = in.get();  // fill bytes
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) continue;  // markers without a length
    if (m == EOF || m == 0xD9 || m == 0xDA || !in.read(reinterpret_cast<char*>(h), 2)) return std::nullopt;
    const int len = be16(h);
    if (len < 2) return std::nullopt;
    if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
      if (!in.read(reinterpret_cast<char*>(h), 5)) return std::nullopt;
      return cv::Size(be16(h + 3), be16(h + 1));  // precision, height, width
    }
    in.seekg(len - 2, std::ios::cur);
  }
}

bool image_file_complete(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return true;
  return bytes_complete(std::vector<uchar>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
}

}  // namespace popslam
