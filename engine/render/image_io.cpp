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

void write_atomically(const cv::Mat& image, const std::string& path) {
  const std::string tmp = path + ".tmp.png";
  bool ok = false;
  try {
    ok = cv::imwrite(tmp, image);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw core::InputError(path, "cannot write the PNG (is the folder there and writable?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw core::InputError(path, "cannot write the PNG: " + ec.message());
  }
}

}  // namespace

void write_png(const Frame& frame, const std::string& path) {
  SKY_DEMAND(frame.rgb.size() == frame.pixels() * 3 && frame.pixels() > 0);
  cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<uint8_t*>(frame.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  write_atomically(bgr, path);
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
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Frame frame;
  frame.width = rgb.cols;
  frame.height = rgb.rows;
  frame.rgb.assign(rgb.data, rgb.data + frame.pixels() * 3);
  return frame;
}

}  // namespace skytopia::render
