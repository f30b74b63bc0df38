#include "server/station/topic_bus.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <utility>

namespace skytopia::server::station {
namespace {

constexpr uint32_t topic_bit(Topic t) { return 1u << static_cast<unsigned>(t); }

struct TopicOf {
  Topic operator()(const Frame&) const { return Topic::kFrame; }
  Topic operator()(const Telemetry&) const { return Topic::kTelemetry; }
  Topic operator()(const PlannedPath&) const { return Topic::kPlannedPath; }
  Topic operator()(const FlightEvent&) const { return Topic::kFlightEvent; }
};

}  // namespace

Topic topic_of(const Message& m) { return std::visit(TopicOf{}, m); }

struct TopicBus::State {
  // Shared by publishers, exclusive for subscribe/unsubscribe, so flights publishing from their
  // own threads do not queue behind each other on the list.
  mutable std::shared_mutex mutex;
  std::vector<std::shared_ptr<Subscription::Queue>> queues;
};

struct Subscription::Queue {
  Queue(uint32_t topics, size_t capacity, std::weak_ptr<TopicBus::State> bus)
      : topics(topics), capacity(capacity), bus(std::move(bus)) {}

  const uint32_t topics;  // topic_bit mask
  const size_t capacity;
  const std::weak_ptr<TopicBus::State> bus;

  mutable std::mutex mutex;
  std::condition_variable ready;
  std::deque<Message> messages;
  uint64_t dropped = 0;
  bool closed = false;
};

Subscription::~Subscription() { unsubscribe(); }

Subscription::Subscription(Subscription&& other) noexcept : queue_(std::move(other.queue_)) {}

Subscription& Subscription::operator=(Subscription&& other) noexcept {
  if (this != &other) {
    unsubscribe();
    queue_ = std::move(other.queue_);
  }
  return *this;
}

void Subscription::unsubscribe() {
  if (!queue_) return;
  // Locking the weak reference keeps the list alive while we edit it, even if the bus is being
  // destroyed on another thread right now.
  if (const std::shared_ptr<TopicBus::State> state = queue_->bus.lock()) {
    std::unique_lock lock(state->mutex);
    std::erase(state->queues, queue_);
  }
  queue_.reset();
}

bool Subscription::pop(Message* out, std::chrono::milliseconds timeout) {
  if (!queue_) return false;
  Queue& q = *queue_;
  std::unique_lock lock(q.mutex);
  q.ready.wait_for(lock, timeout, [&q] { return q.closed || !q.messages.empty(); });
  if (q.closed || q.messages.empty()) return false;
  Message next = std::move(q.messages.front());
  q.messages.pop_front();
  lock.unlock();
  // Outside the lock: assigning destroys the caller's previous message, possibly the last
  // reference to a frame's JPEG, and publish should not wait for that.
  *out = std::move(next);
  return true;
}

uint64_t Subscription::dropped() const {
  if (!queue_) return 0;
  std::lock_guard lock(queue_->mutex);
  return queue_->dropped;
}

size_t Subscription::size() const {
  if (!queue_) return 0;
  std::lock_guard lock(queue_->mutex);
  return queue_->messages.size();
}

bool Subscription::closed() const {
  if (!queue_) return true;
  std::lock_guard lock(queue_->mutex);
  return queue_->closed;
}

TopicBus::TopicBus() : state_(std::make_shared<State>()) {}

TopicBus::~TopicBus() {
  std::unique_lock lock(state_->mutex);
  for (const std::shared_ptr<Subscription::Queue>& q : state_->queues) {
    std::deque<Message> discarded;
    {
      std::lock_guard queue_lock(q->mutex);
      q->closed = true;
      discarded.swap(q->messages);
    }
    q->ready.notify_all();
  }
}

Subscription TopicBus::subscribe(std::initializer_list<Topic> topics, size_t capacity) {
  uint32_t mask = 0;
  for (Topic t : topics) mask |= topic_bit(t);
  Subscription s;
  s.queue_ = std::make_shared<Subscription::Queue>(mask, std::max<size_t>(capacity, 1), state_);
  std::unique_lock lock(state_->mutex);
  state_->queues.push_back(s.queue_);
  return s;
}

void TopicBus::publish(const Message& m) {
  const uint32_t bit = topic_bit(topic_of(m));
  std::shared_lock lock(state_->mutex);
  for (const std::shared_ptr<Subscription::Queue>& qp : state_->queues) {
    Subscription::Queue& q = *qp;
    if (!(q.topics & bit)) continue;
    // Copy and free outside the queue's lock, so the consumer's pop waits only for the pointer
    // moves; the list's reference keeps the queue alive for the notify after unlocking.
    Message copy = m;
    std::optional<Message> evicted;
    {
      std::lock_guard queue_lock(q.mutex);
      if (q.messages.size() >= q.capacity) {
        evicted.emplace(std::move(q.messages.front()));
        q.messages.pop_front();
        ++q.dropped;
      }
      q.messages.push_back(std::move(copy));
    }
    q.ready.notify_one();
  }
}

size_t TopicBus::subscribers() const {
  std::shared_lock lock(state_->mutex);
  return state_->queues.size();
}

}  // namespace skytopia::server::station
