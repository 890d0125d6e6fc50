// The log format: every IDL field survives IDL -> Protobuf -> IDL, files are
// LCM event logs liblcm itself reads, they rotate, and the reader reports
// damage (torn tail, overwritten bytes, not a log, empty) instead of failing.
#include <gtest/gtest.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/message_differencer.h>
#include <lcm/eventlog.h>

#include <sys/stat.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/telemetry/log_reader.h"
#include "common/telemetry/log_writer.h"
#include "common/telemetry/schema.h"
#include "idl/telemetry_convert.h"
#include "services/cli/log_data.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace holdfast::telemetry {
namespace {

namespace pb = google::protobuf;

// The fields of `struct name` in idl/<name>.idl, counted by this test's own
// reading of the file (not by the generator).
int idlFieldCount(const std::string& name) {
  std::ifstream in(std::string(HOLDFAST_SOURCE_DIR) + "/idl/" + name + ".idl");
  EXPECT_TRUE(in.good()) << name;
  std::string line;
  bool inside = false;
  int fields = 0;
  while (std::getline(in, line)) {
    const std::string code = line.substr(0, line.find("//"));
    if (code.find("struct " + name) != std::string::npos) {
      inside = true;
      continue;
    }
    if (!inside) continue;
    if (code.find("};") != std::string::npos) break;
    if (code.find(';') != std::string::npos) ++fields;
  }
  return fields;
}

// Distinct, non-default values in every field, repeated fields at the length
// the IDL type gives them (arrays: the length toProto writes; sequences: 3).
void fill(pb::Message* m, const pb::Message& shape) {
  const pb::Descriptor* d = m->GetDescriptor();
  const pb::Reflection* r = m->GetReflection();
  const pb::Reflection* rs = shape.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const int v = 3 + 7 * i;  // distinct per field
    if (f->is_repeated()) {
      const int len = rs->FieldSize(shape, f) > 0 ? rs->FieldSize(shape, f) : 3;
      for (int j = 0; j < len; ++j) {
        switch (f->cpp_type()) {
          case pb::FieldDescriptor::CPPTYPE_DOUBLE: r->AddDouble(m, f, v + 0.25 * j + 0.125); break;
          case pb::FieldDescriptor::CPPTYPE_FLOAT: r->AddFloat(m, f, static_cast<float>(v + 0.5 * j)); break;
          case pb::FieldDescriptor::CPPTYPE_BOOL: r->AddBool(m, f, j % 2 == 0); break;
          case pb::FieldDescriptor::CPPTYPE_INT32: r->AddInt32(m, f, -(v + j)); break;
          case pb::FieldDescriptor::CPPTYPE_INT64: r->AddInt64(m, f, -(v + j) * 1000000007LL); break;
          case pb::FieldDescriptor::CPPTYPE_UINT32: r->AddUInt32(m, f, static_cast<uint32_t>((v + j) % 200 + 1)); break;
          case pb::FieldDescriptor::CPPTYPE_UINT64: r->AddUInt64(m, f, static_cast<uint64_t>(v + j) * 1000000007ULL); break;
          default: ADD_FAILURE() << "unexpected repeated type of " << f->full_name();
        }
      }
      continue;
    }
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_DOUBLE: r->SetDouble(m, f, v + 0.0625); break;
      case pb::FieldDescriptor::CPPTYPE_FLOAT: r->SetFloat(m, f, static_cast<float>(v) + 0.5f); break;
      case pb::FieldDescriptor::CPPTYPE_BOOL: r->SetBool(m, f, true); break;
      case pb::FieldDescriptor::CPPTYPE_INT32: r->SetInt32(m, f, -v); break;
      case pb::FieldDescriptor::CPPTYPE_INT64: r->SetInt64(m, f, -v * 1000000007LL); break;
      // octet fields are uint32 on the Protobuf side: keep them in 1..200
      case pb::FieldDescriptor::CPPTYPE_UINT32: r->SetUInt32(m, f, static_cast<uint32_t>(v % 200 + 1)); break;
      case pb::FieldDescriptor::CPPTYPE_UINT64: r->SetUInt64(m, f, static_cast<uint64_t>(v) * 1000000007ULL); break;
      case pb::FieldDescriptor::CPPTYPE_STRING: r->SetString(m, f, "field " + std::to_string(v)); break;
      default: ADD_FAILURE() << "unexpected type of " << f->full_name();
    }
  }
}

