#include "common/transport/domain.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <set>

namespace holdfast::transport {

namespace {

std::string lockPath(int domain) { return "/tmp/holdfast-domain-" + std::to_string(domain) + ".lock"; }

int tryLock(int domain) {
  const int fd = ::open(lockPath(domain).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return -1;
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Fast DDS 2.9.1's shared-memory transport (fastrtps_*: segments, ports and
// their semaphores) and data-sharing delivery (fast_datasharing_<guid>: a
// writer's pool or a reader's notification segment, named after the
// endpoint, so a killed process's are never reused and would pile up).
bool isFastDdsFile(const std::string& name) {
  return name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0 ||
         name.rfind("fast_datasharing_", 0) == 0;
}

// The base names of the files in `dir` that some process has open or mapped.
// Read after listing the candidates: a process that created one has it open
// or mapped from then on, and Fast DDS maps before it closes, so reading
// every fd table before every map misses none.
std::set<std::string> filesInUse(const std::string& dir) {
  std::set<std::string> used;
  const std::string prefix = dir + "/";
  std::vector<std::string> pids;
  if (DIR* proc = ::opendir("/proc")) {
    while (const dirent* e = ::readdir(proc)) {
      if (e->d_name[0] >= '0' && e->d_name[0] <= '9') pids.emplace_back(e->d_name);
    }
    ::closedir(proc);
  }
  const auto note = [&](std::string path) {
    if (path.rfind(prefix, 0) != 0) return;
    path.erase(0, prefix.size());
    const size_t del = path.find(" (deleted)");
    if (del != std::string::npos) return;
    used.insert(path);
  };
  for (const auto& pid : pids) {
    const std::string fd_dir = "/proc/" + pid + "/fd";
    if (DIR* fds = ::opendir(fd_dir.c_str())) {
      while (const dirent* e = ::readdir(fds)) {
        if (e->d_name[0] == '.') continue;
        char buf[4096];
        const ssize_t n = ::readlink((fd_dir + "/" + e->d_name).c_str(), buf, sizeof buf - 1);
        if (n > 0) note(std::string(buf, static_cast<size_t>(n)));
      }
      ::closedir(fds);
    }
  }
  for (const auto& pid : pids) {
    std::ifstream maps("/proc/" + pid + "/maps");
    std::string line;
    while (std::getline(maps, line)) {
      const size_t slash = line.find('/');
      if (slash != std::string::npos) note(line.substr(slash));
    }
  }
  return used;
}

struct Candidate {
  std::string name;
  long long bytes = 0;
};

std::vector<Candidate> fastDdsFiles(const std::string& dir, bool mine_only) {
  std::vector<Candidate> out;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return out;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (!isFastDdsFile(name)) continue;
    struct stat st {};
    if (::lstat((dir + "/" + name).c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (mine_only && st.st_uid != ::geteuid()) continue;  // never another user's
    out.push_back({name, static_cast<long long>(st.st_size)});
  }
  ::closedir(d);
  return out;
}

}  // namespace

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);
}

DomainLock::DomainLock(DomainLock&& o) noexcept : fd_(o.fd_), domain_(o.domain_) { o.fd_ = -1; }

DomainLock& DomainLock::operator=(DomainLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    domain_ = o.domain_;
    o.fd_ = -1;
  }
  return *this;
}

DomainLock DomainLock::reserve(int wanted) {
  DomainLock l;
  if (wanted >= 0) {
    l.domain_ = wanted;
    l.fd_ = tryLock(wanted);
    return l;
  }
  std::random_device rd;
  std::mt19937 rng(rd());
  std::uniform_int_distribution<int> pick(kMinDomain, kMaxDomain);
  for (int attempt = 0; attempt < 400; ++attempt) {
    const int d = pick(rng);
    const int fd = tryLock(d);
    if (fd >= 0) {
      l.fd_ = fd;
      l.domain_ = d;
      return l;
    }
  }
  return l;
}

bool domainLocked(int domain) {
  const int fd = tryLock(domain);
  if (fd < 0) return true;
  ::close(fd);
  return false;
}

int domainOfShmPort(const std::string& file_name) {
  std::string s = file_name;
  if (s.rfind("sem.", 0) == 0) s.erase(0, 4);
  const std::string prefix = "fastrtps_port";
  if (s.rfind(prefix, 0) != 0) return -1;
  size_t i = prefix.size();
  long port = 0;
  int digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9' && digits < 6) {
    port = port * 10 + (s[i] - '0');
    ++i;
    ++digits;
  }
  const RtpsPorts p;
  if (digits == 0 || port < p.base) return -1;
  return static_cast<int>((port - p.base) / p.domain_gain);
}

namespace {

bool udpPortFree(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return true;  // cannot tell; Fast DDS will see for itself
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

bool shmPortFileExists(const std::string& dir, int port) {
  struct stat st {};
  return ::lstat((dir + "/fastrtps_port" + std::to_string(port)).c_str(), &st) == 0;
}

}  // namespace

int unusedParticipantId(int domain, const RtpsPorts& p, const std::string& dir, int max_id) {
  for (int id = 0; id <= max_id; ++id) {
    const int meta = p.metaUnicast(domain, id), user = p.userUnicast(domain, id);
    if (meta > 65535 || user > 65535) return -1;
    if (!dir.empty() && (shmPortFileExists(dir, meta) || shmPortFileExists(dir, user))) continue;
    if (udpPortFree(meta) && udpPortFree(user)) return id;
  }
  return -1;
}

ParticipantIdLock::ParticipantIdLock(int domain) {
  fd_ = ::open(("/tmp/holdfast-participant-" + std::to_string(domain) + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ >= 0) {
    while (flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
}

ParticipantIdLock::~ParticipantIdLock() {
  if (fd_ >= 0) ::close(fd_);
}

ShmCleanResult removeStaleSharedMemory(const ShmCleanOptions& o) {
  ShmCleanResult r;
  const std::vector<Candidate> candidates = fastDdsFiles(o.dir, /*mine_only=*/true);
  if (candidates.empty()) return r;
  const std::set<std::string> used = filesInUse(o.dir);
  for (const Candidate& c : candidates) {
    if (used.count(c.name) != 0) {
      ++r.kept_in_use;
      continue;
    }
    const int domain = domainOfShmPort(c.name);
    if (domain >= 0) {
      if (!o.ports) continue;
      if (domain != o.own_domain && domainLocked(domain)) continue;  // a live run may open it next
    }
    if (!o.dry_run && ::unlink((o.dir + "/" + c.name).c_str()) != 0) {
      if (errno != ENOENT && r.error.empty()) r.error = o.dir + "/" + c.name + ": " + std::strerror(errno);
      continue;
    }
    r.removed.push_back(c.name);
    r.bytes += c.bytes;
  }
  return r;
}

ShmUsage fastDdsSharedMemory(const std::string& dir) {
  ShmUsage u;
  for (const Candidate& c : fastDdsFiles(dir, /*mine_only=*/false)) {
    ++u.files;
    u.bytes += c.bytes;
  }
  return u;
}

}  // namespace holdfast::transport
