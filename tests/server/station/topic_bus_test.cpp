// TopicBus: topic filtering, bounded queues that drop their oldest message, and the lifetimes of
// subscriptions and the bus across threads.
#include "server/station/topic_bus.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace skytopia::server::station {
namespace {

using std::chrono::milliseconds;

// Long enough that only a lost wake-up or a lost message makes a consumer give up, so a failure
// means a broken bus, not a slow machine.
constexpr milliseconds kPatience(30000);

Telemetry telemetry(int step) {
  Telemetry t;
  t.flight = "flight-with-a-long-identifier";  // longer than the small-string buffer
  t.step = step;
  t.time = 0.02 * step;
  return t;
}

Frame frame(int step) {
  Frame f;
  f.flight = "f";
  f.step = step;
  f.width = 2;
  f.height = 1;
  f.jpeg = std::make_shared<const std::vector<uint8_t>>(std::vector<uint8_t>{0xff, 0xd8});
  return f;
}

FlightEvent event(const std::string& kind) { return FlightEvent{"f", kind, "{}"}; }

// The step of a popped Telemetry, or -1 for any other message.
int step_of(const Message& m) {
  const auto* t = std::get_if<Telemetry>(&m);
  return t ? t->step : -1;
}

TEST(TopicBusTest, TopicOfNamesEachAlternative) {
  EXPECT_EQ(topic_of(frame(0)), Topic::kFrame);
  EXPECT_EQ(topic_of(telemetry(0)), Topic::kTelemetry);
  EXPECT_EQ(topic_of(PlannedPath{"f", {}}), Topic::kPlannedPath);
  EXPECT_EQ(topic_of(event("started")), Topic::kFlightEvent);
}

TEST(TopicBusTest, SubscriptionSeesOnlyItsTopics) {
  TopicBus bus;
  Subscription frames = bus.subscribe({Topic::kFrame}, 8);
  Subscription status = bus.subscribe({Topic::kTelemetry, Topic::kFlightEvent}, 8);
  bus.publish(telemetry(1));
  bus.publish(frame(2));
  bus.publish(PlannedPath{"f", {Eigen::Vector3f::Zero()}});
  bus.publish(event("ended"));

  ASSERT_EQ(frames.size(), 1u);
  Message m;
  ASSERT_TRUE(frames.pop(&m, milliseconds(0)));
  ASSERT_TRUE(std::holds_alternative<Frame>(m));
  EXPECT_EQ(std::get<Frame>(m).step, 2);

  ASSERT_EQ(status.size(), 2u);
  ASSERT_TRUE(status.pop(&m, milliseconds(0)));
  EXPECT_EQ(step_of(m), 1);
  ASSERT_TRUE(status.pop(&m, milliseconds(0)));
  ASSERT_TRUE(std::holds_alternative<FlightEvent>(m));
  EXPECT_EQ(std::get<FlightEvent>(m).kind, "ended");
  EXPECT_EQ(frames.dropped() + status.dropped(), 0u);
}

TEST(TopicBusTest, FrameJpegIsSharedNotCopied) {
  TopicBus bus;
  Subscription a = bus.subscribe({Topic::kFrame}, 2);
  Subscription b = bus.subscribe({Topic::kFrame}, 2);
  const Frame sent = frame(0);
  bus.publish(sent);
  Message ma, mb;
  ASSERT_TRUE(a.pop(&ma, milliseconds(0)));
  ASSERT_TRUE(b.pop(&mb, milliseconds(0)));
  EXPECT_EQ(std::get<Frame>(ma).jpeg.get(), sent.jpeg.get());
  EXPECT_EQ(std::get<Frame>(mb).jpeg.get(), sent.jpeg.get());
}

TEST(TopicBusTest, QueueIsFifo) {
  TopicBus bus;
  Subscription s = bus.subscribe({Topic::kTelemetry}, 16);
  for (int i = 0; i < 10; ++i) bus.publish(telemetry(i));
  Message m;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(s.pop(&m, milliseconds(0)));
    EXPECT_EQ(step_of(m), i);
  }
  EXPECT_EQ(s.size(), 0u);
}

TEST(TopicBusTest, OverflowDropsTheOldestAndCountsIt) {
  TopicBus bus;
  Subscription s = bus.subscribe({Topic::kTelemetry}, 8);
  for (int i = 0; i < 100; ++i) {
    bus.publish(telemetry(i));
    ASSERT_LE(s.size(), 8u);
  }
  EXPECT_EQ(s.size(), 8u);
  EXPECT_EQ(s.dropped(), 92u);
  Message m;
  for (int i = 92; i < 100; ++i) {
    ASSERT_TRUE(s.pop(&m, milliseconds(0)));
    EXPECT_EQ(step_of(m), i);
  }
  EXPECT_FALSE(s.pop(&m, milliseconds(0)));
}