template <typename Idl, typename Proto>
void roundTrip(const std::string& name, int generated_count) {
  SCOPED_TRACE(name);
  EXPECT_EQ(idlFieldCount(name), Proto::descriptor()->field_count()) << "the .proto must have every IDL field";
  EXPECT_EQ(generated_count, idlFieldCount(name));
  Proto shape;
  toProto(Idl{}, &shape);
  Proto original;
  fill(&original, shape);
  Idl idl;
  ASSERT_TRUE(fromProto(original, &idl));
  Proto back;
  toProto(idl, &back);
  std::string diff;
  pb::util::MessageDifferencer differ;
  differ.ReportDifferencesToString(&diff);
  EXPECT_TRUE(differ.Compare(original, back)) << diff;
  // And through the wire format the log stores.
  Proto parsed;
  ASSERT_TRUE(parsed.ParseFromString(back.SerializeAsString()));
  EXPECT_TRUE(pb::util::MessageDifferencer::Equals(original, parsed));
}

TEST(LogFormat, EveryIdlFieldSurvivesTheRoundTrip) {
  roundTrip<msg::VehicleState, VehicleState>("VehicleState", kVehicleStateFields);
  roundTrip<msg::Disturbance, Disturbance>("Disturbance", kDisturbanceFields);
  roundTrip<msg::Setpoint, Setpoint>("Setpoint", kSetpointFields);
  roundTrip<msg::ThrustCommand, ThrustCommand>("ThrustCommand", kThrustCommandFields);
  roundTrip<msg::ActuatorCommand, ActuatorCommand>("ActuatorCommand", kActuatorCommandFields);
  roundTrip<msg::ControllerStatus, ControllerStatus>("ControllerStatus", kControllerStatusFields);
  roundTrip<msg::AllocatorStatus, AllocatorStatus>("AllocatorStatus", kAllocatorStatusFields);
}

TEST(LogFormat, EveryIdlFileIsATelemetryChannel) {
  int idl_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(HOLDFAST_SOURCE_DIR) + "/idl")) {
    if (e.path().extension() == ".idl") ++idl_files;
  }
  std::set<std::string> types;
  for (const auto& [channel, type] : channelTypes()) {
    if (channel.rfind("rt/holdfast/", 0) == 0) types.insert(type);  // the DDS topics (not holdfast.run, .logger)
  }
  EXPECT_EQ(static_cast<int>(types.size()), idl_files);
}

TEST(LogFormat, WrongArrayLengthIsRefused) {
  VehicleState p;
  toProto(msg::VehicleState{}, &p);
  p.add_eta(1.0);  // 7 entries for double eta[6]
  msg::VehicleState m;
  EXPECT_FALSE(fromProto(p, &m));
}

RunInfo testRun() {
  RunInfo r;
  r.set_run_id("test-run");
  r.set_version("test");
  r.set_profile("sasuv6");
  r.set_scenario("nominal");
  r.set_seed(7);
  return r;
}

std::string payload(int i) {
  VehicleState s;
  s.set_step(i);
  s.set_sim_time_s(0.02 * i);
  for (int j = 0; j < 6; ++j) {
    s.add_eta(i + 0.1 * j);
    s.add_nu(-i - 0.1 * j);
  }
  return s.SerializeAsString();
}

// A log of `events` vehicle states after the schema and run events.
std::string writeLog(const holdfast::testing::TempDir& dir, int events, const std::string& name = "t.lcm") {
  const std::string path = dir.file(name);
  LogWriter w(path, 0, testRun());
  for (int i = 0; i < events; ++i) EXPECT_TRUE(w.write("rt/holdfast/vehicle_state", 1000000 + 20000LL * i, payload(i)));
  w.close();
  return path;
}

