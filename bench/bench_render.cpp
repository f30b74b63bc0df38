// Renderer figures, all from one run: frames per second of the CPU tile rasterizer at 1 and 2
// threads, of the GL backend, and of the naive baseline (depth-sorted instanced quads through
// OpenGL, as browser splat viewers draw them), for one generated scene of each family, at 256×256
// and 640×480. Every renderer flies the same camera path: a full turn of yaw at the scene's centre.
// The CPU rows come first, measured before any GL context is made.
//
//   cmake --workflow --preset release && build/bench/bench_render
//   build/bench/bench_render --scenes urban-01 --gaussians 1000000 --sizes 256,1920x1080 --only gl
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench/naive_splat_gl.h"
#include "engine/core/error.h"
#include "engine/render/gl_renderer.h"
#include "engine/render/tile_rasterizer.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/procedural/procedural.h"

namespace {

using namespace skytopia;

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

std::pair<int, int> parse_size(const std::string& s) {
  const size_t x = s.find('x');
  if (x == std::string::npos) return {std::stoi(s), std::stoi(s)};
  return {std::stoi(s.substr(0, x)), std::stoi(s.substr(x + 1))};
}

std::vector<render::Camera> camera_path(const render::Intrinsics& k, const Eigen::Vector3f& eye,
                                        int frames) {
  std::vector<render::Camera> path;
  for (int i = 0; i < frames; ++i) {
    const float yaw = 2.f * static_cast<float>(M_PI) * static_cast<float>(i) / frames;
    path.push_back(
        render::Camera::from_body(k, eye, render::orientation_from_ypr(yaw, 0.05f, 0.f), {}));
  }
  return path;
}

// Frames per second over the path, after two warm-up frames.
template <typename Draw>
double fps(const std::vector<render::Camera>& path, Draw&& draw) {
  draw(path[0]);
  draw(path[1 % path.size()]);
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& cam : path) draw(cam);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(path.size()) / s;
}

void row(const std::string& scene, size_t gaussians, int w, int h, const std::string& who,
         double f) {
  std::printf("%-14s %9zu  %4dx%-4d  %-22s %9.1f fps %9.2f ms\n", scene.c_str(), gaussians, w, h,
              who.c_str(), f, 1000.0 / f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Renderer frame rates: cpu at 1 and 2 threads, gl, and the naive GL baseline");
  std::string scenes = "indoor-01,urban-01,vegetation-01";
  std::string sizes = "256,640x480";
  std::string only = "cpu,gl,naive";
  int frames = 36;
  size_t gaussians = 0;
  app.add_option("--scenes", scenes, "Catalogue scenes, comma separated")->capture_default_str();
  app.add_option("--sizes", sizes, "Image sizes, N or WxH, comma separated")->capture_default_str();
  app.add_option("--only", only, "Renderers to time: cpu, gl, naive")->capture_default_str();
  app.add_option("--frames", frames, "Frames per measurement")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  app.add_option("--gaussians", gaussians,
                 "Resample each scene with this many Gaussians (0: its own count)");
  CLI11_PARSE(app, argc, argv);
  const std::vector<std::string> who = split(only);
  auto wants = [&](const std::string& w) {
    return std::find(who.begin(), who.end(), w) != who.end();
  };

  // Every scene is sampled once; the CPU renderers are timed first, for all scenes and sizes,
  // before any GL context exists, because Mesa's llvmpipe threads share the two cores.
  struct Scene {
    std::string id;
    scene::GaussianCloud cloud;
    Eigen::Vector3f eye;
  };
  std::vector<Scene> list;
  for (const std::string& id : split(scenes)) {
    const scene::CatalogueEntry* e = scene::find_scene(id);
    if (!e) {
      std::fprintf(stderr, "%s: not a catalogue scene\n", id.c_str());
      return 2;
    }
    scene::procedural::ScenePlan plan = scene::procedural::plan_scene(e->family, e->seed);
    if (gaussians > 0) plan.gaussian_count = gaussians;
    Scene sc{id, scene::procedural::sample_gaussians(plan), plan.bounds.center()};
    sc.eye.z() = 0.5f * (plan.flight_z_min + plan.flight_z_max);
    list.push_back(std::move(sc));
  }
  auto path_for = [&](const Scene& sc, int w, int h) {
    return camera_path(render::Intrinsics::from_fov(render::kDefaultFovDeg, w, h), sc.eye, frames);
  };

  std::printf("%-14s %9s  %-9s  %-22s %13s %12s\n", "scene", "gaussians", "size", "renderer",
              "rate", "time");
  std::map<std::pair<std::string, std::string>, double> cpu2_fps;  // (scene, size) -> fps
  if (wants("cpu")) {
    for (const Scene& sc : list) {
      render::TileRasterizer cpu1(1), cpu2(2);
      cpu1.set_cloud(sc.cloud);
      cpu2.set_cloud(sc.cloud);
      for (const std::string& size : split(sizes)) {
        const auto [w, h] = parse_size(size);
        const std::vector<render::Camera> path = path_for(sc, w, h);
        row(sc.id, sc.cloud.size(), w, h, "cpu, 1 thread",
            fps(path, [&](const auto& c) { cpu1.render(c); }));
        const double f = fps(path, [&](const auto& c) { cpu2.render(c); });
        row(sc.id, sc.cloud.size(), w, h, "cpu, 2 threads", f);
        cpu2_fps[{sc.id, size}] = f;
      }
    }
  }
  if (!wants("gl") && !wants("naive")) return 0;

  std::unique_ptr<render::GlRenderer> gl;
  try {
    gl = std::make_unique<render::GlRenderer>();
  } catch (const core::InputError& e) {
    std::printf("no GL: %s\n", e.what());
    return 0;
  }
  const std::string& vendor_renderer = gl->context().gl_renderer();
  const std::string gl_name = "gl (" + vendor_renderer.substr(0, vendor_renderer.find(' ')) + ")";
  for (const Scene& sc : list) {
    if (wants("gl")) gl->set_cloud(sc.cloud);
    std::unique_ptr<bench::NaiveSplatGl> naive;
    if (wants("naive")) naive = std::make_unique<bench::NaiveSplatGl>(sc.cloud);
    for (const std::string& size : split(sizes)) {
      const auto [w, h] = parse_size(size);
      const std::vector<render::Camera> path = path_for(sc, w, h);
      if (wants("gl")) {
        row(sc.id, sc.cloud.size(), w, h, gl_name,
            fps(path, [&](const auto& c) { gl->render(c); }));
      }
      if (!naive) continue;
      const double naive_fps = fps(path, [&](const auto& c) { naive->render(c); });
      row(sc.id, sc.cloud.size(), w, h, "naive GL quads", naive_fps);
      const auto cpu = cpu2_fps.find({sc.id, size});
      if (cpu != cpu2_fps.end()) {
        std::printf("%-14s %9s  %4dx%-4d  cpu (2 threads) / naive = %.1fx\n", sc.id.c_str(), "", w,
                    h, cpu->second / naive_fps);
      }
    }
  }
  return 0;
}
