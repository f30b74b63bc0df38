// The paper's metrics (Appendix, "Evaluation protocol"), as pure functions of episode outcomes.
//
//   eval::EpisodeOutcome o = ...;                       // one per episode
//   eval::Summary s = eval::summarize(outcomes);        // NE, OS, SR, SPL, CR, OB, TTS
//
// NE is the terminal distance to the goal (m). SR, OS, CR and OB are percentages of episodes:
// success (stopped within 0.5 m without collision), oracle success (closest approach within 1.0 m),
// collision and out of bounds. SPL = (1/M) Σ I_i ℓ_i / max(d_i, ℓ_i) with ℓ_i the planner's path
// length and d_i the executed one. TTS is the mean number of control steps over successful episodes
// (NaN when there are none).
#pragma once

#include <Eigen/Core>
#include <span>
#include <string_view>
#include <vector>

namespace skytopia::eval {

inline constexpr float kSuccessDistance = 0.5f;  ///< ε_s, m
inline constexpr float kSuccessSpeed = 0.2f;     ///< "stops": speed below this, m/s
inline constexpr float kOracleDistance = 1.0f;   ///< ε_o, m
inline constexpr int kMaxSteps = 3000;           ///< timeout, control steps

enum class Termination { kSuccess, kCollision, kOutOfBounds, kTimeout, kStopped };

/// "success", "collision", "out_of_bounds", "timeout" or "stopped" (by the operator).
std::string_view termination_name(Termination t);

/// What the metrics need from one episode.
struct EpisodeOutcome {
  Termination termination = Termination::kTimeout;
  int steps = 0;               ///< control steps flown
  float final_distance = 0.f;  ///< NE term, m
  float min_distance = 0.f;    ///< closest approach to the goal, m
  float path_length = 0.f;     ///< d_i, m
  float geodesic = 0.f;        ///< ℓ_i, m
};

/// Length of a polyline, m.
float path_length(std::span<const Eigen::Vector3f> points);
/// Closest distance from `goal` to any vertex of the trajectory.
float min_distance(std::span<const Eigen::Vector3f> trajectory, const Eigen::Vector3f& goal);
/// One episode's SPL term: ℓ / max(d, ℓ) on success, 0 otherwise.
float spl_term(const EpisodeOutcome& o);
inline bool oracle_success(const EpisodeOutcome& o) { return o.min_distance <= kOracleDistance; }
/// Whether the episode ended in a contact: a collision or leaving the bounds.
inline bool contact(const EpisodeOutcome& o) {
  return o.termination == Termination::kCollision || o.termination == Termination::kOutOfBounds;
}
/// Seconds flown to the first contact; NaN for an episode without one.
double time_to_contact(const EpisodeOutcome& o);

struct Summary {
  int episodes = 0;
  double ne = 0, os = 0, sr = 0, spl = 0, cr = 0, ob = 0;  ///< os, sr, cr, ob in percent
  double tts = 0;                                          ///< NaN without successes
  /// What makes goal-free flight measurable: metres flown before the first contact (the whole
  /// flight when there is none), and seconds to the first contact over the episodes that had one
  /// (NaN when none had).
  double dfc = 0, ttc = 0;
};

Summary summarize(std::span<const EpisodeOutcome> outcomes);

/// Mean and standard deviation (population, over seeds) of each metric; NaN entries (TTS of a seed
/// without successes) are left out of TTS's mean and std.
struct SummaryStats {
  Summary mean;
  Summary std;
  int seeds = 0;
};
SummaryStats mean_and_std(std::span<const Summary> per_seed);

}  // namespace skytopia::eval