std::vector<LogEvent> readAll(const std::string& path, ReadReport* report) {
  LogReader r(path);
  std::vector<LogEvent> out;
  LogEvent e;
  while (r.next(&e)) out.push_back(e);
  *report = r.report();
  return out;
}

using holdfast::testing::slurp;
using holdfast::testing::spit;

TEST(LogFile, StartsWithSchemaAndRunAndReadsBackExactly) {
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 50);
  ReadReport rep;
  const auto ev = readAll(path, &rep);
  ASSERT_EQ(ev.size(), 52u);
  EXPECT_EQ(ev[0].channel, kSchemaChannel);
  EXPECT_EQ(ev[1].channel, kRunChannel);
  RunInfo run;
  ASSERT_TRUE(run.ParseFromString(ev[1].data));
  EXPECT_EQ(run.run_id(), "test-run");
  EXPECT_EQ(run.channel_types().at("rt/holdfast/vehicle_state"), "holdfast.telemetry.VehicleState");
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(ev[2 + i].channel, "rt/holdfast/vehicle_state");
    EXPECT_EQ(ev[2 + i].timestamp_us, 1000000 + 20000LL * i);
    EXPECT_EQ(ev[2 + i].data, payload(i));
  }
  EXPECT_FALSE(rep.torn_tail);
  EXPECT_EQ(rep.bytes_skipped, 0u);
  // The log decodes with its own schema.
  Decoder dec;
  std::string why;
  ASSERT_TRUE(dec.useSchema(ev[0].data, &why)) << why;
  dec.setChannelTypes({run.channel_types().begin(), run.channel_types().end()});
  const auto m = dec.decode(ev[10].channel, ev[10].data);
  ASSERT_NE(m, nullptr);
  EXPECT_NE(m->DebugString().find("step: 8"), std::string::npos) << m->DebugString();
}

TEST(LogFile, LiblcmsOwnReaderReadsIt) {
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 30);
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  ASSERT_NE(log, nullptr);
  int n = 0;
  std::vector<std::string> channels;
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    channels.emplace_back(e->channel, static_cast<size_t>(e->channellen));
    if (n >= 2) {
      EXPECT_EQ(std::string(static_cast<char*>(e->data), static_cast<size_t>(e->datalen)), payload(n - 2));
    }
    lcm_eventlog_free_event(e);
    ++n;
  }
  lcm_eventlog_destroy(log);
  EXPECT_EQ(n, 32);
  EXPECT_EQ(channels.front(), kSchemaChannel);
  EXPECT_EQ(channels.back(), "rt/holdfast/vehicle_state");
}

TEST(LogFile, RotatesAndEveryFileDescribesItself) {
  holdfast::testing::TempDir dir;
  const std::string path = dir.file("r.lcm");
  LogWriter w(path, 16 * 1024, testRun());
  for (int i = 0; i < 2000; ++i) w.write("rt/holdfast/vehicle_state", 1000 + i, payload(i));
  w.close();
  ASSERT_GE(w.files().size(), 4u);
  EXPECT_EQ(cli::logFiles(path), w.files());
  long long states = 0;
  for (size_t f = 0; f < w.files().size(); ++f) {
    ReadReport rep;
    const auto ev = readAll(w.files()[f], &rep);
    ASSERT_GE(ev.size(), 2u);
    EXPECT_EQ(ev[0].channel, kSchemaChannel);
    RunInfo run;
    ASSERT_TRUE(run.ParseFromString(ev[1].data));
    EXPECT_EQ(run.file_index(), static_cast<int>(f));
    EXPECT_LE(std::filesystem::file_size(w.files()[f]), 16 * 1024u + 4096u);
    for (const auto& e : ev) states += e.channel == "rt/holdfast/vehicle_state";
  }
  EXPECT_EQ(states, 2000);
  const cli::LogData d = cli::readLog(path);
  EXPECT_EQ(d.steps->states().size(), 2000u);
}

