// The station's pure parts (issue #13): the Foxglove frames and base64, the
// token checks, the endpoint flags, the echo rules of commands and setpoints
// (services/common/operator_link.h), the vehicle view the console is served
// from, and the station file the other tools find it by.
#include "services/station/web_server.h"
#include "services/station/station_node.h"
#include "services/station/station_file.h"
#include "services/common/operator_link.h"
#include "services/common/vehicle_view.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace holdfast {
namespace {

using namespace std::chrono_literals;
using service::Clock;

// ------------------------------------------------------------------ base64

TEST(Base64, EncodesTheRfc4648TestVectors) {
  EXPECT_EQ(station::base64(""), "");
  EXPECT_EQ(station::base64("f"), "Zg==");
  EXPECT_EQ(station::base64("fo"), "Zm8=");
  EXPECT_EQ(station::base64("foo"), "Zm9v");
  EXPECT_EQ(station::base64("foob"), "Zm9vYg==");
  EXPECT_EQ(station::base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(station::base64("foobar"), "Zm9vYmFy");
}

TEST(Base64, EncodesBinaryBytesIncludingNulAndFf) {
  EXPECT_EQ(station::base64(std::string("\x00\xff", 2)), "AP8=");
  EXPECT_EQ(station::base64(std::string("\xff\xff\xff", 3)), "////");
  EXPECT_EQ(station::base64(std::string("\x00\x00\x00", 3)), "AAAA");
  EXPECT_EQ(station::base64(std::string("\x00\xff\x00\xff", 4)), "AP8A/w==");
}

// ---------------------------------------------------------------- Foxglove

TEST(Foxglove, MessageDataIsOpcodeOneThenLittleEndianIdsThenThePayload) {
  const std::string payload("ab\0cd", 5);  // an embedded NUL is kept
  const std::string m = station::foxgloveMessageData(0x01020304u, 0x1122334455667788ull, payload);
  ASSERT_EQ(m.size(), 1u + 4u + 8u + payload.size());
  auto byte = [&](size_t i) { return static_cast<unsigned>(static_cast<unsigned char>(m[i])); };
  EXPECT_EQ(byte(0), 0x01u);
  // subscription id, little-endian
  EXPECT_EQ(byte(1), 0x04u);
  EXPECT_EQ(byte(2), 0x03u);
  EXPECT_EQ(byte(3), 0x02u);
  EXPECT_EQ(byte(4), 0x01u);
  // receive timestamp, little-endian
  const unsigned ts[8] = {0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
  for (size_t i = 0; i < 8; ++i) EXPECT_EQ(byte(5 + i), ts[i]) << "timestamp byte " << i;
  EXPECT_EQ(m.substr(13), payload);
}

TEST(Foxglove, MessageDataWithAnEmptyPayloadIsTheThirteenByteHeader) {
  const std::string m = station::foxgloveMessageData(0xffffffffu, 0, "");
  ASSERT_EQ(m.size(), 13u);
  EXPECT_EQ(m[0], '\x01');
  EXPECT_EQ(m.substr(1, 4), std::string("\xff\xff\xff\xff", 4));
  EXPECT_EQ(m.substr(5, 8), std::string(8, '\0'));
}

TEST(Foxglove, ServerInfoNamesTheOpAndTheSession) {
  const std::string s = station::foxgloveServerInfo("session-42");
  EXPECT_NE(s.find("\"op\":\"serverInfo\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"sessionId\":\"session-42\""), std::string::npos) << s;
}

TEST(Foxglove, AdvertiseListsEveryChannelWithProtobufEncodingAndTheBase64Schema) {
  std::vector<station::FoxgloveChannel> channels(2);
  channels[0].id = 3;
  channels[0].topic = "rt/holdfast/controller_status";
  channels[0].schema_name = "holdfast.telemetry.ControllerStatus";
  channels[1].id = 17;
  channels[1].topic = "rt/holdfast/vehicle_state";
  channels[1].schema_name = "holdfast.telemetry.VehicleState";
  const std::string schema("\x0a\x00\xff" "foobar", 9);
  const std::string a = station::foxgloveAdvertise(channels, schema);
  EXPECT_NE(a.find("\"op\":\"advertise\""), std::string::npos) << a;
  EXPECT_NE(a.find("\"id\":3"), std::string::npos) << a;
  EXPECT_NE(a.find("\"id\":17"), std::string::npos) << a;
  EXPECT_NE(a.find("\"topic\":\"rt/holdfast/controller_status\""), std::string::npos) << a;
  EXPECT_NE(a.find("\"topic\":\"rt/holdfast/vehicle_state\""), std::string::npos) << a;
  EXPECT_NE(a.find("\"schemaName\":\"holdfast.telemetry.ControllerStatus\""), std::string::npos) << a;
  EXPECT_NE(a.find("\"schemaName\":\"holdfast.telemetry.VehicleState\""), std::string::npos) << a;
  // Both channels: protobuf, and the schema as base64 of the given bytes.
  const std::string enc = "\"encoding\":\"protobuf\"";
  const size_t e1 = a.find(enc);
  ASSERT_NE(e1, std::string::npos) << a;
  EXPECT_NE(a.find(enc, e1 + 1), std::string::npos) << a;
  const std::string sch = "\"schema\":\"" + station::base64(schema) + "\"";
  EXPECT_EQ(station::base64(schema), "CgD/Zm9vYmFy");
  const size_t s1 = a.find(sch);
  ASSERT_NE(s1, std::string::npos) << a;
  EXPECT_NE(a.find(sch, s1 + 1), std::string::npos) << a;
}

// ------------------------------------------------------------------- token

TEST(Token, QueryParameterReadsTheNamedValue) {
  EXPECT_EQ(station::queryParameter("/ws?token=abc&x=1", "token"), "abc");
  EXPECT_EQ(station::queryParameter("/ws?token=abc&x=1", "x"), "1");
  EXPECT_EQ(station::queryParameter("/ws?x=1&token=abc", "token"), "abc");
}

TEST(Token, QueryParameterIsEmptyForAMissingNameOrNoQuery) {
  EXPECT_EQ(station::queryParameter("/ws?token=abc&x=1", "y"), "");
  EXPECT_EQ(station::queryParameter("/ws", "token"), "");
  EXPECT_EQ(station::queryParameter("/ws/token=abc", "token"), "");
}

TEST(Token, QueryParameterDoesNotMatchANameThatOnlyStartsWithTheAskedOne) {
  EXPECT_EQ(station::queryParameter("/ws?tokenx=1", "token"), "");
  EXPECT_EQ(station::queryParameter("/ws?xtoken=1", "token"), "");
  EXPECT_EQ(station::queryParameter("/ws?tokenx=1&token=good", "token"), "good");
}

TEST(Token, MatchesOnlyAnEqualToken) {
  EXPECT_TRUE(station::tokenMatches("s3cret-token", "s3cret-token"));
  EXPECT_FALSE(station::tokenMatches("s3cret-tokeX", "s3cret-token"));  // same length
  EXPECT_FALSE(station::tokenMatches("Xs3cret-token", "s3cret-token"));
  EXPECT_FALSE(station::tokenMatches("s3cret", "s3cret-token"));
  EXPECT_FALSE(station::tokenMatches("", "s3cret-token"));
}

TEST(Token, AnEmptyExpectedTokenMatchesNothing) {
  EXPECT_FALSE(station::tokenMatches("", ""));
  EXPECT_FALSE(station::tokenMatches("anything", ""));
}

// ---------------------------------------------------------------- endpoint

TEST(Endpoint, ParsesAnIpv4AddressAndPort) {
  std::string addr, why;
  int port = -1;
  ASSERT_TRUE(station::parseEndpoint("--listen", "127.0.0.1:8080", &addr, &port, &why)) << why;
  EXPECT_EQ(addr, "127.0.0.1");
  EXPECT_EQ(port, 8080);
}

TEST(Endpoint, ParsesABracketedIpv6AddressWithoutTheBrackets) {
  std::string addr, why;
  int port = -1;
  ASSERT_TRUE(station::parseEndpoint("--foxglove", "[::1]:8765", &addr, &port, &why)) << why;
  EXPECT_EQ(addr, "::1");
  EXPECT_EQ(port, 8765);
}

TEST(Endpoint, RefusesAMissingOrBadAddressOrPortNamingTheFlagAndTheValue) {
  for (const std::string text : {"127.0.0.1", ":80", "host:", "h:70000", "h:8a"}) {
    std::string addr = "untouched", why;
    int port = -1;
    EXPECT_FALSE(station::parseEndpoint("--listen", text, &addr, &port, &why)) << text;
    EXPECT_NE(why.find("--listen"), std::string::npos) << text << ": " << why;
    EXPECT_NE(why.find(text), std::string::npos) << text << ": " << why;
  }
}

TEST(Endpoint, LoopbackIsOneTwoSevenSlashEightAndColonColonOne) {
  EXPECT_TRUE(station::isLoopback("127.0.0.1"));
  EXPECT_TRUE(station::isLoopback("127.5.5.5"));
  EXPECT_TRUE(station::isLoopback("::1"));
  EXPECT_FALSE(station::isLoopback("0.0.0.0"));
  EXPECT_FALSE(station::isLoopback("192.168.2.1"));
}

// ------------------------------------------------------------ command echo

msg::ControllerStatus commandStatus(const std::string& source, uint64_t epoch, ops::CommandKind kind, uint64_t sequence,
                                    bool applied) {
  msg::ControllerStatus st;
  st.command_source(source);
  st.command_epoch(epoch);
  st.command_kind(static_cast<uint8_t>(kind));
  st.command_sequence(sequence);
  st.command_applied(applied);
  return st;
}

TEST(CommandEcho, CommandKindsHaveTheWireValuesTheStatusCarries) {
  EXPECT_EQ(static_cast<int>(ops::CommandKind::kArm), 0);
  EXPECT_EQ(static_cast<int>(ops::CommandKind::kDisarm), 1);
  EXPECT_EQ(static_cast<int>(ops::CommandKind::kEstop), 2);
  EXPECT_EQ(static_cast<int>(ops::CommandKind::kReset), 3);
  EXPECT_EQ(static_cast<int>(ops::CommandKind::kHeartbeat), 4);
}

TEST(CommandEcho, AnArmIsNotDueBeforeAnyControllerStatusEvenWhenMatched) {
  service::CommandEcho c(ops::CommandKind::kArm, "station", 7);
  uint64_t seq = 10;
  const Clock::time_point t0 = Clock::now();
  EXPECT_FALSE(c.due(t0, true, &seq).has_value());
  EXPECT_FALSE(c.due(t0 + 5s, true, &seq).has_value());
  EXPECT_EQ(seq, 10u) << "nothing written, nothing taken";
  EXPECT_FALSE(c.sent());
  c.observe(msg::ControllerStatus{});
  const auto w = c.due(t0 + 6s, true, &seq);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->sequence_number(), 10u);
  EXPECT_EQ(seq, 11u);
  EXPECT_TRUE(c.sent());
}

TEST(CommandEcho, AnEstopIsDueBeforeAnyStatus) {
  service::CommandEcho c(ops::CommandKind::kEstop, "station", 7);
  uint64_t seq = 1;
  const auto w = c.due(Clock::now(), true, &seq);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->kind(), static_cast<uint8_t>(ops::CommandKind::kEstop));
  EXPECT_TRUE(c.estop());
}

TEST(CommandEcho, NothingIsDueWhenNoReaderMatched) {
  service::CommandEcho arm(ops::CommandKind::kArm, "station", 7);
  service::CommandEcho estop(ops::CommandKind::kEstop, "station", 7);
  arm.observe(msg::ControllerStatus{});
  uint64_t seq = 1;
  const Clock::time_point t0 = Clock::now();
  EXPECT_FALSE(arm.due(t0, false, &seq).has_value());
  EXPECT_FALSE(estop.due(t0, false, &seq).has_value());
  EXPECT_EQ(seq, 1u);
}

TEST(CommandEcho, AnArmIsWrittenAgainOneSecondLaterWithTheNextSequence) {
  service::CommandEcho c(ops::CommandKind::kArm, "station", 7);
  c.observe(msg::ControllerStatus{});
  uint64_t seq = 41;
  const Clock::time_point t0 = Clock::now();
  const auto w1 = c.due(t0, true, &seq);
  ASSERT_TRUE(w1.has_value());
  EXPECT_EQ(w1->sequence_number(), 41u);
  EXPECT_EQ(w1->kind(), static_cast<uint8_t>(ops::CommandKind::kArm));
  EXPECT_EQ(w1->source().to_string(), "station");
  EXPECT_EQ(w1->epoch(), 7u);
  EXPECT_EQ(seq, 42u);
  EXPECT_EQ(c.firstSentAt(), t0);
  EXPECT_FALSE(c.due(t0 + 200ms, true, &seq).has_value());
  EXPECT_FALSE(c.due(t0 + 999ms, true, &seq).has_value());
  EXPECT_EQ(seq, 42u);
  const auto w2 = c.due(t0 + 1000ms, true, &seq);
  ASSERT_TRUE(w2.has_value());
  EXPECT_EQ(w2->sequence_number(), 42u);
  EXPECT_EQ(seq, 43u);
  EXPECT_EQ(c.lastSequence(), 42u);
  EXPECT_EQ(c.firstSentAt(), t0) << "the first write's time stays";
}

TEST(CommandEcho, AnEstopIsWrittenAgainEveryTwoHundredMilliseconds) {
  service::CommandEcho c(ops::CommandKind::kEstop, "station", 7);
  uint64_t seq = 5;
  const Clock::time_point t0 = Clock::now();
  ASSERT_TRUE(c.due(t0, true, &seq).has_value());
  EXPECT_FALSE(c.due(t0 + 199ms, true, &seq).has_value());
  const auto w2 = c.due(t0 + 200ms, true, &seq);
  ASSERT_TRUE(w2.has_value());
  EXPECT_EQ(w2->sequence_number(), 6u);
  EXPECT_EQ(seq, 7u);
}

TEST(CommandEcho, AStatusNamingASentSequenceIsTheEchoAndTellsWhetherItWasApplied) {
  for (const bool applied : {true, false}) {
    service::CommandEcho c(ops::CommandKind::kArm, "station", 7);
    c.observe(msg::ControllerStatus{});
    uint64_t seq = 3;
    const Clock::time_point t0 = Clock::now();
    ASSERT_TRUE(c.due(t0, true, &seq).has_value());       // sequence 3
    ASSERT_TRUE(c.due(t0 + 1s, true, &seq).has_value());  // sequence 4
    EXPECT_FALSE(c.echoed());
    // The echo of the first write, arriving after the second was sent.
    c.observe(commandStatus("station", 7, ops::CommandKind::kArm, 3, applied));
    EXPECT_TRUE(c.echoed()) << "applied " << applied;
    EXPECT_EQ(c.applied(), applied);
    EXPECT_EQ(c.status().command_sequence(), 3u);
    EXPECT_FALSE(c.due(t0 + 5s, true, &seq).has_value()) << "an echoed command is not written again";
  }
}

TEST(CommandEcho, AStatusOfAnotherSourceEpochKindOrSequenceIsNotTheEcho) {
  const std::vector<msg::ControllerStatus> others = {
      commandStatus("holdfast-arm", 7, ops::CommandKind::kArm, 3, true),  // another source
      commandStatus("station", 8, ops::CommandKind::kArm, 3, true),       // another epoch
      commandStatus("station", 7, ops::CommandKind::kDisarm, 3, true),    // another kind
      commandStatus("station", 7, ops::CommandKind::kArm, 4, true),       // a sequence never sent
      commandStatus("station", 7, ops::CommandKind::kArm, 2, true),       // a sequence never sent
  };
  for (size_t i = 0; i < others.size(); ++i) {
    service::CommandEcho c(ops::CommandKind::kArm, "station", 7);
    c.observe(msg::ControllerStatus{});
    uint64_t seq = 3;
    ASSERT_TRUE(c.due(Clock::now(), true, &seq).has_value());
    c.observe(others[i]);
    EXPECT_FALSE(c.echoed()) << "status " << i;
    EXPECT_FALSE(c.applied()) << "status " << i;
  }
}

TEST(CommandEcho, AStatusBeforeAnythingWasSentIsNotTheEcho) {
  service::CommandEcho c(ops::CommandKind::kArm, "station", 7);
  c.observe(commandStatus("station", 7, ops::CommandKind::kArm, 0, true));
  EXPECT_FALSE(c.echoed());
}

// CI saw it: the controller echoed an E-stop before the allocator's reader had
// matched the tool's volatile writer, the tool left, and the allocator never
// latched; a restarted controller then armed and thrust came back.
TEST(CommandEcho, AnEstopEchoedByTheControllerIsWrittenAgainUntilTheAllocatorLatchesIt) {
  service::CommandEcho c(ops::CommandKind::kEstop, "station", 7);
  uint64_t seq = 5;
  const Clock::time_point t0 = Clock::now();
  ASSERT_TRUE(c.due(t0, true, &seq).has_value());  // sequence 5
  c.observe(commandStatus("station", 7, ops::CommandKind::kEstop, 5, true));
  EXPECT_TRUE(c.echoed());
  EXPECT_FALSE(c.done()) << "the controller has it, the allocator does not";
  msg::AllocatorStatus a;
  a.estop_latched(false);
  c.observeAllocator(a);
  EXPECT_FALSE(c.allocatorLatched());
  const auto again = c.due(t0 + 200ms, true, &seq);
  ASSERT_TRUE(again.has_value()) << "written again after the controller's echo";
  EXPECT_EQ(again->sequence_number(), 6u);
  a.estop_latched(true);
  c.observeAllocator(a);
  EXPECT_TRUE(c.allocatorLatched());
  EXPECT_TRUE(c.done());
  EXPECT_FALSE(c.due(t0 + 400ms, true, &seq).has_value()) << "both latches have it: not written again";
}

TEST(CommandEcho, AnArmOrARefusedEstopIsDoneAtTheEchoWithoutTheAllocator) {
  service::CommandEcho arm(ops::CommandKind::kArm, "station", 7);
  arm.observe(msg::ControllerStatus{});
  uint64_t seq = 3;
  ASSERT_TRUE(arm.due(Clock::now(), true, &seq).has_value());
  arm.observe(commandStatus("station", 7, ops::CommandKind::kArm, 3, true));
  EXPECT_TRUE(arm.done());
  service::CommandEcho estop(ops::CommandKind::kEstop, "station", 7);
  ASSERT_TRUE(estop.due(Clock::now(), true, &seq).has_value());
  estop.observe(commandStatus("station", 7, ops::CommandKind::kEstop, 4, false));
  EXPECT_TRUE(estop.done()) << "not applied: nothing for the allocator to latch";
}
// ----------------------------------------------------------- setpoint echo

msg::ControllerStatus setpointStatus(uint64_t epoch, uint32_t sequence, long long refusals,
                                     const std::string& field = "", const std::string& code = "",
                                     const std::string& reason = "") {
  msg::ControllerStatus st;
  st.setpoint_epoch(epoch);
  st.setpoint_sequence(sequence);
  st.refusals(refusals);
  st.refusal_field(field);
  st.refusal_code(code);
  st.refusal_reason(reason);
  return st;
}

service::Vec6 pose() {
  service::Vec6 eta;
  eta << 1.0, 2.0, 3.0, 0.0, 0.0, 0.5;
  return eta;
}

TEST(SetpointEcho, MakeSetpointCarriesThePoseSourceEpochAndSequence) {
  const msg::Setpoint sp = service::makeSetpoint(pose(), "station", 9, 4, std::nullopt);
  EXPECT_EQ(sp.source().to_string(), "station");
  EXPECT_EQ(sp.epoch(), 9u);
  EXPECT_EQ(sp.sequence_number(), 4u);
  EXPECT_DOUBLE_EQ(sp.eta_d()[0], 1.0);
  EXPECT_DOUBLE_EQ(sp.eta_d()[2], 3.0);
  EXPECT_DOUBLE_EQ(sp.eta_d()[5], 0.5);
}

TEST(SetpointEcho, EchoedWhenALaterStatusUsesThisEpochAndASequenceAtLeastOurs) {
  const std::optional<msg::ControllerStatus> before = setpointStatus(1, 0, 2);
  const msg::Setpoint sp = service::makeSetpoint(pose(), "station", 9, 4, before);
  {
    service::SetpointEcho e(sp, before);
    e.observe(setpointStatus(9, 3, 2));  // an older one of ours
    EXPECT_FALSE(e.echoed());
    e.observe(setpointStatus(8, 4, 2));  // another epoch
    EXPECT_FALSE(e.echoed());
    e.observe(setpointStatus(9, 4, 2));
    EXPECT_TRUE(e.echoed());
    EXPECT_FALSE(e.refused());
  }
  {
    service::SetpointEcho e(sp, before);
    e.observe(setpointStatus(9, 5, 2));  // a newer one of ours already replaced it
    EXPECT_TRUE(e.echoed());
  }
}

TEST(SetpointEcho, RefusedWhenTheRefusalCountRisesForAFieldOtherThanTheVehicleMode) {
  const std::optional<msg::ControllerStatus> before = setpointStatus(1, 0, 2);
  const msg::Setpoint sp = service::makeSetpoint(pose(), "station", 9, 4, before);
  service::SetpointEcho e(sp, before);
  e.observe(setpointStatus(1, 0, 2, "box", "out_of_box", "old refusal"));  // no rise
  EXPECT_FALSE(e.refused());
  e.observe(setpointStatus(1, 0, 3, "eta_d", "out_of_box", "z 3 is below the floor"));
  EXPECT_TRUE(e.refused());
  EXPECT_FALSE(e.echoed());
  EXPECT_EQ(e.refusal(), "out_of_box (eta_d): z 3 is below the floor");
}

TEST(SetpointEcho, ARefusalOfTheVehicleModeIsNotASetpointRefusal) {
  const std::optional<msg::ControllerStatus> before = setpointStatus(1, 0, 2);
  const msg::Setpoint sp = service::makeSetpoint(pose(), "station", 9, 4, before);
  service::SetpointEcho e(sp, before);
  e.observe(setpointStatus(1, 0, 3, "vehicle_mode", "not_armed", "arm first"));
  EXPECT_FALSE(e.refused());
  EXPECT_EQ(e.refusal(), "");
  e.observe(setpointStatus(9, 4, 3, "vehicle_mode", "not_armed", "arm first"));
  EXPECT_TRUE(e.echoed()) << "still waiting for the echo after a mode refusal";
}

TEST(SetpointEcho, WithoutAStatusBeforeSendingRefusalsCannotBeTold) {
  const msg::Setpoint sp = service::makeSetpoint(pose(), "station", 9, 4, std::nullopt);
  service::SetpointEcho e(sp, std::nullopt);
  e.observe(setpointStatus(1, 0, 100, "eta_d", "out_of_box", "far away"));
  EXPECT_FALSE(e.refused());
  e.observe(setpointStatus(9, 4, 101, "eta_d", "out_of_box", "far away"));
  EXPECT_TRUE(e.echoed());
  EXPECT_FALSE(e.refused());
}

TEST(SetpointEcho, ARepeatOfTheSetpointInUseIsNeverEchoedByTheSameStatus) {
  const std::optional<msg::ControllerStatus> before = setpointStatus(9, 4, 2);
  const msg::Setpoint sp = service::makeSetpoint(pose(), "station", 9, 4, before);
  service::SetpointEcho e(sp, before);
  e.observe(*before);
  EXPECT_FALSE(e.echoed());
  e.observe(setpointStatus(9, 6, 2));
  EXPECT_FALSE(e.echoed()) << "a repeat can only be refused";
  e.observe(setpointStatus(9, 4, 3, "sequence", "stale_sequence", "not newer than 4"));
  EXPECT_TRUE(e.refused());
  EXPECT_EQ(e.refusal(), "stale_sequence (sequence): not newer than 4");
}

// ------------------------------------------------------------ vehicle view

TEST(VehicleView, LinkIsNoDataThenOkThenLostAsTheNewestSampleAges) {
  service::VehicleView v;
  v.link_timeout_s = 1.5;
  const Clock::time_point t = Clock::now();
  EXPECT_STREQ(v.link(t), "no data");
  EXPECT_NE(service::snapshotJson(v, t).find("\"link\":\"no data\""), std::string::npos);
  v.add(msg::ControllerStatus{}, t);
  EXPECT_EQ(v.status_rx, 1);
  EXPECT_STREQ(v.link(t + 500ms), "ok");
  EXPECT_NEAR(v.linkAge(t + 500ms), 0.5, 1e-9);
  EXPECT_STREQ(v.link(t + 2s), "lost");
  EXPECT_NE(service::snapshotJson(v, t + 500ms).find("\"link\":\"ok\""), std::string::npos);
  EXPECT_NE(service::snapshotJson(v, t + 2s).find("\"link\":\"lost\""), std::string::npos);
}

TEST(VehicleView, AGapLongerThanTheLinkTimeoutCountsOneOutage) {
  service::VehicleView v;
  v.link_timeout_s = 1.5;
  const Clock::time_point t = Clock::now();
  v.add(msg::ControllerStatus{}, t);
  v.add(msg::ControllerStatus{}, t + 1s);  // within the timeout
  EXPECT_EQ(v.outages, 0);
  v.add(msg::ControllerStatus{}, t + 3s);  // a 2 s gap
  EXPECT_EQ(v.outages, 1);
  EXPECT_NEAR(v.longest_gap_s, 2.0, 1e-9);
  v.add(msg::ControllerStatus{}, t + 3500ms);
  EXPECT_EQ(v.outages, 1);
  EXPECT_STREQ(v.link(t + 3600ms), "ok");
}

TEST(VehicleView, KeepsOnlyTheNewestEvents) {
  service::VehicleView v;
  const Clock::time_point t = Clock::now();
  const size_t n = service::VehicleView::kMaxEvents + 10;
  for (size_t i = 0; i < n; ++i) {
    msg::Event e;
    e.kind("mode");
    e.detail("event " + std::to_string(i));
    e.step(static_cast<long long>(i));
    v.add(e, t + std::chrono::milliseconds(10 * i));
  }
  ASSERT_EQ(v.events.size(), service::VehicleView::kMaxEvents);
  EXPECT_EQ(v.events_rx, static_cast<long long>(n));
  EXPECT_EQ(v.events.front().detail().to_string(), "event 10");
  EXPECT_EQ(v.events.back().detail().to_string(), "event " + std::to_string(n - 1));
}

TEST(VehicleView, OnlyTheFullSnapshotHasTheEventsAndTheWallClock) {
  service::VehicleView v;
  const Clock::time_point t = Clock::now();
  msg::Event e;
  e.kind("mode");
  e.detail("armed by station");
  v.add(e, t);
  const std::string full = service::snapshotJson(v, t, true);
  const std::string brief = service::snapshotJson(v, t, false);
  EXPECT_NE(full.find("\"events\":"), std::string::npos) << full;
  EXPECT_NE(full.find("\"wall_ns\":"), std::string::npos) << full;
  EXPECT_NE(full.find("armed by station"), std::string::npos) << full;
  EXPECT_EQ(brief.find("\"events\""), std::string::npos) << brief;
  EXPECT_EQ(brief.find("\"wall_ns\""), std::string::npos) << brief;
}

// ------------------------------------------------------------ station file

class StationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* old = std::getenv("HOLDFAST_STATION_DIR");
    if (old != nullptr) old_ = old;
    std::string tmpl = (std::filesystem::temp_directory_path() / "holdfast-station-unit-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr) << std::strerror(errno);
    dir_ = tmpl;
    ASSERT_EQ(::setenv("HOLDFAST_STATION_DIR", dir_.c_str(), 1), 0);
  }
  void TearDown() override {
    if (old_) {
      ::setenv("HOLDFAST_STATION_DIR", old_->c_str(), 1);
    } else {
      ::unsetenv("HOLDFAST_STATION_DIR");
    }
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }

