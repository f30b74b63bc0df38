// The ground station's in-process topic bus: typed messages from flights to every consumer.
//
//   station::TopicBus bus;
//   station::Subscription viewer =
//       bus.subscribe({station::Topic::kFrame, station::Topic::kTelemetry}, /*capacity=*/8);
//   bus.publish(station::Telemetry{...});          // never blocks, whoever listens
//   station::Message m;
//   while (!viewer.closed()) {
//     if (viewer.pop(&m, std::chrono::milliseconds(100))) send(m);
//   }
//
// Publishers are flights (EpisodeRunner callbacks); consumers are browser sessions, the SQLite
// recorder and, later, the DDS bridge. Each subscription has its own bounded queue: when it is
// full the oldest message of that queue is dropped and counted, so a slow consumer loses messages
// but never slows the control loop or grows memory. Subscriptions unsubscribe when destroyed.
// A subscription may outlive its bus: it is then closed and every pop() returns false at once.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace skytopia::server::station {

/// One rendered view as JPEG.
struct Frame {
  std::string flight;  ///< flight id
  int step = 0;        ///< control step the view was taken before
  int width = 0, height = 0;
  uint64_t render_time_us = 0;  ///< wall clock (µs since the Unix epoch) when it was rendered
  std::shared_ptr<const std::vector<uint8_t>> jpeg;  ///< shared: one encoding for every consumer
};

/// The vehicle at one 50 Hz control step.
struct Telemetry {
  std::string flight;
  int step = 0;
  double time = 0.0;  ///< simulated seconds since the start
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f velocity = Eigen::Vector3f::Zero();  ///< world
  float v_forward = 0.f, v_left = 0.f;                 ///< heading frame, as the command
  float command_vx = 0.f, command_vy = 0.f, command_yaw_rate = 0.f;
  float clearance = 0.f;      ///< SDF at the body centre, m
  float goal_distance = 0.f;  ///< m
};

/// The planned (reference) path of a flight, sent once at its start.
struct PlannedPath {
  std::string flight;
  std::vector<Eigen::Vector3f> points;
};

/// Flight lifecycle: "started", "ended" (with metrics) or "error"; `json` carries the details.
struct FlightEvent {
  std::string flight;
  std::string kind;
  std::string json;
  /// Set on the copy of an end event that the recorder publishes once the episode is stored, so
  /// that a browser told of the end finds the episode complete.
  bool recorded = false;
};

using Message = std::variant<Frame, Telemetry, PlannedPath, FlightEvent>;

enum class Topic { kFrame, kTelemetry, kPlannedPath, kFlightEvent };
/// The topic a message travels on.
Topic topic_of(const Message& m);

class TopicBus;

/// A consumer's bounded queue. Movable, not copyable; unsubscribes when destroyed.
class Subscription {
 public:
  Subscription() = default;
  ~Subscription();
  Subscription(Subscription&&) noexcept;
  Subscription& operator=(Subscription&&) noexcept;

  /// Waits up to `timeout` for the next message; false when none came (or the bus closed).
  /// `out` is left untouched when it returns false.
  bool pop(Message* out, std::chrono::milliseconds timeout);
  /// Messages dropped so far because the queue was full.
  uint64_t dropped() const;
  /// Messages waiting.
  size_t size() const;
  /// True once the bus is destroyed (its waiting messages are discarded), and for a
  /// default-constructed or moved-from subscription: pop() will never return a message again.
  bool closed() const;

 private:
  friend class TopicBus;
  struct Queue;
  void unsubscribe();
  // Shared with the bus's list so that publish can fill it while the consumer pops; the queue
  // reaches its bus only through a weak reference, so it may outlive the bus.
  std::shared_ptr<Queue> queue_;
};

/// Any thread may publish, subscribe or destroy a subscription while others do the same. Only
/// the bus's own destruction must wait until no thread is inside publish() or subscribe().
class TopicBus {
 public:
  TopicBus();
  /// Closes every live subscription and wakes the consumers waiting in pop().
  ~TopicBus();
  TopicBus(const TopicBus&) = delete;
  TopicBus& operator=(const TopicBus&) = delete;

  /// A new queue of `capacity` messages (0 counts as 1) for the given topics.
  Subscription subscribe(std::initializer_list<Topic> topics, size_t capacity);
  /// Copies `m` into every matching queue; never blocks on a consumer.
  void publish(const Message& m);
  /// Current number of subscriptions.
  size_t subscribers() const;

 private:
  friend class Subscription;
  struct State;
  // The list of queues lives in a block of its own that a subscription can lock weakly, so a
  // subscription destroyed after the bus finds it gone instead of touching freed memory.
  std::shared_ptr<State> state_;
};

}  // namespace skytopia::server::station
