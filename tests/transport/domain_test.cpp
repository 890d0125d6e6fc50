// Domain locks and the stale shared-memory sweep, on real files and real
// processes (this one and its children), without Fast DDS.
#include "common/transport/domain.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <chrono>
#include <fstream>
#include <thread>

#include "tests/support/temp_dir.h"

namespace holdfast::transport {
namespace {

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

TEST(DomainLock, ADomainIsHeldByOneRunAtATime) {
  DomainLock a = DomainLock::reserve(-1);
  ASSERT_TRUE(a.held());
  EXPECT_GE(a.domain(), kMinDomain);
  EXPECT_LE(a.domain(), kMaxDomain);
  EXPECT_TRUE(domainLocked(a.domain()));
  const DomainLock b = DomainLock::reserve(a.domain());
  EXPECT_FALSE(b.held()) << "two holders of domain " << a.domain();
  const int d = a.domain();
  a = DomainLock();  // released
  EXPECT_FALSE(domainLocked(d));
  EXPECT_TRUE(DomainLock::reserve(d).held());
}

// A restarted service must not take a dead one's ports (domain.h: the
// zombie-port reset that left about one restart in twelve deaf).
TEST(ParticipantId, NoPortThatHasAPortFileOrAUdpSocketIsReused) {
  testing::TempDir dir;
  const RtpsPorts p;
  const int domain = 201;  // ports 57660..57900: no Holdfast run uses domains above 200
  const auto touch = [&](int port) { std::ofstream(dir.file("fastrtps_port" + std::to_string(port))) << ""; };
  ASSERT_EQ(unusedParticipantId(domain, p, dir.path().string()), 0);
  touch(p.metaUnicast(domain, 0));  // a live or dead participant's metatraffic port
  EXPECT_EQ(unusedParticipantId(domain, p, dir.path().string()), 1);
  touch(p.userUnicast(domain, 1));  // only the user port left behind
  EXPECT_EQ(unusedParticipantId(domain, p, dir.path().string()), 2);
  // A participant without shared memory (another tool) holds id 2's UDP port.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(p.metaUnicast(domain, 2)));
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  EXPECT_EQ(unusedParticipantId(domain, p, dir.path().string()), 3);
  ::close(fd);
  EXPECT_EQ(unusedParticipantId(domain, p, dir.path().string()), 2);
  // None left: the caller lets Fast DDS choose.
  EXPECT_EQ(unusedParticipantId(domain, p, dir.path().string(), 1), -1);
  // A participant without shared memory (dir ""; topside.xml) ignores the
  // port files: only the UDP ports decide (issue #13, the two-namespace rig
  // shares one /dev/shm).
  EXPECT_EQ(unusedParticipantId(domain, p, ""), 0);
  EXPECT_EQ(p.metaUnicast(150, 0), 44910);  // the ports a run on domain 150 was seen to use
  EXPECT_EQ(p.userUnicast(150, 6), 44923);
}

TEST(ShmPort, DomainFromThePortNumber) {
  EXPECT_EQ(domainOfShmPort("fastrtps_port19910"), 50);  // 7400 + 250 * 50 + 10
  EXPECT_EQ(domainOfShmPort("fastrtps_port19910_el"), 50);
  EXPECT_EQ(domainOfShmPort("sem.fastrtps_port7411_mutex"), 0);
  EXPECT_EQ(domainOfShmPort("fastrtps_0123456789abcdef"), -1);  // a segment
  EXPECT_EQ(domainOfShmPort("fastrtps_port"), -1);
}

class StaleShm : public ::testing::Test {
 protected:
  std::string touch(const std::string& name, size_t bytes = 100) {
    std::ofstream(dir_.file(name)) << std::string(bytes, 'x');
    return dir_.file(name);
  }
  testing::TempDir dir_;
};

TEST_F(StaleShm, OnlyFilesNoProcessUsesAreRemoved) {
  touch("fastrtps_deadbeefdeadbeef", 1000);  // a killed participant's segment
  touch("fastrtps_deadbeefdeadbeef_el");
  // A killed writer's data-sharing pool (profiles with data sharing on, as
  // bench sil's data-sharing bare bus), and a live one's.
  touch("fast_datasharing_01.0f.78.fd.c1.20.74.a8.05.00.00.00_0.0.8.3", 500);
  const std::string live_pool = touch("fast_datasharing_01.0f.78.fd.c1.20.74.a8.05.00.00.00_0.0.7.3");
  const int pool_fd = ::open(live_pool.c_str(), O_RDONLY);
  ASSERT_GE(pool_fd, 0);
  const std::string open_one = touch("fastrtps_0000000000000001");  // held open here
  const int fd = ::open(open_one.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  const std::string mapped = touch("fastrtps_0000000000000002", 4096);  // mapped by a live child, not open
  const pid_t child = ::fork();
  if (child == 0) {
    const int m = ::open(mapped.c_str(), O_RDONLY);
    void* p = ::mmap(nullptr, 4096, PROT_READ, MAP_SHARED, m, 0);
    ::close(m);
    if (p == MAP_FAILED) _exit(1);
    ::pause();
    _exit(0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  touch("unrelated_file");  // not Fast DDS's
  ShmCleanOptions o;
  o.dir = dir_.path().string();
  const ShmCleanResult r = removeStaleSharedMemory(o);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  ::close(fd);
  ::close(pool_fd);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(has(r.removed, "fastrtps_deadbeefdeadbeef"));
  EXPECT_TRUE(has(r.removed, "fastrtps_deadbeefdeadbeef_el"));
  EXPECT_TRUE(has(r.removed, "fast_datasharing_01.0f.78.fd.c1.20.74.a8.05.00.00.00_0.0.8.3"));
  EXPECT_EQ(r.removed.size(), 3u);
  EXPECT_EQ(r.bytes, 1600);
  EXPECT_EQ(r.kept_in_use, 3);
  EXPECT_TRUE(std::filesystem::exists(live_pool));
  EXPECT_TRUE(std::filesystem::exists(open_one));
  EXPECT_TRUE(std::filesystem::exists(mapped));
  EXPECT_TRUE(std::filesystem::exists(dir_.file("unrelated_file")));
  EXPECT_FALSE(std::filesystem::exists(dir_.file("fastrtps_deadbeefdeadbeef")));
}

TEST_F(StaleShm, PortFilesOfADomainAnotherRunHoldsAreKept) {
  DomainLock other = DomainLock::reserve(-1);  // "another live run"
  ASSERT_TRUE(other.held());
  const int d = other.domain();
  const std::string port = "fastrtps_port" + std::to_string(7400 + 250 * d + 10);
  touch(port);
  touch("sem." + port + "_mutex");
  ShmCleanOptions o;
  o.dir = dir_.path().string();
  // In this process the lock is held on another descriptor: domainLocked() sees it as taken.
  EXPECT_TRUE(removeStaleSharedMemory(o).removed.empty());
  o.own_domain = d;  // the caller's own domain: its stale ports go
  EXPECT_EQ(removeStaleSharedMemory(o).removed.size(), 2u);
  touch(port);
  other = DomainLock();  // nobody holds it: stale
  o.own_domain = -1;
  EXPECT_EQ(removeStaleSharedMemory(o).removed.size(), 1u);
  touch(port);
  o.ports = false;  // services sweep segments only
  EXPECT_TRUE(removeStaleSharedMemory(o).removed.empty());
}

TEST_F(StaleShm, DryRunRemovesNothing) {
  touch("fastrtps_deadbeefdeadbeef");
  ShmCleanOptions o;
  o.dir = dir_.path().string();
  o.dry_run = true;
  EXPECT_EQ(removeStaleSharedMemory(o).removed.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir_.file("fastrtps_deadbeefdeadbeef")));
  const ShmUsage u = fastDdsSharedMemory(o.dir);
  EXPECT_EQ(u.files, 1);
  EXPECT_EQ(u.bytes, 100);
}

}  // namespace
}  // namespace holdfast::transport
