#include "server/foxglove/ws_protocol.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

namespace skytopia::server::foxglove {
namespace {

using nlohmann::json;

// The one status an op answered with, parsed; fails the test unless there is exactly one.
json only_status(const Subscriptions::Outcome& out) {
  EXPECT_EQ(out.statuses.size(), 1u);
  if (out.statuses.size() != 1) return {};
  return json::parse(out.statuses[0]);
}

void expect_error_status(const json& status, const std::string& mentions) {
  EXPECT_EQ(status["op"], "status");
  EXPECT_EQ(status["level"], 2);
  EXPECT_NE(status["message"].get<std::string>().find(mentions), std::string::npos)
      << status["message"];
}

TEST(WsProtocolTest, SubprotocolsAreTheTwoNamesInUse) {
  EXPECT_TRUE(is_foxglove_subprotocol("foxglove.sdk.v1"));
  EXPECT_TRUE(is_foxglove_subprotocol("foxglove.websocket.v1"));
  EXPECT_FALSE(is_foxglove_subprotocol("foxglove.websocket.v2"));
  EXPECT_FALSE(is_foxglove_subprotocol(""));
}

TEST(WsProtocolTest, ServerInfoHasEveryFieldOfTheSpec) {
  const json j = json::parse(server_info_json("skytopia", "s42", {{"version", "1.2"}}));
  EXPECT_EQ(j["op"], "serverInfo");
  EXPECT_EQ(j["name"], "skytopia");
  EXPECT_EQ(j["capabilities"], json::array());
  EXPECT_EQ(j["supportedEncodings"], json::array());
  EXPECT_EQ(j["metadata"], json({{"version", "1.2"}}));
  EXPECT_EQ(j["sessionId"], "s42");
}

TEST(WsProtocolTest, AdvertiseListsEachChannelWithItsSchema) {
  const Channel channels[] = {
      {1, "/camera", "json", "foxglove.CompressedImage", R"({"type":"object"})", "jsonschema"},
      {7, "/pose", "json", "foxglove.PoseInFrame", "{}", "jsonschema"}};
  const json j = json::parse(advertise_json(channels));
  EXPECT_EQ(j["op"], "advertise");
  ASSERT_EQ(j["channels"].size(), 2u);
  const json& c = j["channels"][0];
  EXPECT_EQ(c["id"], 1);
  EXPECT_EQ(c["topic"], "/camera");
  EXPECT_EQ(c["encoding"], "json");
  EXPECT_EQ(c["schemaName"], "foxglove.CompressedImage");
  EXPECT_EQ(c["schema"], R"({"type":"object"})");
  EXPECT_EQ(c["schemaEncoding"], "jsonschema");
  EXPECT_EQ(j["channels"][1]["id"], 7);
}

TEST(WsProtocolTest, UnadvertiseAndStatus) {
  const uint32_t ids[] = {3, 4};
  EXPECT_EQ(json::parse(unadvertise_json(ids)),
            json({{"op", "unadvertise"}, {"channelIds", {3, 4}}}));
  EXPECT_EQ(json::parse(status_json(StatusLevel::kWarning, "slow")),
            json({{"op", "status"}, {"level", 1}, {"message", "slow"}}));
}

TEST(WsProtocolTest, StatusQuotingInvalidUtf8DoesNotThrow) {
  const std::string bad = "unknown op '\xff\xfe'";
  const json j = json::parse(status_json(StatusLevel::kError, bad));
  EXPECT_EQ(j["level"], 2);
}

TEST(WsProtocolTest, MessageDataIsOpcodeSubscriptionTimestampPayloadLittleEndian) {
  const std::vector<uint8_t> m = message_data(0x04030201u, 0x0807060504030201ull, "{}");
  const std::vector<uint8_t> want = {0x01, 0x01, 0x02, 0x03, 0x04, 0x01, 0x02, 0x03,
                                     0x04, 0x05, 0x06, 0x07, 0x08, '{',  '}'};
  EXPECT_EQ(m, want);
  EXPECT_EQ(message_data(9, 0, "").size(), kMessageDataHeaderBytes);
}

TEST(WsProtocolTest, SubscribeThenUnsubscribe) {
  Subscriptions subs({1, 2, 3});
  Subscriptions::Outcome out = subs.apply(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":2},{"id":5,"channelId":3}]})");
  EXPECT_TRUE(out.statuses.empty());
  EXPECT_EQ(out.added, (std::vector<uint32_t>{0, 5}));
  EXPECT_EQ(subs.of_channel(2), std::vector<uint32_t>{0});
  EXPECT_EQ(subs.of_channel(3), std::vector<uint32_t>{5});
  EXPECT_TRUE(subs.of_channel(1).empty());
  EXPECT_EQ(subs.channel_of(5), 3u);
  EXPECT_EQ(subs.channel_of(1), std::nullopt);
  out = subs.apply(R"({"op":"unsubscribe","subscriptionIds":[0]})");
  EXPECT_TRUE(out.statuses.empty());
  EXPECT_EQ(out.removed, std::vector<uint32_t>{0});
  EXPECT_TRUE(subs.of_channel(2).empty());
  EXPECT_EQ(subs.size(), 1u);
}

TEST(WsProtocolTest, MalformedJsonGetsAStatus) {
  Subscriptions subs({1});
  expect_error_status(only_status(subs.apply("{\"op\":\"subscribe\",")), "malformed JSON");
  expect_error_status(only_status(subs.apply("[1,2]")), "not a JSON object");
  expect_error_status(only_status(subs.apply(R"({"op":7})")), "'op'");
  expect_error_status(only_status(subs.apply("")), "malformed JSON");
  EXPECT_EQ(subs.size(), 0u);
}

TEST(WsProtocolTest, UnknownOpsGetAStatusAndChangeNothing) {
  Subscriptions subs({1});
  expect_error_status(only_status(subs.apply(R"({"op":"advertise","channels":[]})")),
                      "'advertise' is not supported");
  expect_error_status(only_status(subs.apply(R"({"op":"setParameters","parameters":[]})")),
                      "'setParameters' is not supported");
  EXPECT_EQ(subs.size(), 0u);
}

TEST(WsProtocolTest, UnknownChannelIsRefusedAndTheValidEntriesTakeEffect) {
  Subscriptions subs({1, 2});
  const Subscriptions::Outcome out = subs.apply(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":99},{"id":1,"channelId":2}]})");
  expect_error_status(only_status(out), "unknown channel 99");
  EXPECT_EQ(out.added, std::vector<uint32_t>{1});
  EXPECT_EQ(subs.of_channel(2), std::vector<uint32_t>{1});
}

TEST(WsProtocolTest, BadEntriesAreCountedInOneStatus) {
  Subscriptions subs({1, 2});
  const Subscriptions::Outcome out = subs.apply(
      R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1},{"id":"a","channelId":1},)"
      R"(3,{"id":4294967296,"channelId":1},{"id":2,"channelId":1.5}]})");
  const json status = only_status(out);
  expect_error_status(status, "is not {\"id\": uint32");
  expect_error_status(status, "(and 4 more refused)");
  EXPECT_TRUE(out.added.empty());
  EXPECT_EQ(subs.size(), 0u);
}

