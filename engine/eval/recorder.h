// One flight recorded for training: what `skytopia collect` does for each episode. The expert
// labels every state the drone visits; what flies is the expert's command plus DART noise
// (Laskey et al. 2017), or, in a DAgger round (Ross et al. 2011), chunk by chunk the learner's
// with probability 1 − β.
//
//   eval::RecordOptions o;
//   o.image_size = 64;  o.dart_sigma = 0.3f;  o.hold_steps = 75;
//   eval::Flight f = eval::record_flight(scene, renderer.get(), episode, expert, nullptr, o);
//   writer.write_flight(f);
//
// Each step's view is rendered with the evaluation camera and area-averaged to image_size as a
// deployed policy shrinks it, and every subgoal's level view is rendered as EpisodeRunner shows it
// in image-goal mode and shrunk the same way, so training sees what a policy is shown. A flight
// that collides is kept up to the contact; one that arrives flies on `hold_steps` more steps with
// the expert holding position, so policies see how to stop. Each view's expected depth is stored
// beside it, shrunk the same way, as an auxiliary training target.
#pragma once

#include <string>

#include "engine/eval/agent.h"
#include "engine/eval/demonstrations.h"
#include "engine/eval/episode_runner.h"

namespace skytopia::eval {

struct RecordOptions {
  RunnerOptions runner;    ///< camera, vehicle and limits; render_every and hold_steps are set here
  int image_size = 64;     ///< S of the stored views
  float dart_sigma = 0.f;  ///< std of the noise on vx, vy (m/s) and the yaw rate (rad/s)
  float noise_time_s = 0.5f;  ///< correlation time of that noise (Ornstein–Uhlenbeck)
  int hold_steps = 0;         ///< steps flown on after arrival
  float beta = 1.f;           ///< with a learner: P(the expert flies the next chunk)
  GoalMode learner_mode = GoalMode::kPoint;  ///< what the learner is shown of the goal
  std::string learner_name;                  ///< stored with the flight
  int round = 0;                             ///< stored with the flight, and in its key
  int index = 0;                             ///< the episode's index within its scene
  uint64_t seed = 0;                         ///< the noise and the β draws
};

/// `expert` must label any state (nav::ExpertAgent with a grid replans); `learner` may be null.
/// `renderer` holds the scene's cloud.
Flight record_flight(const scene::Scene& scene, render::Renderer& renderer, const Episode& episode,
                     Agent& expert, Agent* learner, const RecordOptions& options);

}  // namespace skytopia::eval