TEST(TopicBusTest, ZeroCapacityHoldsOneMessage) {
  TopicBus bus;
  Subscription s = bus.subscribe({Topic::kTelemetry}, 0);
  bus.publish(telemetry(1));
  bus.publish(telemetry(2));
  EXPECT_EQ(s.size(), 1u);
  EXPECT_EQ(s.dropped(), 1u);
  Message m;
  ASSERT_TRUE(s.pop(&m, milliseconds(0)));
  EXPECT_EQ(step_of(m), 2);
}

TEST(TopicBusTest, ConsumerThatNeverPopsDoesNotBlockPublish) {
  TopicBus bus;
  Subscription stalled = bus.subscribe({Topic::kTelemetry, Topic::kFrame}, 4);
  Subscription events = bus.subscribe({Topic::kFlightEvent}, 4);
  constexpr int kMessages = 100000;
  for (int i = 0; i < kMessages; ++i) {
    if (i % 2) {
      bus.publish(telemetry(i));
    } else {
      bus.publish(frame(i));
    }
  }
  EXPECT_EQ(stalled.size(), 4u);
  EXPECT_EQ(stalled.dropped(), static_cast<uint64_t>(kMessages - 4));
  EXPECT_EQ(events.size(), 0u);
  EXPECT_EQ(events.dropped(), 0u);
  Message m;
  ASSERT_TRUE(stalled.pop(&m, milliseconds(0)));
  EXPECT_EQ(std::get<Frame>(m).step, kMessages - 4);
}

TEST(TopicBusTest, PopTimesOutOnAnEmptyQueueAndLeavesOutAlone) {
  TopicBus bus;
  Subscription s = bus.subscribe({Topic::kTelemetry}, 4);
  bus.publish(frame(0));  // another topic: must not wake or fill this queue
  Message m = event("sentinel");
  EXPECT_FALSE(s.pop(&m, milliseconds(0)));
  EXPECT_FALSE(s.pop(&m, milliseconds(20)));
  ASSERT_TRUE(std::holds_alternative<FlightEvent>(m));
  EXPECT_EQ(std::get<FlightEvent>(m).kind, "sentinel");
  EXPECT_FALSE(s.closed());
}

TEST(TopicBusTest, DefaultSubscriptionIsClosedAndEmpty) {
  Subscription s;
  Message m;
  EXPECT_FALSE(s.pop(&m, milliseconds(0)));
  EXPECT_TRUE(s.closed());
  EXPECT_EQ(s.size(), 0u);
  EXPECT_EQ(s.dropped(), 0u);
}

TEST(TopicBusTest, ConsumersOnOtherThreadsReceiveEveryMessageInOrder) {
  constexpr int kMessages = 5000;
  constexpr int kFullConsumers = 3;
  TopicBus bus;
  // Subscribed before the publisher starts, then moved into their threads.
  std::vector<Subscription> subs;
  for (int c = 0; c < kFullConsumers; ++c)
    subs.push_back(bus.subscribe({Topic::kTelemetry, Topic::kFlightEvent}, kMessages + 1));
  subs.push_back(bus.subscribe({Topic::kTelemetry, Topic::kFlightEvent}, 8));  // may lose some

  struct Received {
    std::vector<int> steps;
    bool saw_end = false;
    uint64_t dropped = 0;
  };
  std::vector<Received> received(subs.size());
  std::vector<std::thread> consumers;
  for (size_t c = 0; c < subs.size(); ++c) {
    consumers.emplace_back([&r = received[c], sub = std::move(subs[c])]() mutable {
      Message m;
      while (sub.pop(&m, kPatience)) {
        if (std::holds_alternative<FlightEvent>(m)) {
          r.saw_end = true;
          break;
        }
        r.steps.push_back(step_of(m));
      }
      r.dropped = sub.dropped();
      sub = Subscription();  // unsubscribes before the thread ends, so join() orders it
    });
  }
  std::thread publisher([&] {
    for (int i = 0; i < kMessages; ++i) bus.publish(telemetry(i));
    bus.publish(event("ended"));
  });
  publisher.join();
  for (std::thread& t : consumers) t.join();
  EXPECT_EQ(bus.subscribers(), 0u);

  std::vector<int> all(kMessages);
  for (int i = 0; i < kMessages; ++i) all[i] = i;
  for (int c = 0; c < kFullConsumers; ++c) {
    EXPECT_TRUE(received[c].saw_end) << "consumer " << c;
    EXPECT_EQ(received[c].dropped, 0u) << "consumer " << c;
    EXPECT_EQ(received[c].steps, all) << "consumer " << c;
  }
  // The small queue loses the oldest messages but keeps the rest in order, and the final event,
  // being the newest, always arrives.
  const Received& small = received.back();
  EXPECT_TRUE(small.saw_end);
  EXPECT_EQ(small.steps.size() + small.dropped, static_cast<size_t>(kMessages));
  EXPECT_TRUE(std::is_sorted(small.steps.begin(), small.steps.end()));
  EXPECT_EQ(std::adjacent_find(small.steps.begin(), small.steps.end()), small.steps.end());
}

