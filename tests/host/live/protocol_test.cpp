// The parse of a client's requests (live/protocol.hpp), by hand.
#include "vergence/live/protocol.hpp"

#include <gtest/gtest.h>

namespace vergence::live {
namespace {

using Kind = ClientRequest::Kind;

TEST(ClientRequest, SubscribeKeepsTheWellFormedSubscriptionsAndNamesTheOthers) {
  const ClientRequest r = parse_client_request(
      R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":7},{"id":-1,"channelId":2},)"
      R"({"id":2,"channelId":4294967296},5,{"id":3,"channelId":8}]})");
  EXPECT_EQ(r.kind, Kind::subscribe);
  ASSERT_EQ(r.subscriptions.size(), 2U);
  EXPECT_EQ(r.subscriptions[0].id, 1U);
  EXPECT_EQ(r.subscriptions[0].channel, 7U);
  EXPECT_EQ(r.subscriptions[1].channel, 8U);
  ASSERT_EQ(r.errors.size(), 3U);
  EXPECT_EQ(r.errors[0],
            R"(subscribe: a subscription is not {id, channelId}: {"channelId":2,"id":-1})");
}

TEST(ClientRequest, UnsubscribeAndWhatIsRefused) {
  const ClientRequest u = parse_client_request(R"({"op":"unsubscribe","subscriptionIds":[3,"x"]})");
  EXPECT_EQ(u.kind, Kind::unsubscribe);
  EXPECT_EQ(u.subscription_ids, std::vector<std::uint32_t>{3});
  EXPECT_EQ(u.errors.size(), 1U);
  for (const char* text :
       {"", "nonsense", "[1,2]", R"({"ops":"subscribe"})", R"({"op":5})", R"({"op":"subscribe"})",
        R"({"op":"unsubscribe","subscriptionIds":{}})", R"({"op":"advertise","channels":[]})"}) {
    SCOPED_TRACE(text);
    const ClientRequest r = parse_client_request(text);
    EXPECT_EQ(r.kind, Kind::invalid);
    EXPECT_EQ(r.errors.size(), 1U);
  }
  EXPECT_EQ(parse_client_request(R"({"op":"advertise"})").errors[0],
            R"(unknown or unsupported op "advertise")");
}

}  // namespace
}  // namespace vergence::live
