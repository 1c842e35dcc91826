// The process-level DDS settings the launcher hands each process: the participant id, the
// discovery peers and the socket buffers ($FLEET_PARTICIPANT_ID, $FLEET_DISCOVERY_PEERS,
// $FLEET_SOCKET_BUFFER_BYTES), and the Discovery Server a tool finds by its bound port. Ports are
// checked by binding them, independently of Fast DDS.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "idl/transport/dds_error.hpp"
#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/run_identity.hpp"

namespace fleet::dds_edge {
namespace {

constexpr int kTestDomain = 137;  // unit tests' own id (tests/multiprocess lists the others)

// A UDP socket bound to 127.0.0.1:port (0: any free port), closed at the end of the scope.
class BoundPort {
 public:
  explicit BoundPort(int port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
    socklen_t size = sizeof address;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &size);
    port_ = ntohs(address.sin_port);
  }
  ~BoundPort() { ::close(fd_); }
  bool bound() const { return bound_; }
  int port() const { return port_; }

 private:
  int fd_;
  bool bound_ = false;
  int port_ = 0;
};

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) ::setenv(name, value, 1); else ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1); else ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ParticipantId, FromTheEnvironmentInRange) {
  {
    ScopedEnv env("FLEET_PARTICIPANT_ID", nullptr);
    EXPECT_FALSE(ResolveParticipantId().has_value());
  }
  {
    ScopedEnv env("FLEET_PARTICIPANT_ID", "119");
    EXPECT_EQ(ResolveParticipantId(), 119);
  }
  for (const char* bad : {"120", "-1", "3x", "x"}) {
    ScopedEnv env("FLEET_PARTICIPANT_ID", bad);
    try {
      ResolveParticipantId();
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("FLEET_PARTICIPANT_ID = '") + bad + "'"), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("[0, 119]"), std::string::npos);
    }
  }
}

TEST(DiscoveryPeers, ACommaSeparatedListOfIds) {
  {
    ScopedEnv env("FLEET_DISCOVERY_PEERS", nullptr);
    EXPECT_TRUE(ResolveDiscoveryPeers().empty());
  }
  {
    ScopedEnv env("FLEET_DISCOVERY_PEERS", "1,2,3");
    EXPECT_EQ(ResolveDiscoveryPeers(), (std::vector<int>{1, 2, 3}));
  }
  for (const char* bad : {"1,,3", "1,200", "1;2", "1,"}) {
    ScopedEnv env("FLEET_DISCOVERY_PEERS", bad);
    EXPECT_THROW(ResolveDiscoveryPeers(), std::invalid_argument) << bad;
  }
}

TEST(SocketBuffers, BytesInRange) {
  {
    ScopedEnv env("FLEET_SOCKET_BUFFER_BYTES", nullptr);
    EXPECT_FALSE(ResolveSocketBufferBytes().has_value());
  }
  {
    ScopedEnv env("FLEET_SOCKET_BUFFER_BYTES", "4194304");
    EXPECT_EQ(ResolveSocketBufferBytes(), 4194304u);
  }
  for (const char* bad : {"1000", "4MiB", "-4194304", "99999999999"}) {
    ScopedEnv env("FLEET_SOCKET_BUFFER_BYTES", bad);
    EXPECT_THROW(ResolveSocketBufferBytes(), std::invalid_argument) << bad;
  }
}

// The participant opens its metatraffic unicast port at the id it was given: 7410 + 250 d + 2 id.
TEST(ParticipantId, TheParticipantListensOnItsIdsPort) {
  constexpr int kId = 57;
  const int port = 7410 + 250 * kTestDomain + 2 * kId;
  ASSERT_TRUE(BoundPort(port).bound()) << "port " << port << " is taken before the test";
  ScopedEnv env("FLEET_PARTICIPANT_ID", "57");
  Participant participant(kTestDomain, "domain_test");
  participant.Enable();
  EXPECT_FALSE(BoundPort(port).bound()) << "nobody listens on port " << port;
  EXPECT_FALSE(BoundPort(port + 1).bound()) << "nobody listens on the user port " << port + 1;
}

TEST(DiscoveryServer, JoinedWhenItsPortIsBound) {
  ScopedEnv server("ROS_DISCOVERY_SERVER", nullptr);
  const BoundPort listening(0);
  ASSERT_TRUE(listening.bound());
  const std::string text = std::to_string(listening.port());
  {
    ScopedEnv port("FLEET_DISCOVERY_PORT", text.c_str());
    EXPECT_EQ(JoinDiscoveryServer(kTestDomain), "127.0.0.1:" + text);
    EXPECT_STREQ(std::getenv("ROS_DISCOVERY_SERVER"), ("127.0.0.1:" + text).c_str());
  }
  ::unsetenv("ROS_DISCOVERY_SERVER");
  {
    int free_port = 0;
    {
      const BoundPort probe(0);
      free_port = probe.port();
    }
    const std::string free_text = std::to_string(free_port);
    ScopedEnv port("FLEET_DISCOVERY_PORT", free_text.c_str());
    EXPECT_FALSE(JoinDiscoveryServer(kTestDomain).has_value());
    EXPECT_EQ(std::getenv("ROS_DISCOVERY_SERVER"), nullptr);
  }
  {
    ScopedEnv port("FLEET_DISCOVERY_PORT", "70000");
    EXPECT_THROW(JoinDiscoveryServer(kTestDomain), DdsError);
  }
  {
    ScopedEnv set("ROS_DISCOVERY_SERVER", "10.0.0.1:11811");  // given: kept as it is
    EXPECT_EQ(JoinDiscoveryServer(kTestDomain), "10.0.0.1:11811");
  }
}

}  // namespace
}  // namespace fleet::dds_edge
