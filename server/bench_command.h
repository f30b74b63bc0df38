// `skytopia bench policy`: what the deployed policy costs against the full training model.
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

void add_bench_command(CLI::App& app);

}  // namespace skytopia::server
