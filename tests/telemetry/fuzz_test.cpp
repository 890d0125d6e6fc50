// Random mutations of a valid Holdfast log through the whole read path
// (bounds-checked reader, schema, run metadata, Protobuf decoding, IDL
// conversion, step assembly, the generic decoder): no crash, no hang, and
// every byte is accounted for (read, skipped or torn).
//
// HOLDFAST_FUZZ_CASES (default 10000) and HOLDFAST_FUZZ_SEED change the run:
//   HOLDFAST_FUZZ_CASES=1000000 build/bin/holdfast_fuzz_test
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>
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

long long envOr(const char* name, long long fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoll(v) : fallback;
}

// A small but complete log: schema, run (with a real configuration), and a
// few steps of every topic.
std::string seedLog(const holdfast::testing::TempDir& dir) {
  RunInfo run;
  run.set_run_id("fuzz");
  run.set_config_text(holdfast::testing::slurp(std::string(HOLDFAST_SOURCE_DIR) + "/deploy/config/sasuv6.pbtxt"));
  const std::string path = dir.file("seed.lcm");
  LogWriter w(path, 0, run);
  for (int k = 0; k < 6; ++k) {
    msg::VehicleState s;
    s.step(k);
    s.eta()[0] = k;
    VehicleState ps;
    toProto(s, &ps);
    w.write("rt/holdfast/vehicle_state", 100 + k, ps.SerializeAsString());
    msg::ThrustCommand c;
    c.step(k);
    c.thruster_count(6);
    ThrustCommand pc;
    toProto(c, &pc);
    w.write("rt/holdfast/thrust_command", 101 + k, pc.SerializeAsString());
    msg::ControllerStatus st;
    st.step(k);
    st.warm_start().assign(30, 1.0);
    ControllerStatus pst;
    toProto(st, &pst);
    w.write("rt/holdfast/controller_status", 102 + k, pst.SerializeAsString());
    msg::ActuatorCommand a;
    a.step(k);
    ActuatorCommand pa;
    toProto(a, &pa);
    w.write("rt/holdfast/actuator_command", 103 + k, pa.SerializeAsString());
  }
  LoggerStats stats;
  stats.set_reason("close");
  w.writeStats(stats, 200);
  w.close();
  return holdfast::testing::slurp(path);
}

std::string mutate(std::string b, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> kind(0, 7);
  const auto at = [&](size_t n) { return n == 0 ? size_t{0} : std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  const int rounds = 1 + static_cast<int>(rng() % 4);
  for (int r = 0; r < rounds && !b.empty(); ++r) {
    switch (kind(rng)) {
      case 0:  // flip bits
        for (int i = 0; i < 1 + static_cast<int>(rng() % 8); ++i) b[at(b.size())] ^= static_cast<char>(1 << (rng() % 8));
        break;
      case 1:  // random bytes
        for (int i = 0; i < 1 + static_cast<int>(rng() % 64); ++i) b[at(b.size())] = static_cast<char>(rng());
        break;
      case 2:  // truncate
        b.resize(at(b.size()));
        break;
      case 3: {  // a length field (channel or data) set to an extreme value
        const size_t sync = b.find("\xED\xA1\xDA\x01", at(b.size()));
        if (sync != std::string::npos && sync + 28 <= b.size()) {
          static const char* extremes[] = {"\x7f\xff\xff\xff", "\xff\xff\xff\xff", "\x00\x00\x00\x00", "\x80\x00\x00\x00",
                                           "\x00\x10\x00\x00"};
          b.replace(sync + ((rng() % 2) ? 20 : 24), 4, extremes[rng() % 5], 4);
        }
        break;
      }
      case 4: {  // duplicate a chunk
        const size_t from = at(b.size()), len = std::min<size_t>(b.size() - from, rng() % 512);
        b.insert(at(b.size()), b.substr(from, len));
        break;
      }
      case 5: {  // delete a chunk
        const size_t from = at(b.size());
        b.erase(from, std::min<size_t>(b.size() - from, rng() % 256));
        break;
      }
      case 6:  // insert a sync word at a random place
        b.insert(at(b.size()), "\xED\xA1\xDA\x01");
        break;
      default: {  // zero a run of bytes
        const size_t from = at(b.size());
        for (size_t i = from; i < std::min(b.size(), from + rng() % 128); ++i) b[i] = 0;
        break;
      }
    }
  }
  return b;
}

TEST(LogFuzz, RandomMutationsNeverCrashTheReaderOrTheDecoder) {
  quietProtobufLogs();  // thousands of "invalid UTF-8" and "invalid descriptor" lines otherwise
  const long long cases = envOr("HOLDFAST_FUZZ_CASES", 10000);
  const uint64_t seed = static_cast<uint64_t>(envOr("HOLDFAST_FUZZ_SEED", 20261212));
  holdfast::testing::TempDir dir;
  const std::string valid = seedLog(dir);
  std::mt19937_64 rng(seed);
  const std::string path = dir.file("mutant.lcm");
  long long fully_lost = 0, damaged_reported = 0;
  for (long long c = 0; c < cases; ++c) {
    const std::string bytes = mutate(valid, rng);
    holdfast::testing::spit(path, bytes);
    // The raw reader: every byte is read, skipped or in the torn tail.
    LogReader r(path);
    LogEvent e;
    uint64_t in_events = 0, events = 0;
    Decoder dec;
    std::string why;
    while (r.next(&e)) {
      ++events;
      in_events += 28 + e.channel.size() + e.data.size();
      if (e.channel == kSchemaChannel) dec.useSchema(e.data, &why);
      (void)dec.decode(e.channel, e.data);
    }
    const ReadReport& rep = r.report();
    ASSERT_EQ(rep.events, events) << "case " << c;
    ASSERT_EQ(in_events + rep.bytes_skipped + rep.torn_bytes, rep.bytes_total) << "case " << c << ": " << rep.summary();
    if (!rep.readable()) ++fully_lost;
    if (rep.bytes_skipped > 0 || rep.torn_tail) ++damaged_reported;
    // The whole path the CLI takes (config text, IDL conversion, steps).
    const cli::LogData d = cli::readLog(path);
    ASSERT_EQ(d.events, static_cast<long long>(events)) << "case " << c;
  }
  std::printf("fuzz: %lld cases (seed %llu), %lld reported damage, %lld had nothing readable\n", cases,
              static_cast<unsigned long long>(seed), damaged_reported, fully_lost);
  EXPECT_GT(damaged_reported, cases / 2);  // the mutations do damage
}

}  // namespace
}  // namespace holdfast::telemetry