// readLog parses every event of a type into the same protobuf message
// (issue #14): a status without a warm start after one with 30 values must
// come out without one, and a read that leaves the sensors out counts the
// same events and keeps the same steps.
TEST(LogFile, ReusedParsersDoNotCarryFieldsOverAndSensorsCanBeLeftOut) {
  holdfast::testing::TempDir dir;
  const std::string path = dir.file("s.lcm");
  LogWriter w(path, 0, testRun());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(w.write("rt/holdfast/vehicle_state", 1000000 + 20000LL * i, payload(i)));
    holdfast::msg::ControllerStatus m;  // toProto: every array at its IDL length
    m.step(i);
    if (i == 0) {
      for (int j = 0; j < 30; ++j) m.warm_start().push_back(0.5 * j);
    }
    ControllerStatus st;
    toProto(m, &st);
    ASSERT_TRUE(w.write("rt/holdfast/controller_status", 1000001 + 20000LL * i, st.SerializeAsString()));
    holdfast::msg::Imu mi;
    mi.step(i);
    Imu imu;
    toProto(mi, &imu);
    ASSERT_TRUE(w.write("rt/holdfast/imu", 1000002 + 20000LL * i, imu.SerializeAsString()));
  }
  w.close();
  const cli::LogData all = cli::readLog(path);
  cli::ReadOptions no_sensors;
  no_sensors.sensors = false;
  const cli::LogData some = cli::readLog(path, no_sensors);
  for (const cli::LogData* d : {&all, &some}) {
    ASSERT_EQ(d->steps->statuses().size(), 3u);
    EXPECT_EQ(d->steps->statuses().at(0).warm_start().size(), 30u);
    EXPECT_EQ(d->steps->statuses().at(0).warm_start()[29], 14.5);
    EXPECT_TRUE(d->steps->statuses().at(1).warm_start().empty());
    EXPECT_TRUE(d->steps->statuses().at(2).warm_start().empty());
    EXPECT_EQ(d->steps->states().size(), 3u);
    EXPECT_EQ(d->channels.at("rt/holdfast/imu").events, 3);
    EXPECT_EQ(d->undecodable, 0);
  }
  EXPECT_EQ(all.events, some.events);
  EXPECT_EQ(all.sensors.size(), 3u);
  EXPECT_TRUE(some.sensors.empty());
}

// A step recorded twice on a channel keeps its later sample, whether the
// read keeps the whole messages or only what the controller's replay reads
// of them (ReadOptions::controller_only, issue #14); a schema left unchecked
// is counted, not decoded.
TEST(LogFile, TheControllersReadKeepsTheLaterSampleOfAStepAsTheWholeReadDoes) {
  holdfast::testing::TempDir dir;
  const std::string path = dir.file("twice.lcm");
  LogWriter w(path, 0, testRun());
  const auto command = [&](long long step, double thrust, int64_t t) {
    holdfast::msg::ThrustCommand m;
    m.step(step);
    m.thruster_count(6);
    m.thrust()[0] = thrust;
    ThrustCommand p;
    toProto(m, &p);
    ASSERT_TRUE(w.write("rt/holdfast/thrust_command", t, p.SerializeAsString()));
  };
  command(0, 1.0, 1000000);
  command(1, 2.0, 1020000);
  command(1, 3.0, 1020001);  // step 1 again: this one counts
  command(2, 4.0, 1040000);
  w.close();
  const cli::LogData whole = cli::readLog(path);
  cli::ReadOptions o;
  o.controller_only = true;
  o.check_schema = false;
  const cli::LogData slim = cli::readLog(path, o);
  ASSERT_EQ(whole.steps->commands().size(), 3u);
  EXPECT_EQ(whole.steps->commands().at(1).thrust()[0], 3.0);
  ASSERT_EQ(slim.controller.commands.size(), 3u);
  EXPECT_EQ(slim.controller.commands.at(1).thrust[0], 3.0);
  EXPECT_EQ(cli::ControllerLog::of(*whole.steps).commands.at(1).thrust, slim.controller.commands.at(1).thrust);
  EXPECT_TRUE(slim.steps->commands().empty());
  EXPECT_EQ(slim.thrusters, 6);
  EXPECT_EQ(slim.events, whole.events);
  EXPECT_EQ(slim.undecodable, 0);
  EXPECT_TRUE(whole.have_schema);
  EXPECT_FALSE(slim.have_schema);
  EXPECT_EQ(slim.channels.at("holdfast.schema").events, 1);
}