TEST(TopicBusTest, DestroyedSubscriptionUnsubscribes) {
  TopicBus bus;
  EXPECT_EQ(bus.subscribers(), 0u);
  Subscription kept = bus.subscribe({Topic::kTelemetry}, 4);
  {
    Subscription a = bus.subscribe({Topic::kTelemetry}, 4);
    Subscription b = bus.subscribe({Topic::kFrame}, 4);
    EXPECT_EQ(bus.subscribers(), 3u);
  }
  EXPECT_EQ(bus.subscribers(), 1u);
  bus.publish(telemetry(7));
  EXPECT_EQ(kept.size(), 1u);
}

TEST(TopicBusTest, MovedSubscriptionKeepsItsQueue) {
  TopicBus bus;
  Subscription a = bus.subscribe({Topic::kTelemetry}, 4);
  bus.publish(telemetry(1));

  Subscription b(std::move(a));
  EXPECT_EQ(bus.subscribers(), 1u);
  EXPECT_EQ(b.size(), 1u);
  Message m;
  // A moved-from subscription is defined to be empty and closed.
  EXPECT_FALSE(a.pop(&m, milliseconds(0)));  // NOLINT(bugprone-use-after-move)
  EXPECT_TRUE(a.closed());

  Subscription c = bus.subscribe({Topic::kTelemetry}, 4);
  EXPECT_EQ(bus.subscribers(), 2u);
  c = std::move(b);  // c's own queue is unsubscribed; b's queue moves in
  EXPECT_EQ(bus.subscribers(), 1u);
  bus.publish(telemetry(2));
  ASSERT_TRUE(c.pop(&m, milliseconds(0)));
  EXPECT_EQ(step_of(m), 1);
  ASSERT_TRUE(c.pop(&m, milliseconds(0)));
  EXPECT_EQ(step_of(m), 2);
}

TEST(TopicBusTest, SubscribeAndUnsubscribeWhilePublishing) {
  TopicBus bus;
  Subscription steady = bus.subscribe({Topic::kTelemetry}, 1 << 16);
  std::atomic<bool> stop{false};
  std::atomic<int> published{0};
  std::thread publisher([&] {
    while (!stop.load()) {
      bus.publish(telemetry(published.load()));
      published.fetch_add(1);
    }
  });
  while (published.load() == 0) std::this_thread::yield();
  for (int i = 0; i < 2000; ++i) {
    Subscription churn = bus.subscribe({Topic::kTelemetry}, 2);
    Subscription moved = std::move(churn);
  }
  stop.store(true);
  publisher.join();
  EXPECT_EQ(bus.subscribers(), 1u);
  EXPECT_EQ(steady.size() + steady.dropped(), static_cast<uint64_t>(published.load()));
}

TEST(TopicBusTest, DestroyingTheBusWakesABlockedPop) {
  auto bus = std::make_unique<TopicBus>();
  Subscription s = bus->subscribe({Topic::kTelemetry}, 4);
  std::atomic<bool> waiting{false};
  bool popped = true;
  // If the bus forgot to wake it, this pop would sleep for an hour and the test time out.
  std::thread consumer([&] {
    Message m;
    waiting.store(true);
    popped = s.pop(&m, std::chrono::hours(1));
  });
  while (!waiting.load()) std::this_thread::yield();
  // Give the consumer time to block; should it not have yet, its pop sees a closed queue instead,
  // which must answer the same.
  std::this_thread::sleep_for(milliseconds(20));
  bus.reset();
  consumer.join();
  EXPECT_FALSE(popped);
  EXPECT_TRUE(s.closed());
}

TEST(TopicBusTest, PopsAfterTheBusIsGoneReturnFalse) {
  auto bus = std::make_unique<TopicBus>();
  Subscription s = bus->subscribe({Topic::kTelemetry}, 4);
  bus->publish(telemetry(1));
  bus->publish(telemetry(2));
  bus.reset();
  Message m;
  EXPECT_FALSE(s.pop(&m, milliseconds(0)));
  EXPECT_TRUE(s.closed());
  EXPECT_EQ(s.size(), 0u);
}

TEST(TopicBusTest, SubscriptionMayOutliveItsBus) {
  Subscription outer;
  {
    TopicBus bus;
    outer = bus.subscribe({Topic::kFrame}, 1);
    bus.publish(frame(1));
    bus.publish(frame(2));
  }
  EXPECT_EQ(outer.dropped(), 1u);
  Subscription moved = std::move(outer);  // moving and destroying must not reach the freed bus
  EXPECT_TRUE(moved.closed());
}

}  // namespace
}  // namespace skytopia::server::station
