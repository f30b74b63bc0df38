#include "server/cli/scene_render.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/render/depth_picture.h"
#include "engine/render/image_io.h"
#include "engine/render/renderer.h"
#include "engine/render/top_down_map.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_folder.h"
#include "engine/scene/scene_generator.h"
#include "policy/depth_training.h"
#include "policy/mono_depth_agent.h"
#include "server/cli/args.h"
#include "server/cli/progress.h"

namespace skytopia::server::cli {

namespace {

namespace fs = std::filesystem;

constexpr float kDegToRad = static_cast<float>(M_PI) / 180.f;

// "256" or "640x480".
std::pair<int, int> parse_size(const std::string& text) {
  const size_t x = text.find('x');
  auto side = [&](const std::string& s) {
    const std::vector<float> v = parse_numbers(s, "--size");
    if (v.size() != 1 || v[0] != std::floor(v[0]) || v[0] < 16 || v[0] > 8192) {
      throw core::InputError("--size", "'" + text + "' is not a size: give N or WxH, 16..8192");
    }
    return static_cast<int>(v[0]);
  };
  if (x == std::string::npos) return {side(text), side(text)};
  return {side(text.substr(0, x)), side(text.substr(x + 1))};
}

struct RenderArgs {
  std::string target;
  std::string pose;
  std::string size = "256";
  float fov = render::kDefaultFovDeg;
  std::string renderer = "auto";
  int threads = 0;
  int orbit = 0;
  float radius = 0.f;
  std::string out;
  std::string depth;
  std::string seen;
  std::string depth_net = std::string(SKYTOPIA_ASSETS_DIR) + "/depth/reactive-mono.pt";
};

// The view, the renderer's depth and the depth net's, side by side in one colour PNG.
void write_seen(const render::Frame& f, const RenderArgs& a) {
  policy::MonoDepthAgent net(a.depth_net);
  const render::Frame truth = render::depth_picture(f);
  const render::Frame predicted = render::depth_picture(net.see(f));
  render::write_png(render::side_by_side({&f, &truth, &predicted}), a.seen);
  std::printf("wrote %s (the view, its depth and what %s sees; bright is near)\n", a.seen.c_str(),
              a.depth_net.c_str());
}

void write_view(render::Renderer& r, const render::Camera& cam, const RenderArgs& a) {
  const std::string& out = a.out;
  const std::string& depth_out = a.depth;
  const auto t0 = std::chrono::steady_clock::now();
  const render::Frame f = r.render(cam, {.depth = !depth_out.empty() || !a.seen.empty()});
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  render::write_png(f, out);
  std::printf("wrote %s (%dx%d, %s renderer, %.1f ms)\n", out.c_str(), f.width, f.height,
              r.name().c_str(), ms);
  if (!depth_out.empty()) {
    render::write_depth_png(f, depth_out);
    std::printf("wrote %s (16-bit depth, millimetres)\n", depth_out.c_str());
  }
  if (!a.seen.empty()) write_seen(f, a);
}

void run_render(const RenderArgs& a) {
  if ((a.orbit > 0) == !a.pose.empty()) {
    throw core::InputError("scene render",
                           "give either --pose x,y,z,yaw[,pitch,roll] or --orbit N");
  }
  if (a.orbit > 0 && !a.depth.empty()) {
    throw core::InputError("--depth", "goes with --pose; --orbit writes colour views only");
  }
  if (a.orbit > 0 && !a.seen.empty()) {
    throw core::InputError("--seen", "goes with --pose; --orbit writes colour views only");
  }
  if (!(a.fov > 1.f && a.fov < 179.f))
    throw core::InputError("--fov", "must be in (1, 179) degrees");
  if (!a.seen.empty()) policy::read_depth_meta(a.depth_net);  // a bad file fails before the render
  const auto [width, height] = parse_size(a.size);
  const render::Backend backend = render::parse_backend(a.renderer);
  const render::Intrinsics k = render::Intrinsics::from_fov(a.fov, width, height);

  const std::string dir = scene::scene_dir(a.target);
  const scene::Scene s = scene::load_scene(dir, scene::kGaussians);
  std::unique_ptr<render::Renderer> r = render::make_renderer(backend, a.threads);
  r->set_cloud(s.gaussians, s.spec.transform);

  if (a.orbit == 0) {
    const std::vector<float> p = parse_numbers(a.pose, "--pose");
    if (p.size() != 4 && p.size() != 6) {
      throw core::InputError("--pose", "give x,y,z,yaw or x,y,z,yaw,pitch,roll (metres, degrees)");
    }
    const float pitch = p.size() == 6 ? p[4] : 0.f, roll = p.size() == 6 ? p[5] : 0.f;
    const render::Camera cam = render::Camera::from_body(
        k, {p[0], p[1], p[2]},
        render::orientation_from_ypr(p[3] * kDegToRad, pitch * kDegToRad, roll * kDegToRad), {});
    write_view(*r, cam, a);
    return;
  }

  // A turntable: N level views from a circle around the bounds at their mid height, each looking
  // at the centre. Without --radius the circle lies just outside the bounds, so an object capture
  // is seen whole from outside rather than from within it.
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec || !fs::is_directory(a.out))
    throw core::InputError(a.out, "cannot create the output folder");
  const Eigen::Vector3f centre = s.spec.bounds.center();
  const Eigen::Vector3f extent = s.spec.bounds.max - s.spec.bounds.min;
  const float radius = a.radius > 0.f ? a.radius : 0.6f * std::hypot(extent.x(), extent.y());
  Progress bar("rendering", static_cast<size_t>(a.orbit));
  for (int i = 0; i < a.orbit; ++i) {
    const float angle = 2.f * static_cast<float>(M_PI) * static_cast<float>(i) / a.orbit;
    const Eigen::Vector3f eye =
        centre + radius * Eigen::Vector3f(std::cos(angle), std::sin(angle), 0.f);
    const float yaw = angle + static_cast<float>(M_PI);  // back towards the centre
    const render::Camera cam =
        render::Camera::from_body(k, eye, render::orientation_from_ypr(yaw, 0.f, 0.f), {});
    char name[32];
    std::snprintf(name, sizeof name, "view_%03d.png", i);
    render::write_png(r->render(cam), (fs::path(a.out) / name).string());
    bar.step(name);
  }
  bar.finish();
  std::printf("wrote %d views to %s (radius %.1f m around %.1f, %.1f, %.1f)\n", a.orbit,
              a.out.c_str(), radius, centre.x(), centre.y(), centre.z());
}

struct MapArgs {
  std::string target;
  std::string out;
  float resolution = 0.05f;
  float cut = std::numeric_limits<float>::quiet_NaN();
  bool no_occupancy = false;
};

void run_map(const MapArgs& a) {
  if (!(a.resolution >= 0.005f && a.resolution <= 10.f)) {
    throw core::InputError("--resolution", "must be 0.005..10 metres per pixel");
  }
  const std::string dir = scene::scene_dir(a.target);
  const scene::Scene s =
      scene::load_scene(dir, a.no_occupancy ? scene::kGaussians : scene::kGaussians | scene::kSdf);
  render::MapOptions o;
  o.metres_per_pixel = a.resolution;
  o.cut_height = a.cut;
  o.occupancy = !a.no_occupancy;
  const render::TopDownMap map = render::render_top_down(s, o);
  render::write_png(map.image, a.out);
  std::printf("wrote %s (%dx%d, %.3f m/px, pixel (0,0) at x %.2f y %.2f%s)\n", a.out.c_str(),
              map.image.width, map.image.height, map.metres_per_pixel, map.north_west.x(),
              map.north_west.y(), o.occupancy ? ", occupied flight band in red" : "");
}

}  // namespace