// The heap that a decoded log fills is advised into transparent huge pages
// (issue #14: first-touch faults of 4 KiB pages were half of reading the
// default job's 60 s log). The advice shows in /proc/self/smaps as the
// "hg" flag of the heap's mappings, whatever the system's THP mode.
TEST(LogFile, ReadingALogAdvisesItsHeapIntoHugePages) {
  if (!std::filesystem::exists("/sys/kernel/mm/transparent_hugepage/enabled")) {
    GTEST_SKIP() << "NoTransparentHugePages: this kernel has no /sys/kernel/mm/transparent_hugepage";
  }
  const auto advisedHeap = [] {
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool heap = false, advised = false;
    while (std::getline(smaps, line)) {
      if (line.find(" [heap]") != std::string::npos) heap = true;
      else if (!line.empty() && std::isxdigit(static_cast<unsigned char>(line[0])) && line.find('-') < 17) heap = false;
      if (heap && line.rfind("VmFlags:", 0) == 0 && (line + " ").find(" hg ") != std::string::npos) advised = true;
    }
    return advised;
  };
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 25000);  // 4 MB: the heap grows by twice that
  ASSERT_GT(std::filesystem::file_size(path), 3u << 20);
  cli::ReadOptions no_sensors;
  no_sensors.sensors = false;
  const cli::LogData d = cli::readLog(path, no_sensors);
  EXPECT_EQ(d.steps->states().size(), 25000u);
  EXPECT_TRUE(advisedHeap()) << "no mapping of the heap carries the huge-page advice (VmFlags hg) after reading a 4 MB log";
}

TEST(LogDamage, TruncatedFileHasATornTailAndKeepsWhatCameBefore) {
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 40);
  const std::string bytes = slurp(path);
  spit(path, bytes.substr(0, bytes.size() - 10));
  ReadReport rep;
  const auto ev = readAll(path, &rep);
  EXPECT_EQ(ev.size(), 41u);  // the last state is cut short
  EXPECT_TRUE(rep.torn_tail);
  EXPECT_GT(rep.torn_bytes, 0u);
  EXPECT_NE(rep.summary().find("torn"), std::string::npos) << rep.summary();
}

TEST(LogDamage, OverwrittenBytesInTheMiddleAreSkippedAndReadingResumes) {
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 100);
  std::string bytes = slurp(path);
  const size_t mid = bytes.size() / 2;
  for (size_t i = mid; i < mid + 300; ++i) bytes[i] = static_cast<char>(0xA5);
  spit(path, bytes);
  ReadReport rep;
  const auto ev = readAll(path, &rep);
  EXPECT_GT(rep.bytes_skipped, 0u);
  EXPECT_GE(rep.resyncs, 1u);
  EXPECT_FALSE(rep.problems.empty());
  EXPECT_GE(ev.size(), 90u);   // at most the events the 300 bytes touched (about 4) are lost
  EXPECT_LT(ev.size(), 102u);
  EXPECT_EQ(ev.back().data, payload(99));  // reading went on to the end
}

TEST(LogDamage, AHugeLengthFieldIsNotAllocated) {
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 10);
  std::string bytes = slurp(path);
  // The data length of the third event (after schema and run): 0x7fffffff.
  size_t pos = 0;
  for (int e = 0; e < 3; ++e) pos = bytes.find("\xED\xA1\xDA\x01", e == 0 ? 0 : pos + 4);
  ASSERT_NE(pos, std::string::npos);
  bytes.replace(pos + 24, 4, "\x7f\xff\xff\xff");
  spit(path, bytes);
  ReadReport rep;
  const auto ev = readAll(path, &rep);
  EXPECT_EQ(ev.size(), 11u);  // that one event is lost, the rest is read
  EXPECT_GE(rep.resyncs, 1u);
}