  static station::StationInfo info(long long pid, int domain) {
    station::StationInfo s;
    s.pid = pid;
    s.host = "127.0.0.1";
    s.port = 8080 + domain;
    s.token = "tok-" + std::to_string(domain) + "-abcdef";
    s.domain = domain;
    return s;
  }

  // A pid that is certainly not running: a child forked and reaped.
  static long long deadPid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    if (child < 0) return -1;
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
  }

  std::string dir_;
  std::optional<std::string> old_;
};

TEST_F(StationFile, WrittenThenFoundWithTheSamePidPortTokenAndDomain) {
  const station::StationInfo s = info(::getpid(), 42);
  station::writeStationFile(s);
  EXPECT_EQ(station::stationFile(42).rfind(dir_ + "/", 0), 0u) << station::stationFile(42);
  const auto found = station::findStation(42);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->pid, s.pid);
  EXPECT_EQ(found->host, s.host);
  EXPECT_EQ(found->port, s.port);
  EXPECT_EQ(found->token, s.token);
  EXPECT_EQ(found->domain, 42);
}

TEST_F(StationFile, IsReadableOnlyByItsOwner) {
  station::writeStationFile(info(::getpid(), 3));
  struct stat st {};
  ASSERT_EQ(::stat(station::stationFile(3).c_str(), &st), 0) << std::strerror(errno);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

TEST_F(StationFile, AnotherDomainHasNoStation) {
  station::writeStationFile(info(::getpid(), 3));
  EXPECT_FALSE(station::findStation(4).has_value());
  EXPECT_TRUE(station::findStation(3).has_value());
}

TEST_F(StationFile, AFileWhoseProcessIsGoneIsNoStation) {
  const long long pid = deadPid();
  ASSERT_GT(pid, 0);
  ASSERT_NE(::kill(static_cast<pid_t>(pid), 0), 0) << "pid " << pid << " was reused";
  station::writeStationFile(info(pid, 5));
  EXPECT_FALSE(station::findStation(5).has_value());
}

TEST_F(StationFile, RemovedByItsOwnPidOnly) {
  station::writeStationFile(info(::getpid(), 7));
  station::removeStationFile(7, ::getpid() + 1);  // another station's: left alone
  EXPECT_TRUE(station::findStation(7).has_value());
  station::removeStationFile(7, ::getpid());
  EXPECT_FALSE(station::findStation(7).has_value());
  EXPECT_FALSE(std::filesystem::exists(station::stationFile(7)));
}

}  // namespace
}  // namespace holdfast

