// `skytopia train`: the Skytopia policy or an ablation on collected demonstrations
// (policy/trainer.h).
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server {

void add_train_command(CLI::App& app);

}  // namespace skytopia::server