// Issue #16: damage made of repeated sync words cost a re-read of a 64 KiB
// window per sync word (10 MB of it took 26 s). The reader now reads each
// byte about once, whatever the damage: counted, not timed.
TEST(LogDamage, TenMegabytesOfSyncWordsAreReadOnceNotOnceAWindowPerWord) {
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 50);
  std::string bytes = slurp(path);
  const size_t mid = bytes.find("\xED\xA1\xDA\x01", bytes.size() / 2);
  ASSERT_NE(mid, std::string::npos);
  std::string damage;
  for (int i = 0; i < (10 << 20) / 4; ++i) damage += "\xED\xA1\xDA\x01";
  bytes.insert(mid, damage);
  spit(path, bytes);
  ReadReport rep;
  const auto ev = readAll(path, &rep);
  EXPECT_EQ(ev.size(), 52u);  // schema, run and every state: the damage sits between two events
  EXPECT_EQ(rep.bytes_skipped, damage.size());
  EXPECT_LE(rep.bytes_read, 2 * rep.bytes_total) << rep.summary();
}

// A FIFO (or a device) is refused at once instead of blocking the command forever.
TEST(LogDamage, AFifoIsRefusedNotWaitedOn) {
  holdfast::testing::TempDir dir;
  const std::string fifo = dir.file("fifo.lcm");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    LogReader r(fifo);
    FAIL() << "a FIFO was opened as a log";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("fifo.lcm': it is a FIFO, not a log file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LogReader("/dev/null"), std::runtime_error);
}

TEST(LogDamage, NotALogAndEmptyFileReadNothingAndSaySo) {
  holdfast::testing::TempDir dir;
  const std::string text = dir.write("notes.txt", std::string(5000, 'x'));
  ReadReport rep;
  EXPECT_TRUE(readAll(text, &rep).empty());
  EXPECT_FALSE(rep.readable());
  EXPECT_EQ(rep.bytes_skipped, 5000u);
  const std::string empty = dir.write("empty.lcm", "");
  EXPECT_TRUE(readAll(empty, &rep).empty());
  EXPECT_FALSE(rep.readable());
  EXPECT_EQ(rep.bytes_total, 0u);
  EXPECT_THROW(LogReader(dir.file("missing.lcm")), std::runtime_error);
}

TEST(LogDamage, WithoutItsSchemaALogStillListsChannelsAndDecodes) {
  holdfast::testing::TempDir dir;
  const std::string path = writeLog(dir, 20);
  std::string bytes = slurp(path);
  // Cut the schema event out: the file starts at the run event.
  const size_t second = bytes.find("\xED\xA1\xDA\x01", 4);
  spit(path, bytes.substr(second));
  const cli::LogData d = cli::readLog(path);
  EXPECT_FALSE(d.have_schema);
  EXPECT_EQ(d.channels.at("rt/holdfast/vehicle_state").events, 20);
  EXPECT_EQ(d.channels.at("rt/holdfast/vehicle_state").undecodable, 0);
  EXPECT_EQ(d.steps->states().size(), 20u);
  // An unknown schema (garbage in its place) is reported, not fatal.
  spit(path, bytes);
  LogWriter w(dir.file("u.lcm"), 0, testRun());
  w.write(kSchemaChannel, 5, "not a FileDescriptorSet \x01\x02\x03");
  w.write("rt/holdfast/unknown_topic", 6, "abc");
  w.write("rt/holdfast/vehicle_state", 7, payload(1));
  w.close();
  const cli::LogData u = cli::readLog(dir.file("u.lcm"));
  EXPECT_EQ(u.channels.at("rt/holdfast/unknown_topic").events, 1);
  EXPECT_EQ(u.channels.at("rt/holdfast/vehicle_state").undecodable, 0);
  EXPECT_FALSE(u.schema_problem.empty());
}

}  // namespace
}  // namespace holdfast::telemetry
