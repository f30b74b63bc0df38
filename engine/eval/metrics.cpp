#include "engine/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/physics/quadrotor.h"

namespace skytopia::eval {

std::string_view termination_name(Termination t) {
  switch (t) {
    case Termination::kSuccess:
      return "success";
    case Termination::kCollision:
      return "collision";
    case Termination::kOutOfBounds:
      return "out_of_bounds";
    case Termination::kTimeout:
      return "timeout";
    case Termination::kStopped:
      return "stopped";
  }
  return "timeout";
}

float path_length(std::span<const Eigen::Vector3f> points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return static_cast<float>(length);
}

float min_distance(std::span<const Eigen::Vector3f> trajectory, const Eigen::Vector3f& goal) {
  float best = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& p : trajectory) best = std::min(best, (p - goal).norm());
  return best;
}

float spl_term(const EpisodeOutcome& o) {
  if (o.termination != Termination::kSuccess) return 0.f;
  return o.geodesic / std::max(o.path_length, o.geodesic);
}

double time_to_contact(const EpisodeOutcome& o) {
  return contact(o) ? o.steps * static_cast<double>(physics::kControlDt) : std::nan("");
}

Summary summarize(std::span<const EpisodeOutcome> outcomes) {
  Summary s;
  s.episodes = static_cast<int>(outcomes.size());
  if (outcomes.empty()) {
    s.ne = s.os = s.sr = s.spl = s.cr = s.ob = s.tts = s.dfc = s.ttc = std::nan("");
    return s;
  }
  double success_steps = 0.0, contact_s = 0.0;
  int successes = 0, contacts = 0;
  for (const EpisodeOutcome& o : outcomes) {
    s.ne += o.final_distance;
    s.os += oracle_success(o) ? 1 : 0;
    s.spl += spl_term(o);
    s.cr += o.termination == Termination::kCollision ? 1 : 0;
    s.ob += o.termination == Termination::kOutOfBounds ? 1 : 0;
    if (o.termination == Termination::kSuccess) {
      ++successes;
      success_steps += o.steps;
    }
    s.dfc += o.path_length;  // an episode ends at its first contact
    if (contact(o)) ++contacts, contact_s += time_to_contact(o);
  }
  const double m = static_cast<double>(outcomes.size());
  s.ne /= m;
  s.spl /= m;
  s.os *= 100.0 / m;
  s.cr *= 100.0 / m;
  s.ob *= 100.0 / m;
  s.sr = 100.0 * successes / m;
  s.tts = successes ? success_steps / successes : std::nan("");
  s.dfc /= m;
  s.ttc = contacts ? contact_s / contacts : std::nan("");
  return s;
}

namespace {

// Population mean and std of the finite values of one field, in two passes.
void stats(std::span<const Summary> in, double Summary::*field, double* mean, double* std) {
  double sum = 0.0;
  int n = 0;
  for (const Summary& s : in)
    if (std::isfinite(s.*field)) sum += s.*field, ++n;
  if (n == 0) {
    *mean = *std = std::nan("");
    return;
  }
  *mean = sum / n;
  double sq = 0.0;
  for (const Summary& s : in)
    if (std::isfinite(s.*field)) sq += (s.*field - *mean) * (s.*field - *mean);
  *std = std::sqrt(sq / n);
}

}  // namespace

SummaryStats mean_and_std(std::span<const Summary> per_seed) {
  SummaryStats out;
  out.seeds = static_cast<int>(per_seed.size());
  for (double Summary::*f : {&Summary::ne, &Summary::os, &Summary::sr, &Summary::spl, &Summary::cr,
                             &Summary::ob, &Summary::tts, &Summary::dfc, &Summary::ttc})
    stats(per_seed, f, &(out.mean.*f), &(out.std.*f));
  for (const Summary& s : per_seed) out.mean.episodes += s.episodes;
  return out;
}

}  // namespace skytopia::eval
