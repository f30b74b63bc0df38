#include "server/cli/benchmarks.h"

#include <filesystem>

#include "engine/core/error.h"
#include "engine/scene/catalogue.h"

namespace skytopia::server::cli {

const std::vector<std::string>& benchmark_names() {
  static const std::vector<std::string> names = {"ood", "val"};
  return names;
}

std::string benchmark_file(const std::string& name) {
  bool known = false;
  for (const std::string& n : benchmark_names()) known = known || n == name;
  if (!known) throw core::InputError("--benchmark", "'" + name + "' is not ood or val");
  const std::filesystem::path file =
      std::filesystem::path(SKYTOPIA_ASSETS_DIR) / "benchmark" / (name + ".json");
  if (!std::filesystem::is_regular_file(file))
    throw core::InputError("--benchmark", "this build has no " + file.string());
  return file.string();
}

void check_catalogue_version(const eval::EpisodeSet& set, const std::string& file) {
  if (!set.catalogue_version || *set.catalogue_version == scene::kCatalogueVersion) return;
  throw core::InputError(file, "sampled on scene catalogue version " +
                                   std::to_string(*set.catalogue_version) +
                                   ", but this build's scenes are version " +
                                   std::to_string(scene::kCatalogueVersion) +
                                   ": sample the episodes again, or use a build of that version");
}

}  // namespace skytopia::server::cli
