// What a Skytopia policy is and how it trains: one JSON file (policy/configs/NAME.json).
//
//   policy::Config c = policy::read_config("policy/configs/skytopia.json");
//   c.model.image_size;                 // the backbone's input, resized from the 256² render
//   c.train.lambda_inv = 0;             // an ablation is only a switch
//   std::string text = policy::config_json(c).dump(2);   // stored in every checkpoint
//
// Every key is optional: a missing one keeps the default below, which is the bundled model's. An
// unknown key, a wrong type or a value out of range is a core::InputError naming the file and key,
// so a typo never trains the wrong model silently.
#pragma once

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skytopia::policy {

/// How the action head turns z^c into a chunk.
enum class HeadKind { kFlow, kRegression };

struct ModelConfig {
  // Backbone B_θ: a transformer over view tokens, the state token and two groups of queries.
  int image_size = 64;  ///< backbone input, px (resized from the render)
  int patch = 8;        ///< px per view token side: (image_size / patch)² tokens per view
  int width = 128;      ///< token width of the backbone and of the heads' inputs
  int layers = 4;       ///< backbone transformer blocks
  int heads = 4;        ///< attention heads in every transformer
  int queries_per_transition = 8;  ///< z^p_k
  int control_queries = 32;        ///< z^c
  bool pooled_goal = false;        ///< w/ PG: the goal view as one mean-pooled token
  /// Not in the paper: the goal view's tokens patchify it stacked on the current view (6
  /// channels, their own patch embedding), so each goal token sees both views at its place.
  bool stacked_goal = false;
  /// Whether the state token carries the body velocities and the attitude (state dims 0-5 and
  /// 9-12) or only the goal vector. Velocity and tilt echo the last command, so a cloned policy
  /// that sees them learns to repeat it and never starts a turn on its own (the copycat problem);
  /// off by default, which is the bundled model's setting.
  bool proprioception = false;
  /// Only the motion: the planar body velocity and the yaw rate (state dims 0, 1 and 5) in the
  /// state token, dropped per training example with probability train.motion_dropout so that the
  /// policy can tell its speed without copying it (ChauffeurNet's dropout). Outside point mode the
  /// state token is otherwise constant.
  bool motion_state = false;
  /// Whether the action head's condition carries the goal vector and the mode flags beside s_t
  /// (true: this implementation's first models) or only s_t, as the paper's
  /// v_ω(· | z^c, s_t) (false). With it, the head can steer to the goal straight from the state
  /// and never read z^c, so nothing asks the backbone to fuse the goal with what it sees.
  bool head_goal = true;
  /// The chunk is the expert's commands minus the goal follower's command at s_t
  /// (eval::goal_follower_command), which deployment adds back: zero wherever flying at the
  /// goal (or straight ahead, without a point goal) is right, so that only the view explains it.
  bool residual = false;
  /// The view's tokens from log2(patch) 3×3 stride-2 convolutions (GELU between, channels
  /// doubling up to width) in place of one linear P×P patch embedding: early convolutions give a
  /// transformer the local image statistics (edges, texture gradients) that depth is read from
  /// (Xiao et al. 2021). patch must be a power of two.
  bool conv_stem = false;

  // Frozen video encoder f_φ: tubelet-2 patches of an 8-frame clip, a small transformer.
  int encoder_patch = 8;    ///< px per latent token side
  int encoder_width = 128;  ///< latent width d_h
  int encoder_layers = 2;

  // Forward head P_ψ and inverse head Q_ξ.
  int forward_layers = 2;
  int inverse_hidden = 256;

  // Action head v_ω: a DiT over the chunk's N tokens, cross-attending to z^c.
  HeadKind head = HeadKind::kFlow;
  int head_width = 128;
  int head_layers = 4;
  int flow_steps = 4;  ///< Euler steps at inference

  // Fixed by the paper's temporal alignment (Appendix, Fig. "Temporal alignment").
  static constexpr int kChunk = 7;                        ///< N commands per query
  static constexpr int kActionDims = 3;                   ///< d_a: vx, vy, yaw rate (body frame)
  static constexpr int kStateDims = 13;                   ///< d_s
  static constexpr int kClipFrames = 8;                   ///< frames per f_φ clip
  static constexpr int kTubelet = 2;                      ///< frames per latent state
  static constexpr int kStates = kClipFrames / kTubelet;  ///< h_0..h_3
  static constexpr int kTransitions = kStates - 1;        ///< K = 3

  int view_tokens() const { return (image_size / patch) * (image_size / patch); }
  /// With conv_stem: the channels into and out of each convolution, 3 first and width last.
  std::vector<int> stem_channels() const {
    std::vector<int> c = {3};
    int layers = 0;
    while ((2 << layers) <= patch) ++layers;
    for (int k = layers - 1; k >= 0; --k) c.push_back(std::max(16, width >> k));
    return c;
  }
  int latent_tokens() const { return (image_size / encoder_patch) * (image_size / encoder_patch); }
};

/// The paper's symbols for the fixed sizes, as the sources write them: N commands per chunk,
/// d_a, d_s, K transitions, and the frames of a clip.
inline constexpr int kN = ModelConfig::kChunk;
inline constexpr int kA = ModelConfig::kActionDims;
inline constexpr int kS = ModelConfig::kStateDims;
inline constexpr int kK = ModelConfig::kTransitions;
inline constexpr int kClip = ModelConfig::kClipFrames;

struct TrainConfig {
  int steps = 2000;
  int batch = 32;
  int warmup = 300;
  double lr_backbone = 3e-4;  ///< B_θ and the query embeddings
  double lr_action = 3e-4;    ///< v_ω
  double lr_dynamics = 3e-4;  ///< P_ψ and Q_ξ
  double lr_min = 1e-6;       ///< the cosine schedule's floor
  double weight_decay = 1e-8;
  double clip = 1.0;        ///< gradient norm
  double lambda_fwd = 0.1;  ///< 0 drops P_ψ's loss (an ablation)
  double lambda_inv = 0.1;  ///< 0 drops Q_ξ's loss (an ablation)
  /// The goal-pose head G_χ's weight: not in the paper, so 0 (off) unless a config sets it.
  double lambda_goal = 0;
  /// The depth head D_δ's weight (not in the paper, 0 = off): it predicts the view's expected depth
  /// from the backbone's view tokens, the classic way to make a navigation network attend to
  /// geometry (Mirowski et al. 2017); training only, deployment drops it.
  double lambda_depth = 0;
  double state_dropout = 0.3;  ///< probability that h_k is zeroed before Q_ξ
  int noise_samples = 8;       ///< flow-matching samples per example
  double beta_alpha = 1.5, beta_beta = 1.0, tau_scale = 0.999;  ///< τ = s·(1 − u), u ~ Beta
  double jitter = 0.3;  ///< photometric jitter strength on both views
  /// Augmentations that keep geometry, per example on both views: evaluation's additive noise and
  /// motion blur (eval::Perturber, its blur scaled to the image size), with these probabilities.
  double augment_noise = 0, augment_blur = 0;
  /// P(m^p, m^g) for (0,0), (1,0), (0,1), (1,1).
  std::array<double, 4> goal_modes = {0.2, 0.3, 0.4, 0.1};
  /// Where image-goal views come from: "subgoal", the level view at the reference-path subgoal
  /// that evaluation shows at the step (collection renders them); or "ahead", the paper's
  /// recorded frame Δ ~ U[goal_ahead_min_s, goal_ahead_max_s] ahead on the flight.
  std::string goal_views = "subgoal";
  /// What the chunk imitates: "expert", the recorded A* expert's commands; or "reactive", what the
  /// reactive depth agent commands at each recorded step from its stored depth plane
  /// (policy/reactive_labels.h): a function of the view and the goal, which the expert's are not.
  /// With goal_vectors "subgoal" the reactive agent steers toward the subgoal vector.
  std::string labels = "expert";
  /// What the state's goal vector points at: "goal", the episode's goal; or "subgoal", the point
  /// `subgoal_distance` m further along the flown path, stretched to the path still to fly
  /// (policy/subgoal_vectors.h), as a guided pilot is given it (policy/guided_agent.h).
  std::string goal_vectors = "goal";
  double subgoal_distance = 1.5;
  double goal_ahead_min_s = 0.5, goal_ahead_max_s = 4.0;  ///< Δ of "ahead" goal views
  double motion_dropout = 0.5;  ///< P(the motion dims are zeroed) when model.motion_state
  int checkpoint_every = 250;   ///< steps
  int threads = 0;              ///< torch threads; 0 = all cores
  uint64_t seed = 1;
};

/// The sizes of a baseline's own networks (policy/baselines/); Skytopia ignores them. A baseline
/// also reads ModelConfig's image_size and TrainConfig's optimisation and data fields.
struct BaselineConfig {
  int cnn_width = 16;    ///< channels of the first of a ResNet-18-style CNN's 4 stages (×2 each)
  int mlp_hidden = 256;  ///< hidden units of the fusion and regression MLPs
  // Transformer baselines (ACT):
  int width = 128;  ///< token width
  int layers = 3;   ///< blocks of each transformer (ACT: encoder, decoder and CVAE encoder)
  int heads = 4;
  int latent = 32;               ///< ACT's CVAE latent z
  double kl_weight = 10;         ///< ACT's β on the KL term
  int ensemble_stride = 1;       ///< ACT queries every this many commands (1: every step, as ACT)
  double ensemble_decay = 0.01;  ///< ACT's m: weight exp(−m·i) for the i-th oldest prediction
  // Context and goal distance (NoMaD, ViNT):
  int context = 0;  ///< past views each example carries, kChunk steps (one query) apart
  double distance_weight = 0.1;  ///< weight of the temporal-distance loss (seconds to the goal)
  int diffusion_steps = 10;      ///< NoMaD's DDPM steps, in training and at inference
  int unet_width = 32;  ///< channels of NoMaD's 1-D U-Net's first level (×2 at the second)
  // Waypoints (ViNT):
  int waypoints = 5;  ///< future positions predicted, waypoint_spacing_s apart
  double waypoint_spacing_s = 0.2;
  // World models (NWM, NavMorph); their latent has `width` features:
  int plan_chunks = 4;      ///< NWM's planning horizon, in chunks of 7 commands
  int cem_population = 64;  ///< NWM's CEM candidates per iteration
  int cem_elites = 8;
  int cem_iterations = 3;
  int memory_slots = 16;         ///< NavMorph's key–value bank
  int memory_top_k = 4;          ///< slots each read attends to
  double memory_rate = 0.1;      ///< EMA rate of a memory write
  double state_kl_weight = 0.1;  ///< NavMorph's weight on KL(posterior ‖ prior)
  /// NavMorph, in training: the probability that an example's chunks flown between its views are
  /// zeroed (past-motion dropout, as ChauffeurNet's), so the model cannot just repeat them.
  double history_dropout = 0;
};

/// Which network a config trains: "skytopia" (and its ablations) or a baseline's name.
inline constexpr const char* kMethods[] = {"skytopia", "bc",  "act",     "nomad",
                                           "vint",     "nwm", "navmorph"};

struct Config {
  std::string name = "skytopia";
  std::string description;
  std::string method = "skytopia";  ///< one of kMethods
  ModelConfig model;
  BaselineConfig baseline;
  TrainConfig train;
};

/// Parses and checks a config; `source` names it in errors.
Config parse_config(const nlohmann::json& j, const std::string& source);
/// Reads a config file.
Config read_config(const std::string& path);
/// Every field, so a checkpoint records exactly what was trained.
nlohmann::json config_json(const Config& c);

}  // namespace skytopia::policy
