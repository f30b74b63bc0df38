// The verbs of the `skytopia` binary, one <verb>_command.cpp each, all registered by main.cpp in
// this order (the order of --help). Each parses its flags, calls the libraries and prints.
//
//   CLI::App app{"skytopia"};
//   cli::add_scene_command(app);     // skytopia scene list|generate|info|import|render|map
//   ...
//   app.parse(argc, argv);
#pragma once

namespace CLI {
class App;
}

namespace skytopia::server::cli {

/// `scene list|generate|info|import` (scene_command.cpp), `scene render|map` (scene_render.cpp).
void add_scene_command(CLI::App& app);
/// `episodes sample|info`: episode files of start-goal pairs.
void add_episodes_command(CLI::App& app);
/// `eval` and `eval merge`: closed-loop evaluation with the paper's protocol, and its tables.
void add_eval_command(CLI::App& app);
/// `collect`: training flights on train scenes (the expert with DART noise, or a DAgger round of a
/// learner, always labelled by the expert), in the shards of engine/eval/demonstrations.h.
void add_collect_command(CLI::App& app);
/// `serve`: the ground station on HTTP and WebSocket.
void add_serve_command(CLI::App& app);
/// `export`: a recorded episode or comparison as MCAP, for Foxglove and Lichtblick
/// (server/mcap/episode_mcap.h).
void add_export_command(CLI::App& app);
/// `train`: the Skytopia policy, an ablation or a baseline on demonstrations (policy/trainer.h).
void add_train_command(CLI::App& app);
/// `pretrain-encoder`: f_phi on demonstration video (policy/encoder_pretraining.h).
void add_pretrain_encoder_command(CLI::App& app);
/// `train-depth`: the monocular depth network that reactive-mono flies by
/// (policy/depth_training.h).
void add_train_depth_command(CLI::App& app);
/// `bench policy`: what the deployed policy costs against the full training model.
void add_bench_command(CLI::App& app);
/// `probe`: the shortcut, displacement, depth and goal-input probes (policy/probes.h).
void add_probe_command(CLI::App& app);
/// `sim-node`: the simulator as a DDS vehicle (server/dds/sim_node.h).
void add_sim_node_command(CLI::App& app);
/// `worker`: evaluation jobs from the DDS domain (server/agents/eval_workers.h).
void add_worker_command(CLI::App& app);

}  // namespace skytopia::server::cli
