// DDS domains and Fast DDS shared memory on one machine, without Fast DDS
// headers: which domain a run may use, and which /dev/shm files a dead
// participant left behind.
//
// Domains: every Holdfast run or tool that joins a domain on this machine
// holds /tmp/holdfast-domain-N.lock (flock) while it runs, so two never
// share one by accident (tests, benches and split-test take the same lock;
// Python does it with fcntl.flock on the same file).
//
// Shared memory: Fast DDS keeps a 32 MiB segment per participant
// (deploy/dds/sil.xml) and a port file per locator in /dev/shm, and removes
// them when the participant closes. A killed process leaves them behind;
// nothing reclaims the segments (740 MB were seen). A file is stale when no
// process has it open or mapped (/proc/<pid>/fd, /proc/<pid>/maps): a live
// participant always has its segment mapped, and its lock files open.
#pragma once

#include <string>
#include <vector>

namespace holdfast::transport {

inline constexpr int kMinDomain = 1, kMaxDomain = 200;  // random picks; --domain takes 0..232

// The lock on one domain, released when this object is destroyed or the
// process exits.
class DomainLock {
 public:
  DomainLock() = default;
  ~DomainLock();
  DomainLock(DomainLock&& o) noexcept;
  DomainLock& operator=(DomainLock&& o) noexcept;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  bool held() const { return fd_ >= 0; }
  int domain() const { return domain_; }

  // `wanted` >= 0: that domain, or an unheld lock when another run holds it.
  // < 0: a random free domain in kMinDomain..kMaxDomain.
  static DomainLock reserve(int wanted);

 private:
  int fd_ = -1;
  int domain_ = -1;
};

// True when some process on this machine holds the domain's lock.
bool domainLocked(int domain);

// RTPS port numbers (the Fast DDS defaults; deploy/dds profiles keep them).
struct RtpsPorts {
  int base = 7400, domain_gain = 250, participant_gain = 2, meta_unicast_offset = 10, user_unicast_offset = 11;
  int metaUnicast(int domain, int id) const { return base + domain_gain * domain + meta_unicast_offset + participant_gain * id; }
  int userUnicast(int domain, int id) const { return base + domain_gain * domain + user_unicast_offset + participant_gain * id; }
};

// The DDS domain a Fast DDS SHM port file serves ("fastrtps_port19910" is
// domain 50: port 7400 + 250 d + offset), or -1.
int domainOfShmPort(const std::string& file_name);

// A participant id for a new participant on `domain` that reuses no port a
// participant on this machine has had since its port files were cleaned:
// neither unicast port has a Fast DDS SHM port file in `dir` (a live
// participant's, or a dead one's), and both are free for UDP. The lowest such
// id in 0..max_id, or -1 when there is none.
//
// Why: Fast DDS 2.9 picks the lowest id whose UDP port is free, so a service
// restarted after kill -9 takes the dead one's id. Its SHM ports are then
// "zombies", which Fast DDS resets by removing and re-creating the segment,
// while every live peer keeps writing into the removed one it still has
// mapped (eProsima/Fast-DDS#4728, fixed after 2.9). About one restart in
// twelve never heard its peers again, and the vehicle drifted on zero thrust.
// dir "": a participant without shared memory, for which the port files
// do not matter (topside.xml; issue #13: in the two-namespace rig the
// vehicle's port files are in the same /dev/shm).
int unusedParticipantId(int domain, const RtpsPorts& ports = {}, const std::string& dir = "/dev/shm", int max_id = 119);

// Held from choosing a participant id until the participant exists (its
// port files are then in /dev/shm), so that two processes starting at once
// on one domain never choose the same id: /tmp/holdfast-participant-N.lock.
class ParticipantIdLock {
 public:
  explicit ParticipantIdLock(int domain);
  ~ParticipantIdLock();
  ParticipantIdLock(const ParticipantIdLock&) = delete;
  ParticipantIdLock& operator=(const ParticipantIdLock&) = delete;

 private:
  int fd_ = -1;
};

struct ShmCleanOptions {
  std::string dir = "/dev/shm";
  // Port files (and their semaphores) are names any participant of their
  // domain may open next: they are removed only when that domain's lock is
  // free, or it is `own_domain` (the caller's, held by the caller). Segments
  // have random names and are removed whenever no process uses them.
  bool ports = true;
  int own_domain = -1;
  bool dry_run = false;
};

struct ShmCleanResult {
  std::vector<std::string> removed;  // file names
  long long bytes = 0;               // their sizes
  long long kept_in_use = 0;         // Fast DDS files some process still uses
  std::string error;                 // a file that could not be removed (the rest still are)
};

// Removes the Fast DDS files of this user in `dir` that no process uses.
ShmCleanResult removeStaleSharedMemory(const ShmCleanOptions& options = {});

struct ShmUsage {
  long long files = 0;
  long long bytes = 0;
};
// Every Fast DDS file in `dir`, live or stale.
ShmUsage fastDdsSharedMemory(const std::string& dir = "/dev/shm");

}  // namespace holdfast::transport
