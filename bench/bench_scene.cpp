// Scene platform figures: SDF build time at 10 cm (a generated vegetation scene, and two meshes of
// about 500k triangles) and generation time per scene of each family. Run a release build:
//   cmake --workflow --preset release && build/bench/bench_scene
#include <benchmark/benchmark.h>

#include "engine/core/rng.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/procedural/procedural.h"
#include "engine/scene/scene_generator.h"
#include "engine/scene/sdf_builder.h"

namespace {

using namespace skytopia;

const scene::CatalogueEntry& first_of(scene::Family family) {
  for (const auto& e : scene::catalogue())
    if (e.family == family) return e;
  std::abort();
}

// A single-sided 30 x 30 m ground of n x n quads, gently rolling.
scene::CollisionMesh bumpy_ground(int n) {
  scene::CollisionMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = 30.f * i / n - 15.f, y = 30.f * j / n - 15.f;
      m.vertices.emplace_back(x, y, 0.2f * std::sin(0.7f * x) * std::cos(0.5f * y));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<uint32_t>(i + (n + 1) * j), b = a + 1, c = a + (n + 1), d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  return m;
}

// Two 30 x 30 m meshes of about 500'000 triangles each.
// Reconstruction-like: what a 500k-triangle capture mesh looks like, small triangles on a surface
// of about 1'700 m^2 -- a bumpy ground of 249'218 triangles and 125 lumpy rocks and shrubs of 2'000
// triangles each.
scene::CollisionMesh mesh_reconstruction(scene::Aabb* region) {
  scene::CollisionMesh m = bumpy_ground(353);
  core::Rng rng(500);
  const int slices = 40, rings = 26;  // 2 * slices * (rings - 1) = 2000 triangles
  for (int o = 0; o < 125; ++o) {
    const Eigen::Vector3f c(rng.uniform(-14.f, 14.f), rng.uniform(-14.f, 14.f),
                            rng.uniform(0.f, 2.f));
    const float r = rng.uniform(0.3f, 1.2f);
    const auto base = static_cast<uint32_t>(m.vertices.size());
    for (int k = 0; k < rings; ++k)
      for (int s = 0; s < slices; ++s) {
        const float th = 3.14159265f * k / (rings - 1), ph = 6.2831853f * s / slices;
        const float rr = r * (1.f + 0.15f * std::sin(3.f * ph + o) * std::sin(2.f * th));
        m.vertices.push_back(c + rr * Eigen::Vector3f(std::sin(th) * std::cos(ph),
                                                      std::sin(th) * std::sin(ph), std::cos(th)));
      }
    for (int k = 0; k + 1 < rings; ++k)
      for (int s = 0; s < slices; ++s) {
        const auto a = base + static_cast<uint32_t>(k * slices + s);
        const auto b = base + static_cast<uint32_t>(k * slices + (s + 1) % slices);
        const auto d = a + slices, e = b + slices;
        m.triangles.push_back({a, d, e});
        m.triangles.push_back({a, e, b});
      }
  }
  *region = {{-15.f, -15.f, -0.5f}, {15.f, 15.f, 5.f}};
  return m;
}

// Surface-heavy: 125'000 ground triangles and 31'250 scattered closed boxes (12 triangles each, up
// to 0.6 x 0.6 x 1.2 m) -- about 34'000 m^2 of surface, 20x the reconstruction-like mesh.
scene::CollisionMesh mesh_boxes(scene::Aabb* region) {
  scene::CollisionMesh m = bumpy_ground(250);
  core::Rng rng(500);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int b = 0; b < 31'250; ++b) {
    const Eigen::Vector3f c(rng.uniform(-14.f, 14.f), rng.uniform(-14.f, 14.f),
                            rng.uniform(0.f, 4.f));
    const Eigen::Vector3f h(rng.uniform(0.03f, 0.3f), rng.uniform(0.03f, 0.3f),
                            rng.uniform(0.03f, 0.6f));
    const auto base = static_cast<uint32_t>(m.vertices.size());
    for (int k = 0; k < 8; ++k)
      m.vertices.push_back(c + Eigen::Vector3f((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(),
                                               (k & 4) ? h.z() : -h.z()));
    for (const auto& q : quads) {
      m.triangles.push_back({base + q[0], base + q[1], base + q[2]});
      m.triangles.push_back({base + q[0], base + q[2], base + q[3]});
    }
  }
  *region = {{-15.f, -15.f, -0.5f}, {15.f, 15.f, 5.f}};
  return m;
}

void sdf_bench(benchmark::State& state, scene::CollisionMesh (*make)(scene::Aabb*)) {
  scene::Aabb region;
  const scene::CollisionMesh mesh = make(&region);
  scene::SdfOptions o;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(scene::sdf_from_mesh(mesh, region, o));
  state.counters["triangles"] = static_cast<double>(mesh.triangle_count());
  state.counters["surface_m2"] = mesh.area();
}
void BM_SdfMesh500k(benchmark::State& state) { sdf_bench(state, mesh_reconstruction); }
void BM_SdfMesh500kBoxes(benchmark::State& state) { sdf_bench(state, mesh_boxes); }
BENCHMARK(BM_SdfMesh500k)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_SdfMesh500kBoxes)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_SdfVegetationScene(benchmark::State& state) {
  const auto& e = first_of(scene::Family::kVegetation);
  const auto plan = scene::procedural::plan_scene(e.family, e.seed);
  for (auto _ : state) benchmark::DoNotOptimize(scene::sdf_from_mesh(plan.mesh, plan.bounds));
  state.counters["triangles"] = static_cast<double>(plan.mesh.triangle_count());
  state.SetLabel(e.id);
}
BENCHMARK(BM_SdfVegetationScene)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_PlanScene(benchmark::State& state) {
  const auto& e = first_of(static_cast<scene::Family>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(scene::procedural::plan_scene(e.family, e.seed));
  state.SetLabel(e.id);
}
BENCHMARK(BM_PlanScene)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The whole of `skytopia scene generate ID` but the disk writes: plan, Gaussians, SDF.
void BM_GenerateScene(benchmark::State& state) {
  const auto& e = first_of(static_cast<scene::Family>(state.range(0)));
  size_t gaussians = 0;
  for (auto _ : state) gaussians = scene::generate_scene(e).gaussians.size();
  state.counters["gaussians"] = static_cast<double>(gaussians);
  state.SetLabel(e.id);
}
BENCHMARK(BM_GenerateScene)->DenseRange(0, 2)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