void add_render_commands(CLI::App& scene) {
  static RenderArgs ra;
  CLI::App* r = scene.add_subcommand("render", "Render a camera view (or a turntable) to PNG");
  r->add_option("scene", ra.target, "Catalogue id or scene folder")->required();
  r->add_option("--pose", ra.pose, "Body pose x,y,z,yaw[,pitch,roll]: metres, degrees");
  r->add_option("--size", ra.size, "Image size: N or WxH")->capture_default_str();
  r->add_option("--fov", ra.fov, "Horizontal field of view, degrees")->capture_default_str();
  r->add_option("--renderer", ra.renderer, "auto, cpu or gl (auto: gl on a hardware GPU)")
      ->capture_default_str();
  r->add_option("--threads", ra.threads, "CPU renderer threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  r->add_option("--orbit", ra.orbit, "Write N views from a circle around the centre")
      ->check(CLI::Range(1, 3600));
  r->add_option("--radius", ra.radius, "Orbit radius, metres (default: just outside the bounds)")
      ->check(CLI::Range(0.f, 10000.f));
  r->add_option("--out", ra.out, "PNG file (or folder with --orbit)")->required();
  r->add_option("--depth", ra.depth, "Also write the depth as a 16-bit PNG in millimetres");
  r->add_option("--seen", ra.seen,
                "Also write the view, its depth and the depth net's depth side by side (PNG)");
  r->add_option("--depth-net", ra.depth_net, "The depth net for --seen (train-depth's file)")
      ->capture_default_str();
  r->callback([] { run_render(ra); });

  static MapArgs ma;
  CLI::App* m = scene.add_subcommand("map", "Render the top-down map with the occupancy overlay");
  m->add_option("scene", ma.target, "Catalogue id or scene folder")->required();
  m->add_option("--out", ma.out, "PNG file")->required();
  m->add_option("--resolution", ma.resolution, "Metres per pixel")->capture_default_str();
  m->add_option("--cut", ma.cut,
                "Leave out Gaussians above this height (default: 0.5 m over the flight band)");
  m->add_flag("--no-occupancy", ma.no_occupancy, "Leave out the red occupied-cell overlay");
  m->callback([] { run_map(ma); });
}

}  // namespace skytopia::server::cli
