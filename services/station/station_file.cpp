#include "services/station/station_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/util/json.h"
#include "services/station/station_client.h"

namespace holdfast::station {

namespace {

std::string directory() {
  if (const char* d = std::getenv("HOLDFAST_STATION_DIR"); d != nullptr && *d) return d;
  if (const char* x = std::getenv("XDG_RUNTIME_DIR"); x != nullptr && *x) return std::string(x) + "/holdfast";
  return "/tmp/holdfast-" + std::to_string(getuid());
}

}  // namespace

std::string stationFile(int domain) { return directory() + "/station-domain" + std::to_string(domain) + ".json"; }

void writeStationFile(const StationInfo& s) {
  const std::string dir = directory();
  if (mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    throw std::runtime_error("cannot create " + dir + ": " + std::strerror(errno));
  }
  // It holds the token: a directory someone else made (in /tmp, say) or that
  // others can read or write is not used.
  struct stat st {};
  if (lstat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != getuid() || (st.st_mode & 077) != 0) {
    throw std::runtime_error(dir + " is not a directory of this user's that only it can use (mode 0700)");
  }
  JsonWriter j;
  j.beginObject().field("pid", s.pid).field("host", s.host).field("port", static_cast<long long>(s.port));
  j.field("token", s.token).field("domain", static_cast<long long>(s.domain)).endObject();
  const std::string path = stationFile(s.domain), tmp = path + ".tmp";
  std::remove(tmp.c_str());  // a new file, so that the umask applies
  const mode_t old = umask(077);
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.str() << "\n";
    out.flush();
    umask(old);
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
  }
}

void removeStationFile(int domain, long long pid) {
  const auto s = findStation(domain);
  if (s && s->pid == pid) std::remove(stationFile(domain).c_str());
}

std::optional<StationInfo> findStation(int domain) {
  std::ifstream in(stationFile(domain));
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  StationInfo s;
  try {
    s.pid = std::stoll(jsonField(text, "pid"));
    s.port = std::stoi(jsonField(text, "port"));
    s.domain = std::stoi(jsonField(text, "domain"));
  } catch (const std::exception&) {
    return std::nullopt;
  }
  s.host = jsonField(text, "host");
  s.token = jsonField(text, "token");
  if (s.pid <= 0 || s.port <= 0 || s.token.empty() || s.domain != domain) return std::nullopt;
  if (::kill(static_cast<pid_t>(s.pid), 0) != 0 && errno != EPERM) return std::nullopt;  // gone (a stale file)
  return s;
}

}  // namespace holdfast::station
