#pragma once
// A port no one listens on now (the kernel's pick for an ephemeral bind on 127.0.0.1), for one test
// run's rendezvous. Shared by the distributed unit tests and the CLI tests.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>

namespace n3dmm::testing {

inline int freePort() {
  const int socket = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof address;
  if (::bind(socket, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::getsockname(socket, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    ::close(socket);
    throw std::runtime_error("no free port on 127.0.0.1");
  }
  ::close(socket);
  return ntohs(address.sin_port);
}

}  // namespace n3dmm::testing
