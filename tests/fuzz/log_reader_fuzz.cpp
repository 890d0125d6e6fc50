// The log read path of `holdfast log info|export|plot` and replay, on any
// bytes: the bounds-checked reader, the log's schema and run metadata,
// Protobuf decoding and IDL conversion, step assembly, the per-step records,
// their metrics and CSV, and the generic decoder of `log export`.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <ostream>
#include <streambuf>
#include <string>

#include "common/sim/metrics.h"
#include "common/sim/report.h"
#include "common/telemetry/log_reader.h"
#include "common/telemetry/schema.h"
#include "services/cli/log_data.h"
#include "tests/fuzz/target.h"

namespace {

// Counts what is written and keeps none of it.
class NullBuffer : public std::streambuf {
 protected:
  int_type overflow(int_type ch) override { return traits_type::not_eof(ch); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

// The reader reads files: each input is written to one, in a directory of
// this process's own that goes when the process ends.
struct InputFile {
  InputFile() {
    dir = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
    dir.append("/holdfast-fuzz-").append(std::to_string(::getpid()));  // (GCC 12 -Wrestrict misreads operator+ here)
    std::filesystem::create_directories(dir);
    path = dir + "/input.lcm";
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string dir, path;
};

const std::string& inputPath() {
  static const InputFile file;
  return file.path;
}

}  // namespace

HOLDFAST_FUZZ_TARGET(log_reader) {
  holdfast::telemetry::quietProtobufLogs();
  const std::string& path = inputPath();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) return 0;
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  holdfast::cli::LogData d = holdfast::cli::readLog(path);
  (void)holdfast::cli::describeReports(d);
  holdfast::model::State fin;
  bool have_final = false;
  const auto recs = d.steps->records(-1, holdfast::model::Vec6::Zero(), true, &fin, &have_final);
  const double dt = recs.size() > 1 ? recs[1].t - recs[0].t : 0.02;
  (void)holdfast::sim::computeMetrics(recs, fin, dt, holdfast::sim::Tolerances{}, 0.0);
  NullBuffer null;
  std::ostream out(&null);
  std::vector<std::string> names;
  for (int i = 0; i < d.thrusters; ++i) names.push_back(std::string("T").append(std::to_string(i)));
  holdfast::sim::writeCsv(out, recs, names);
  // `log export`: every event through the generic decoder, with the log's schema.
  holdfast::telemetry::Decoder decoder;
  holdfast::telemetry::LogReader r(path);
  holdfast::telemetry::LogEvent ev;
  std::string why;
  while (r.next(&ev)) {
    if (ev.channel == holdfast::telemetry::kSchemaChannel) {
      if (!decoder.fromLog()) decoder.useSchema(ev.data, &why);
      continue;
    }
    (void)decoder.decode(ev.channel, ev.data);
  }
  return 0;
}