// ------------------------------------------------------------- link types

#include "services/common/link_messages.h"

namespace {

TEST(LinkStatus, TheControllersLinkCopyCarriesWhatTheTopsideReadsBackUnchanged) {
  holdfast::msg::ControllerStatus s;
  s.step(1234);
  s.sim_time_s(24.68);
  s.law(1);
  s.status(2);
  s.vehicle_mode(3);
  s.failsafe_action(1);
  s.solve_time_ms(0.75);
  s.fallbacks(17);
  s.deadline_misses(4);
  s.eta_d({0.6, -0.4, 0.3, 0.0, 0.0, 0.3});
  s.target({1.0, 2.0, 3.0, 0.0, 0.0, -0.5});
  s.setpoint_sequence(9);
  s.setpoint_epoch(1797429185974665576ULL);
  s.setpoint_age_s(2.5);
  s.holding_last_setpoint(true);
  s.vehicle_mode_label("FAILSAFE(hold)");
  s.failsafes_active("link,leak");
  s.command_source("station");
  s.command_epoch(42);
  s.command_sequence(7);
  s.command_kind(2);
  s.command_applied(true);
  s.refusal_code("stale_sequence");
  s.refusal_field("sequence");
  s.refusal_reason("sequence 1 is not newer than 1 from this source");
  s.refusals(3);
  s.warm_start().assign(60, 1.0);  // stays on the vehicle
  const holdfast::msg::ControllerStatus back = holdfast::service::controllerStatusOf(holdfast::service::linkStatusOf(s));
  EXPECT_EQ(back.step(), 1234);
  EXPECT_DOUBLE_EQ(back.sim_time_s(), 24.68);
  EXPECT_EQ(back.law(), 1);
  EXPECT_EQ(back.status(), 2);
  EXPECT_EQ(back.vehicle_mode(), 3);
  EXPECT_EQ(back.failsafe_action(), 1);
  EXPECT_FLOAT_EQ(static_cast<float>(back.solve_time_ms()), 0.75f);
  EXPECT_EQ(back.fallbacks(), 17);
  EXPECT_EQ(back.deadline_misses(), 4);
  EXPECT_EQ(back.eta_d(), s.eta_d());  // doubles: the echo and the console compare them exactly
  EXPECT_EQ(back.target(), s.target());
  EXPECT_EQ(back.setpoint_sequence(), 9u);
  EXPECT_EQ(back.setpoint_epoch(), 1797429185974665576ULL);
  EXPECT_TRUE(back.holding_last_setpoint());
  EXPECT_EQ(back.vehicle_mode_label().to_string(), "FAILSAFE(hold)");
  EXPECT_EQ(back.failsafes_active().to_string(), "link,leak");
  EXPECT_EQ(back.command_source().to_string(), "station");
  EXPECT_EQ(back.command_epoch(), 42u);
  EXPECT_EQ(back.command_sequence(), 7u);
  EXPECT_EQ(back.command_kind(), 2);
  EXPECT_TRUE(back.command_applied());
  EXPECT_EQ(back.refusal_code().to_string(), "stale_sequence");
  EXPECT_EQ(back.refusal_field().to_string(), "sequence");
  EXPECT_EQ(back.refusal_reason().to_string(), "sequence 1 is not newer than 1 from this source");
  EXPECT_EQ(back.refusals(), 3);
  EXPECT_TRUE(back.warm_start().empty());
}

TEST(LinkStatus, TheAllocatorsLinkCopyKeepsThrustSaturationFailuresAndTheEstopLatch) {
  holdfast::msg::AllocatorStatus s;
  s.step(77);
  s.thruster_count(6);
  for (size_t i = 0; i < 6; ++i) {
    s.thrust()[i] = 1.5 * static_cast<double>(i) - 3.0;
    s.healthy()[i] = i != 2;
    s.saturated()[i] = i == 5;
  }
  s.vehicle_mode(2);
  s.estop_latched(true);
  s.rank(5);
  s.timeouts(1);
  s.lost_dof("sway");
  const holdfast::msg::LinkAllocatorStatus l = holdfast::service::linkStatusOf(s);
  EXPECT_EQ(l.thrust().size(), 6u);
  EXPECT_EQ(l.failed_mask(), 1u << 2);
  EXPECT_EQ(l.saturated_mask(), 1u << 5);
  const holdfast::msg::AllocatorStatus back = holdfast::service::allocatorStatusOf(l);
  EXPECT_EQ(back.step(), 77);
  EXPECT_EQ(back.thruster_count(), 6);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_FLOAT_EQ(static_cast<float>(back.thrust()[i]), static_cast<float>(s.thrust()[i])) << i;
    EXPECT_EQ(back.healthy()[i], s.healthy()[i]) << i;
    EXPECT_EQ(back.saturated()[i], s.saturated()[i]) << i;
  }
  EXPECT_EQ(back.vehicle_mode(), 2);
  EXPECT_TRUE(back.estop_latched());
  EXPECT_EQ(back.rank(), 5);
  EXPECT_EQ(back.timeouts(), 1);
  EXPECT_EQ(back.lost_dof().to_string(), "sway");
}

TEST(LinkStatus, ALinkSampleClaimingMoreThrustersThanItCarriesIsCutToWhatItHas) {
  holdfast::msg::LinkAllocatorStatus l;
  l.thruster_count(16);
  l.thrust({1.0f, 2.0f});
  const holdfast::msg::AllocatorStatus back = holdfast::service::allocatorStatusOf(l);
  EXPECT_EQ(back.thruster_count(), 2);
}

}  // namespace
