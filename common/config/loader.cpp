#include "common/config/loader.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <sys/stat.h>

#include "common/util/file_kind.h"
#include "common/util/install_layout.h"
#include "common/util/format.h"

namespace holdfast::config {

namespace pb = google::protobuf;

std::string pathToString(const FieldPath& path) {
  std::string s;
  for (const auto& e : path) {
    if (!s.empty()) s += '.';
    s += e.field->name();
    if (e.index >= 0) {
      s += '[';
      s += std::to_string(e.index);
      s += ']';
    }
  }
  return s;
}

std::string Location::toString() const {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

namespace {

class CollectErrors : public pb::io::ErrorCollector {
 public:
  explicit CollectErrors(std::string file) : file_(std::move(file)) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (first_.empty()) {
      first_ = file_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " +
               printable(message, 200);
    }
  }
  void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}
  const std::string& first() const { return first_; }

 private:
  std::string file_;
  std::string first_;
};

constexpr long long kMaxConfigBytes = 4 << 20;  // a profile is a few kB of text

std::string readFile(const std::string& path) {
  // Regular files only: a directory read as empty text, and a FIFO blocked
  // the command forever (issue #16).
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw ConfigError("cannot read config file '" + printable(path, 200) + "': " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    throw ConfigError("cannot read config file '" + printable(path, 200) + "': it is " + std::string(fileKind(st.st_mode)) +
                      ", not a configuration file");
  }
  if (st.st_size > kMaxConfigBytes) {
    throw ConfigError("cannot read config file '" + printable(path, 200) + "': " + std::to_string(st.st_size) +
                      " bytes; a configuration is text of at most " + std::to_string(kMaxConfigBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError("cannot read config file '" + printable(path, 200) + "': " + std::strerror(errno));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError("cannot read config file '" + printable(path, 200) + "': read error");
  return ss.str();
}

ConfigLayer parseLayer(const std::string& text, const std::string& file) {
  ConfigLayer layer;
  layer.file = file;
  layer.text = text;
  layer.message = std::make_unique<Config>();
  layer.tree = std::make_unique<pb::TextFormat::ParseInfoTree>();
  pb::TextFormat::Parser parser;
  CollectErrors errors(file);
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(layer.tree.get());
  if (!parser.ParseFromString(text, layer.message.get())) {
    throw ConfigError(errors.first().empty() ? file + ": cannot parse" : errors.first());
  }
  return layer;
}

void copyScalar(const pb::Message& from, const pb::FieldDescriptor* f, pb::Message* to) {
  const pb::Reflection* rf = from.GetReflection();
  const pb::Reflection* rt = to->GetReflection();
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE: rt->SetDouble(to, f, rf->GetDouble(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_FLOAT: rt->SetFloat(to, f, rf->GetFloat(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_INT32: rt->SetInt32(to, f, rf->GetInt32(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_INT64: rt->SetInt64(to, f, rf->GetInt64(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_UINT32: rt->SetUInt32(to, f, rf->GetUInt32(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_UINT64: rt->SetUInt64(to, f, rf->GetUInt64(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_BOOL: rt->SetBool(to, f, rf->GetBool(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_STRING: rt->SetString(to, f, rf->GetString(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_ENUM: rt->SetEnum(to, f, rf->GetEnum(from, f)); break;
    case pb::FieldDescriptor::CPPTYPE_MESSAGE: break;
  }
}

// Overlay `over` onto `base` (see the header for the rules).
void overlay(const pb::Message& over, pb::Message* base) {
  const pb::Reflection* r = over.GetReflection();
  const pb::Reflection* rb = base->GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  r->ListFields(over, &fields);
  for (const auto* f : fields) {
    if (f->is_repeated()) {
      rb->ClearField(base, f);
      const int n = r->FieldSize(over, f);
      for (int i = 0; i < n; ++i) {
        switch (f->cpp_type()) {
          case pb::FieldDescriptor::CPPTYPE_MESSAGE:
            rb->AddMessage(base, f)->CopyFrom(r->GetRepeatedMessage(over, f, i));
            break;
          case pb::FieldDescriptor::CPPTYPE_DOUBLE:
            rb->AddDouble(base, f, r->GetRepeatedDouble(over, f, i));
            break;
          case pb::FieldDescriptor::CPPTYPE_STRING:
            rb->AddString(base, f, r->GetRepeatedString(over, f, i));
            break;
          case pb::FieldDescriptor::CPPTYPE_INT32:
            rb->AddInt32(base, f, r->GetRepeatedInt32(over, f, i));
            break;
          case pb::FieldDescriptor::CPPTYPE_BOOL:
            rb->AddBool(base, f, r->GetRepeatedBool(over, f, i));
            break;
          default:
            throw ConfigError("internal: repeated field type not supported in overlay: " +
                              f->full_name());
        }
      }
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      overlay(r->GetMessage(over, f), rb->MutableMessage(base, f));
    } else {
      copyScalar(over, f, base);
    }
  }
}

// Is the field at `path` set in `msg`? Returns the sub-tree walk too.
bool presentIn(const pb::Message& msg, const pb::TextFormat::ParseInfoTree* tree,
               const FieldPath& path, Location* where, const std::string& file) {
  const pb::Message* m = &msg;
  for (size_t i = 0; i < path.size(); ++i) {
    const auto& e = path[i];
    const pb::Reflection* r = m->GetReflection();
    if (e.field->containing_type() != m->GetDescriptor()) return false;
    const bool last = i + 1 == path.size();
    if (e.field->is_repeated()) {
      const int n = r->FieldSize(*m, e.field);
      if (n == 0 || e.index >= n) return false;
    } else if (!r->HasField(*m, e.field)) {
      return false;
    }
    if (last) {
      where->file = file;
      if (tree != nullptr) {
        const int idx = e.field->is_repeated() ? std::max(e.index, 0) : -1;
        auto loc = tree->GetLocation(e.field, idx);
        // A list written as [a, b, c] is recorded once, at its start.
        if (loc.line < 0 && idx > 0) loc = tree->GetLocation(e.field, 0);
        where->line = loc.line >= 0 ? loc.line + 1 : 0;
      }
      return true;
    }
    if (e.field->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) return false;
    const int idx = e.field->is_repeated() ? e.index : -1;
    m = e.field->is_repeated() ? &r->GetRepeatedMessage(*m, e.field, e.index)
                               : &r->GetMessage(*m, e.field);
    tree = tree != nullptr ? tree->GetTreeForNested(e.field, idx) : nullptr;
  }
  return false;
}

// A scenario may name another scenario of the same config as its base; its
// own fields override the base's (same overlay rules as profiles).
void resolveScenarioBases(LoadedConfig* lc) {
  auto* scenarios = lc->merged.mutable_scenario();
  const auto find = [&](const std::string& name) -> const Scenario* {
    for (const auto& s : *scenarios) {
      if (s.name() == name) return &s;
    }
    return nullptr;
  };
  std::vector<Scenario> resolved;
  for (const auto& s : *scenarios) {
    std::vector<const Scenario*> chain{&s};
    constexpr size_t kMaxScenarioDepth = 16;
    const auto names = [&chain](const Scenario* last) {
      std::string out;
      for (const Scenario* c : chain) out += quoteValue(c->name()) + " -> ";
      return out + quoteValue(last->name());
    };
    while (chain.back()->has_base()) {
      const Scenario* b = find(chain.back()->base());
      const std::string at = lc->file() + ": scenario " + quoteValue(chain.back()->name()) + ": base = " +
                             quoteValue(chain.back()->base()) + ": ";
      if (b == nullptr) throw ConfigError(at + "no scenario has this name");
      if (std::find(chain.begin(), chain.end(), b) != chain.end()) {
        throw ConfigError(at + "scenario bases form a cycle (" + names(b) + ")");
      }
      if (chain.size() >= kMaxScenarioDepth) {
        throw ConfigError(at + "scenario bases nested deeper than " + std::to_string(kMaxScenarioDepth) + " (from " +
                          quoteValue(s.name()) + ")");
      }
      chain.push_back(b);
    }
    Scenario out;
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) overlay(**it, &out);
    out.clear_base();
    resolved.push_back(std::move(out));
  }
  for (int i = 0; i < scenarios->size(); ++i) scenarios->Mutable(i)->Swap(&resolved[static_cast<size_t>(i)]);
}

}  // namespace

Location LoadedConfig::locate(const FieldPath& path) const {
  const std::string p = pathToString(path);
  for (const auto& [prefix, flag] : overrides) {
    if (p == prefix || p.rfind(prefix + "[", 0) == 0 || p.rfind(prefix + ".", 0) == 0) {
      return Location{"command line " + flag, 0};
    }
  }
  for (const auto& layer : layers) {
    Location where;
    if (presentIn(*layer.message, layer.tree.get(), path, &where, layer.file)) return where;
  }
  // Not set anywhere: point at the deepest enclosing message that is set.
  for (size_t n = path.size(); n-- > 0;) {
    const FieldPath parent(path.begin(), path.begin() + static_cast<long>(n));
    if (parent.empty()) break;
    for (const auto& layer : layers) {
      Location where;
      if (presentIn(*layer.message, layer.tree.get(), parent, &where, layer.file)) return where;
    }
  }
  return Location{layers.empty() ? std::string("<config>") : layers.front().file, 0};
}

std::string LoadedConfig::mergedText() const {
  std::string out;
  pb::TextFormat::PrintToString(merged, &out);
  return out;
}

std::string configDirectory() {
  if (const char* env = std::getenv("HOLDFAST_CONFIG_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return util::dataPath("deploy/config");
}

std::string profilePath(const std::string& profile) {
  return configDirectory() + "/" + profile + ".pbtxt";
}

LoadedConfig loadConfig(const std::string& path) {
  LoadedConfig loaded;
  std::vector<std::string> seen;  // canonical paths, in order
  std::string file = path;
  constexpr size_t kMaxDepth = 8;
  const auto chainText = [&loaded](const std::string& last) {
    std::string out;
    for (const auto& l : loaded.layers) out += l.file + " -> ";
    return out + last;
  };
  for (;;) {
    std::error_code ec;
    std::string canonical = std::filesystem::weakly_canonical(file, ec).string();
    if (ec) canonical = file;  // readFile below names the problem
    if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) {
      throw ConfigError(loaded.layers.back().file + ": base profiles form a cycle (" + chainText(file) + ")");
    }
    if (seen.size() >= kMaxDepth) {
      throw ConfigError(loaded.layers.back().file + ": base profiles nested deeper than " + std::to_string(kMaxDepth) +
                        " (" + chainText(file) + ")");
    }
    seen.push_back(canonical);
    loaded.layers.push_back(parseLayer(readFile(file), file));
    const Config& msg = *loaded.layers.back().message;
    if (!msg.has_base()) break;
    const std::string& base = msg.base();
    if (base.empty() || base.find('/') != std::string::npos || base.find("..") != std::string::npos) {
      const auto* f = Config::descriptor()->FindFieldByName("base");
      const auto loc = loaded.layers.back().tree->GetLocation(f, -1);
      throw ConfigError(file + ":" + std::to_string(loc.line + 1) + ": base = " + quoteValue(base) +
                        ": must be a profile name (a file beside this one or a shipped profile)");
    }
    // The base is looked up beside the file, then among the shipped profiles
    // (configDirectory()): /etc/holdfast/config.pbtxt says base: "sasuv6".
    const std::filesystem::path dir = std::filesystem::path(file).parent_path();
    std::string next = (dir / (base + ".pbtxt")).string();
    if (!std::filesystem::exists(next, ec)) {
      const std::string shipped = profilePath(base);
      if (!std::filesystem::exists(shipped, ec)) {
        const auto* f = Config::descriptor()->FindFieldByName("base");
        const auto loc = loaded.layers.back().tree->GetLocation(f, -1);
        throw ConfigError(file + ":" + std::to_string(loc.line + 1) + ": base = " + quoteValue(base) +
                          ": no such profile (" + next + ", " + shipped + ")");
      }
      next = shipped;
    }
    file = next;
  }
  // Merge from the root base up to the named file.
  for (auto it = loaded.layers.rbegin(); it != loaded.layers.rend(); ++it) {
    overlay(*it->message, &loaded.merged);
  }
  loaded.merged.clear_base();
  resolveScenarioBases(&loaded);
  validate(loaded);
  return loaded;
}

LoadedConfig loadConfigText(const std::string& text, const std::string& name) {
  LoadedConfig loaded;
  loaded.layers.push_back(parseLayer(text, name));
  if (loaded.layers.front().message->has_base()) {
    throw ConfigError(name + ": a configuration given as text cannot name a base profile");
  }
  loaded.merged.CopyFrom(*loaded.layers.front().message);
  resolveScenarioBases(&loaded);
  validate(loaded);
  return loaded;
}

}  // namespace holdfast::config
