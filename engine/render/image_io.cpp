#include "engine/render/image_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "engine/core/error.h"

namespace skytopia::render {

namespace {

// `ext` (".png" or ".jpg") picks the encoder: the temporary file keeps the extension.
void write_atomically(const cv::Mat& image, const std::string& path,
                      const std::string& ext = ".png", const std::vector<int>& params = {}) {
  const std::string tmp = path + ".tmp" + ext;
  bool ok = false;
  try {
    ok = cv::imwrite(tmp, image, params);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw core::InputError(path, "cannot write the image (is the folder there and writable?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw core::InputError(path, "cannot write the image: " + ec.message());
  }
}

cv::Mat to_bgr(const Frame& frame) {
  SKY_DEMAND(frame.rgb.size() == frame.pixels() * 3 && frame.pixels() > 0);
  cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<uint8_t*>(frame.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

Frame from_bgr(const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Frame frame;
  frame.width = rgb.cols;
  frame.height = rgb.rows;
  frame.rgb.assign(rgb.data, rgb.data + frame.pixels() * 3);
  return frame;
}

}  // namespace

void write_png(const Frame& frame, const std::string& path) {
  write_atomically(to_bgr(frame), path);
}

void write_jpeg(const Frame& frame, const std::string& path, int quality) {
  write_atomically(to_bgr(frame), path, ".jpg", {cv::IMWRITE_JPEG_QUALITY, quality});
}

std::vector<uint8_t> encode_jpeg(const Frame& frame, int quality) {
  std::vector<uint8_t> bytes;
  SKY_DEMAND(cv::imencode(".jpg", to_bgr(frame), bytes, {cv::IMWRITE_JPEG_QUALITY, quality}));
  return bytes;
}

Frame decode_image(std::span<const uint8_t> bytes, const std::string& source) {
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<uint8_t*>(bytes.data())),
        cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
  }
  if (bgr.empty()) throw core::InputError(source, "not a decodable image (PNG or JPEG)");
  return from_bgr(bgr);
}

void write_depth_png(const Frame& frame, const std::string& path) {
  SKY_DEMAND(frame.depth.size() == frame.pixels() && frame.pixels() > 0);
  cv::Mat mm(frame.height, frame.width, CV_16UC1);
  for (int v = 0; v < frame.height; ++v) {
    for (int u = 0; u < frame.width; ++u) {
      const float d = frame.depth[static_cast<size_t>(v) * frame.width + u];
      mm.at<uint16_t>(v, u) =
          static_cast<uint16_t>(std::clamp(std::lround(d * 1000.f), 0L, 65535L));
    }
  }
  write_atomically(mm, path);
}

Frame read_png(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw core::InputError(path, "no such image file");
  cv::Mat bgr;
  try {
    bgr = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
  }
  if (bgr.empty()) throw core::InputError(path, "not a readable image (PNG or JPEG)");
  return from_bgr(bgr);
}

}  // namespace skytopia::render
