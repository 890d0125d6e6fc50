// holdfast log info | export | plot LOG
#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "common/config/loader.h"
#include "common/config/setup.h"
#include "common/sim/report.h"
#include "common/util/format.h"
#include "common/util/json.h"
#include "common/util/output_file.h"
#include "services/cli/commands.h"
#include "services/cli/log_data.h"
#include "services/cli/run_common.h"

namespace holdfast::cli {

namespace pb = google::protobuf;

namespace {

// File names for the channels' CSVs: '/' becomes '_'. Two channels whose
// names map to the same file ("a/b" and "a_b"), or one that would be
// steps.csv, get a numbered name instead of overwriting each other (issue
// #16), and the export says so.
class CsvNames {
 public:
  std::string fileFor(const std::string& channel) {
    std::string stem = channel;
    for (char& ch : stem) {
      if (ch == '/') ch = '_';
    }
    std::string name = stem + ".csv";
    for (int k = 2; !used_.insert(name).second; ++k) name = stem + "~" + std::to_string(k) + ".csv";
    if (name != stem + ".csv") notes_.push_back("channel " + quoteValue(channel) + " is in " + name + " (" + stem + ".csv is another's)");
    return name;
  }
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::set<std::string> used_{"steps.csv"};
  std::vector<std::string> notes_;
};

struct LogFlags {
  std::string log;
  bool json = false;
  std::string csv_dir;
  std::string jsonl;
  std::string out;
};

// Reads the log or says why not (exit 2: no such file; 1: nothing readable).
bool load(const std::string& cmd, const std::string& path, LogData* d, int* rc) {
  telemetry::quietProtobufLogs();  // damage is reported below, once
  try {
    *d = readLog(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holdfast log %s: %s\n", cmd.c_str(), e.what());
    *rc = 2;
    return false;
  }
  bool damaged = false;
  for (const auto& r : d->reports) damaged = damaged || r.bytes_skipped > 0 || r.torn_tail || !r.problems.empty();
  if (damaged) std::fprintf(stderr, "holdfast log %s: the log is damaged:\n%s", cmd.c_str(), describeReports(*d).c_str());
  if (!d->readable()) {
    std::fprintf(stderr, "holdfast log %s: nothing could be read from %s (not a Holdfast/LCM log?)\n", cmd.c_str(),
                 path.c_str());
    *rc = 1;
    return false;
  }
  return true;
}

int runInfo(const LogFlags& f) {
  LogData d;
  int rc = 0;
  if (!load("info", f.log, &d, &rc)) return rc;
  const double duration = secondsBetween(d.first_us, d.last_us);
  uint64_t skipped = 0, torn = 0;
  bool torn_tail = false;
  for (const auto& r : d.reports) {
    skipped += r.bytes_skipped;
    torn_tail = torn_tail || r.torn_tail;
    torn += r.torn_bytes;
  }
  // A log the logger closed ends with a holdfast.logger event "close"; one
  // that does not was cut off (logger killed, power lost): what came after
  // its last flush is gone.
  const bool closed = d.logger_stats && d.logger_stats->reason() == "close";
  const auto& states = d.steps->states();
  const double simulated = states.size() > 1 ? states.rbegin()->second.sim_time_s() - states.begin()->second.sim_time_s() : 0.0;
  if (f.json) {
    JsonWriter j;
    j.beginObject();
    j.field("log", f.log).key("files").array(d.files);
    j.field("closed", closed).field("simulated_s", simulated);
    j.field("first_event_us", static_cast<long long>(d.first_us)).field("last_event_us", static_cast<long long>(d.last_us));
    j.field("events", d.events).field("duration_s", duration).field("undecodable", d.undecodable);
    j.field("bytes_skipped", static_cast<long long>(skipped)).field("torn_tail", torn_tail);
    j.field("torn_bytes", static_cast<long long>(torn)).field("implausible_timestamps", d.implausible_timestamps);
    j.field("schema", d.have_schema).field("run_metadata", d.have_run);
    j.key("channels").beginObject();
    for (const auto& [name, ci] : d.channels) {
      const double span = secondsBetween(ci.first_us, ci.last_us);
      j.key(name).beginObject().field("events", ci.events).field("undecodable", ci.undecodable);
      j.field("rate_hz", span > 0 ? static_cast<double>(ci.events - 1) / span : 0.0).endObject();
    }
    j.endObject();
    if (d.logger_stats) j.field("logger_dropped", static_cast<long long>(d.logger_stats->dropped()));
    if (d.have_run) {
      j.key("run").beginObject();
      j.field("run_id", d.run.run_id()).field("version", d.run.version()).field("start_time_utc", d.run.start_time_utc());
      j.field("seed", static_cast<unsigned long long>(d.run.seed())).field("profile", d.run.profile());
      j.field("scenario", d.run.scenario()).field("controller", d.run.controller()).field("mode", d.run.mode());
      j.endObject();
    }
    j.endObject();
    std::cout << j.str() << "\n";
    return 0;
  }
  std::printf("log:        %s", f.log.c_str());
  if (d.files.size() > 1) std::printf(" (+%zu rotated files)", d.files.size() - 1);
  std::printf("\n");
  if (d.have_run) {
    std::printf("run:        %s  (%s, Holdfast %s)\n", d.run.run_id().c_str(), d.run.mode().c_str(), d.run.version().c_str());
    std::printf("started:    %s\n", d.run.start_time_utc().c_str());
    std::printf("profile:    %s, scenario %s, controller %s, seed %llu\n", d.run.profile().c_str(),
                d.run.scenario().c_str(), d.run.controller().c_str(), static_cast<unsigned long long>(d.run.seed()));
  } else {
    std::printf("run:        no run metadata (holdfast.run) in the log\n");
  }
  std::printf("schema:     %s\n", d.have_schema ? "present (the log decodes by itself)"
                                                : ("missing or unusable: decoding with the built-in types" +
                                                   (d.schema_problem.empty() ? "" : " (" + d.schema_problem + ")")).c_str());
  std::printf("duration:   %.3f s of receive time, %lld events", duration, d.events);
  if (!states.empty()) std::printf("; vehicle time %.3f s (steps %lld..%lld)", simulated, states.begin()->first, states.rbegin()->first);
  std::printf("\n");
  std::printf("channels:\n");
  for (const auto& [name, ci] : d.channels) {
    const double span = secondsBetween(ci.first_us, ci.last_us);
    std::printf("  %-40s %8lld events  %8.1f Hz%s\n", name.c_str(), ci.events,
                span > 0 ? static_cast<double>(ci.events - 1) / span : 0.0,
                ci.undecodable ? ("  (" + std::to_string(ci.undecodable) + " undecodable)").c_str() : "");
  }
  if (d.logger_stats) {
    std::printf("logger:     %lld written, %lld dropped (last holdfast.logger event: %s)\n",
                static_cast<long long>(d.logger_stats->written()), static_cast<long long>(d.logger_stats->dropped()),
                d.logger_stats->reason().c_str());
  }
  if (d.implausible_timestamps > 0) {
    std::printf("timestamps: %lld events have a receive time outside 1970..2100 (damaged): the duration and rates "
                "above include them\n", d.implausible_timestamps);
  }
  std::printf("integrity:  %s\n", skipped == 0 && !torn_tail ? "intact" : "damaged (see above)");
  if (closed) {
    std::printf("tail:       closed by the logger\n");
  } else {
    std::printf("tail:       torn: the log was not closed (logger killed or stopped); what it received after its last "
                "flush is lost%s\n", torn_tail ? ", and the last event is cut short" : "");
  }
  if (torn_tail) std::printf("            torn tail: the last %llu bytes are an incomplete event (the writer stopped mid-write)\n",
                             static_cast<unsigned long long>(torn));
  if (skipped > 0) std::printf("            skipped %llu damaged bytes\n", static_cast<unsigned long long>(skipped));
  return 0;
}

int runExport(const LogFlags& f) {
  if (f.csv_dir.empty() == f.jsonl.empty()) {
    std::fprintf(stderr, "holdfast log export: give exactly one of --csv DIR and --jsonl FILE\n");
    return 2;
  }
  LogData d;
  int rc = 0;
  if (!load("export", f.log, &d, &rc)) return rc;
  telemetry::Decoder decoder;
  std::string why;
  // The log's own schema and channel map when it has them.
  telemetry::LogEvent ev;
  {
    telemetry::LogReader r(d.files.front());
    while (r.next(&ev)) {
      if (ev.channel == telemetry::kSchemaChannel && !decoder.fromLog()) decoder.useSchema(ev.data, &why);
      if (ev.channel == telemetry::kRunChannel) break;
    }
  }
  if (d.have_run) {
    std::map<std::string, std::string> types(d.run.channel_types().begin(), d.run.channel_types().end());
    for (const auto& [c, t] : telemetry::channelTypes()) types.emplace(c, t);
    decoder.setChannelTypes(types);
  }
  // Every file through OutputFile (issue #16): a write that fails fails the
  // command, naming the file (main() makes a WriteError exit 1), and the
  // files are renamed into place only when all of them are whole.
  std::map<std::string, std::unique_ptr<OutputFile>> csv;  // by channel
  CsvNames csv_names;
  std::unique_ptr<OutputFile> jsonl_file;
  if (!f.jsonl.empty()) {
    jsonl_file = std::make_unique<OutputFile>(f.jsonl);
  } else {
    std::error_code ec;
    std::filesystem::create_directories(f.csv_dir, ec);
    if (ec || !std::filesystem::is_directory(f.csv_dir)) {
      throw WriteError("cannot write " + printable(f.csv_dir, 200) + ": " +
                       (ec ? ec.message() : std::string("it exists and is not a directory")));
    }
  }
  long long written = 0, skipped = 0;
  for (const auto& file : d.files) {
    telemetry::LogReader r(file);
    while (r.next(&ev)) {
      if (ev.channel == telemetry::kSchemaChannel) continue;
      const auto m = decoder.decode(ev.channel, ev.data);
      if (!m) {
        ++skipped;
        continue;
      }
      if (!f.jsonl.empty()) {
        std::string body;
        pb::util::JsonPrintOptions o;
        o.always_print_primitive_fields = true;
        o.preserve_proto_field_names = true;
        (void)pb::util::MessageToJsonString(*m, &body, o);
        jsonl_file->stream() << "{\"t_us\":" << ev.timestamp_us << ",\"event\":" << ev.eventnum << ",\"channel\":"
              << JsonWriter::escape(ev.channel) << ",\"message\":" << body << "}\n";
      } else {
        if (ev.channel == telemetry::kRunChannel) continue;  // config text does not fit a CSV row
        auto& file = csv[ev.channel];
        const pb::Descriptor* desc = m->GetDescriptor();
        const pb::Reflection* refl = m->GetReflection();
        const bool created = !file;
        if (created) file = std::make_unique<OutputFile>(f.csv_dir + "/" + csv_names.fileFor(ev.channel));
        std::ostream* out = &file->stream();
        if (created) {
          *out << "t_us";
          for (int i = 0; i < desc->field_count(); ++i) {
            const auto* fd = desc->field(i);
            if (fd->is_map()) continue;
            if (fd->is_repeated()) {
              const int n = refl->FieldSize(*m, fd);
              for (int k = 0; k < n; ++k) *out << "," << fd->name() << "_" << k;
            } else {
              *out << "," << fd->name();
            }
          }
          *out << "\n";
        }
        *out << ev.timestamp_us;
        for (int i = 0; i < desc->field_count(); ++i) {
          const auto* fd = desc->field(i);
          if (fd->is_map()) continue;
          const int n = fd->is_repeated() ? refl->FieldSize(*m, fd) : 1;
          for (int k = 0; k < n; ++k) {
            std::string v;
            if (fd->is_repeated()) {
              pb::TextFormat::PrintFieldValueToString(*m, fd, k, &v);
            } else {
              pb::TextFormat::PrintFieldValueToString(*m, fd, -1, &v);
            }
            if (!v.empty() && v.front() == '"') v = JsonWriter::escape(v.substr(1, v.size() - 2));
            *out << "," << v;
          }
        }
        *out << "\n";
      }
      ++written;
    }
  }
  if (!f.csv_dir.empty() && d.steps && !d.steps->states().empty()) {
    // The per-step table of `holdfast sim` too (steps.csv), for plotting.
    std::vector<std::string> names;
    for (int i = 0; i < d.thrusters; ++i) names.push_back("T" + std::to_string(i));
    if (d.have_run) {
      try {
        names = config::actuators(config::loadConfigText(d.run.config_text(), "log").merged).names;
      } catch (const std::exception&) {
      }
    }
    model::State fin;
    bool have_final = false;
    const auto recs = d.steps->records(-1, model::Vec6::Zero(), true, &fin, &have_final);
    writeCsvFile(f.csv_dir + "/steps.csv", recs, names);
  }
  for (auto& [channel, file] : csv) file->commit();
  if (jsonl_file) jsonl_file->commit();
  for (const auto& note : csv_names.notes()) std::fprintf(stderr, "holdfast log export: %s\n", note.c_str());
  std::fprintf(stderr, "holdfast log export: %lld events to %s%s\n", written, f.jsonl.empty() ? f.csv_dir.c_str() : f.jsonl.c_str(),
               skipped ? (" (" + std::to_string(skipped) + " undecodable, skipped)").c_str() : "");
  return 0;
}

int runPlot(const LogFlags& f) {
  LogData d;
  int rc = 0;
  if (!load("plot", f.log, &d, &rc)) return rc;
  if (d.steps->states().empty()) {
    std::fprintf(stderr, "holdfast log plot: the log has no vehicle states to plot\n");
    return 1;
  }
  std::vector<std::string> names;
  double u_max = 8.0;
  config::ScenarioSpec sc;
  bool optimizer = true;
  std::string feedforward = "unknown";
  if (d.have_run) {
    try {
      const config::LoadedConfig lc = config::loadConfigText(d.run.config_text(), "log");
      const config::Actuators a = config::actuators(lc.merged);
      names = a.names;
      u_max = a.max_thrust_n;
      sc = config::scenario(lc.merged, "");
      feedforward = lc.merged.control().secondary_law().disturbance_feedforward();
      control::ControllerKind k;
      optimizer = control::parseControllerKind(lc.merged.control().controller(), &k) && control::usesOptimizer(k);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "holdfast log plot: the log's configuration does not load (%s); plotting without it\n", e.what());
    }
  }
  for (int i = static_cast<int>(names.size()); i < d.thrusters; ++i) names.push_back("T" + std::to_string(i));
  model::State fin;
  bool have_final = false;
  const auto recs = d.steps->records(-1, sc.setpoint_eta, optimizer, &fin, &have_final);
  const std::string base = f.out.empty() ? f.log.substr(0, f.log.rfind(".lcm")) : f.out.substr(0, f.out.rfind(".png"));
  const std::string csv = base + ".steps.csv", summary = base + ".summary.json", png = base + ".png";
  writeCsvFile(csv, recs, names);
  sim::RunInfo info;
  info.run_id = d.run.run_id();
  info.mode = d.run.mode();
  info.profile = d.run.profile();
  info.scenario = d.run.scenario();
  info.controller = d.run.controller();
  info.u_max = u_max;
  info.feedforward = feedforward;
  const double dt = recs.size() > 1 ? recs[1].t - recs[0].t : 0.02;
  sim::Metrics m = sim::computeMetrics(recs, fin, dt, sim::Tolerances{}, 0.0);
  m.events = d.vehicle_events;  // marked on the plot
  if (!recs.empty()) {
    m.vehicle_mode_final = ops::modeLabel(static_cast<ops::VehicleMode>(recs.back().vehicle_mode),
                                          static_cast<ops::FailsafeAction>(recs.back().failsafe_action));
  }
  writeText(summary, sim::summaryJson(info, m) + "\n");
  if (!plotRun(csv, summary, png)) return 1;
  std::printf("%s\n", png.c_str());
  return 0;
}

}  // namespace

void addLogCommands(CLI::App& root, std::vector<Command>& out) {
  CLI::App* log = root.add_subcommand("log", "Holdfast logs (LCM event logs): info, export, plot");
  log->require_subcommand(1);
  auto f = std::make_shared<LogFlags>();
  CLI::App* info = log->add_subcommand("info", "Duration, channels, counts, rates, drops, run metadata, damage");
  info->add_option("log", f->log, "Log file (its rotations <stem>.N.lcm are read too)")->required();
  info->add_flag("--json", f->json, "One JSON object");
  out.push_back({info, [f] { return runInfo(*f); }});
  CLI::App* exp = log->add_subcommand("export", "Decode every event: one CSV per channel (and steps.csv), or JSON lines");
  exp->add_option("log", f->log, "Log file")->required();
  exp->add_option("--csv", f->csv_dir, "Directory for <channel>.csv and steps.csv");
  exp->add_option("--jsonl", f->jsonl, "File for one JSON object per event");
  out.push_back({exp, [f] { return runExport(*f); }});
  CLI::App* plot = log->add_subcommand("plot", "PNG: trajectory, pose, velocity, thrust with limits, active law, solve time");
  plot->add_option("log", f->log, "Log file")->required();
  plot->add_option("--out", f->out, "PNG file (default: next to the log)");
  out.push_back({plot, [f] { return runPlot(*f); }});
}

}  // namespace holdfast::cli
