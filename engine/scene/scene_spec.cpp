#include "engine/scene/scene_spec.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::scene {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

std::string format_scene_spec(const SceneSpec& s) {
  const Eigen::Quaternionf& q = s.transform.rotation;
  json j = {
      {"format", "skytopia-scene"},
      {"version", SceneSpec::kVersion},
      {"id", s.id},
      {"family", s.family},
      {"seed", s.seed},
      {"split", s.split},
      {"source", s.source},
      {"bounds", {{"min", vec(s.bounds.min)}, {"max", vec(s.bounds.max)}}},
      {"flight_altitude", {{"min", s.flight_z_min}, {"max", s.flight_z_max}}},
      {"navigable_area_m2", s.navigable_area_m2},
      {"transform",
       {{"rotation_wxyz", json::array({q.w(), q.x(), q.y(), q.z()})},
        {"translation", vec(s.transform.translation)},
        {"scale", s.transform.scale}}},
      {"gaussians",
       {{"file", "gaussians.ply"}, {"count", s.gaussian_count}, {"sh_degree", s.sh_degree}}},
      {"collision",
       {{"file", s.triangle_count ? "collision.ply" : ""}, {"triangles", s.triangle_count}}},
      {"sdf", {{"file", "sdf.bin"}, {"source", s.sdf_source}, {"voxel", s.sdf_voxel}}},
  };
  if (s.catalogue_version > 0) j["catalogue_version"] = s.catalogue_version;
  return j.dump(2) + "\n";
}

SceneSpec parse_scene_spec(const std::string& text, const std::string& source) {
  const json j = core::parse_json(text, source);
  if (!j.is_object()) throw core::InputError(source, "scene.json must hold an object");
  const core::JsonReader r(j, source);
  if (r.str("format") != "skytopia-scene")
    throw core::InputError(source, "'format' is not skytopia-scene");
  if (r.count("version") > SceneSpec::kVersion)
    throw core::InputError(source, "version " + std::to_string(r.count("version")) +
                                       " is newer than this build understands (" +
                                       std::to_string(SceneSpec::kVersion) + ")");
  SceneSpec s;
  s.id = r.str("id");
  s.family = r.str("family");
  s.seed = r.count("seed");
  s.split = r.str("split");
  s.source = r.str("source");
  if (r.has("catalogue_version"))
    s.catalogue_version = static_cast<int>(r.count("catalogue_version"));
  s.bounds = {r.vec3("bounds.min"), r.vec3("bounds.max")};
  if (s.bounds.is_empty()) throw core::InputError(source, "'bounds' min exceeds max");
  s.flight_z_min = static_cast<float>(r.num("flight_altitude.min"));
  s.flight_z_max = static_cast<float>(r.num("flight_altitude.max"));
  if (s.flight_z_min > s.flight_z_max)
    throw core::InputError(source, "'flight_altitude' min exceeds max");
  s.navigable_area_m2 = r.num("navigable_area_m2");
  const Eigen::Vector4f q = r.vecn<4>("transform.rotation_wxyz");
  if (!(q.norm() > 0.f))
    throw core::InputError(source, "'transform.rotation_wxyz' is a zero quaternion");
  s.transform.rotation = Eigen::Quaternionf(q[0], q[1], q[2], q[3]).normalized();
  s.transform.translation = r.vec3("transform.translation");
  s.transform.scale = static_cast<float>(r.num("transform.scale"));
  if (!(s.transform.scale > 0.f))
    throw core::InputError(source, "'transform.scale' must be positive");
  s.gaussian_count = r.count("gaussians.count");
  s.sh_degree = static_cast<int>(r.count("gaussians.sh_degree"));
  if (s.sh_degree > 3) throw core::InputError(source, "'gaussians.sh_degree' must be 0..3");
  s.triangle_count = r.count("collision.triangles");
  s.sdf_source = r.str("sdf.source");
  if (s.sdf_source != "mesh" && s.sdf_source != "gaussians")
    throw core::InputError(source, "'sdf.source' must be mesh or gaussians");
  s.sdf_voxel = static_cast<float>(r.num("sdf.voxel"));
  if (!(s.sdf_voxel > 0.f)) throw core::InputError(source, "'sdf.voxel' must be positive");
  return s;
}

SceneSpec read_scene_spec(const std::string& path) {
  return parse_scene_spec(core::read_text_file(path), path);
}

void write_scene_spec(const SceneSpec& spec, const std::string& path) {
  core::write_text_atomic(path, format_scene_spec(spec));
}

}  // namespace skytopia::scene