TEST(WsProtocolTest, DuplicatesAreRefused) {
  Subscriptions subs({1, 2});
  EXPECT_TRUE(subs.apply(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1}]})")
                  .statuses.empty());
  expect_error_status(
      only_status(subs.apply(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":2}]})")),
      "subscription id 0 is in use");
  expect_error_status(
      only_status(subs.apply(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})")),
      "channel 1 is subscribed already");
  EXPECT_EQ(subs.size(), 1u);
}

TEST(WsProtocolTest, UnsubscribingWhatIsNotThereGetsAStatus) {
  Subscriptions subs({1});
  expect_error_status(only_status(subs.apply(R"({"op":"unsubscribe","subscriptionIds":[3]})")),
                      "unknown subscription 3");
  expect_error_status(only_status(subs.apply(R"({"op":"unsubscribe","subscriptionIds":["x"]})")),
                      "is not a subscription id");
  expect_error_status(only_status(subs.apply(R"({"op":"unsubscribe","subscriptionIds":3})")),
                      "'subscriptionIds' must be an array");
  expect_error_status(only_status(subs.apply(R"({"op":"subscribe"})")),
                      "'subscriptions' must be an array");
}

TEST(WsProtocolTest, AHugeBadEntryGivesAShortStatus) {
  Subscriptions subs({1});
  const std::string big(100000, 'x');
  const Subscriptions::Outcome out =
      subs.apply(R"({"op":"subscribe","subscriptions":[")" + big + R"("]})");
  const json status = only_status(out);
  EXPECT_LT(status["message"].get<std::string>().size(), 300u);
}

}  // namespace
}  // namespace skytopia::server::foxglove
