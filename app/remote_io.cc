#include "app/remote_io.h"

#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace app {

using ibr::Status;
using ibr::StatusCode;

MessageSocket::MessageSocket(int fd, uint32_t maxIncomingPayload, int timeoutSeconds)
    : fd_(fd), parser_(maxIncomingPayload) {
  timeval tv{timeoutSeconds, 0};
  setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
}

MessageSocket::~MessageSocket() {
  if (fd_ >= 0) ::close(fd_);
}

Status MessageSocket::Send(codec::MessageType type, std::span<const uint8_t> payload) {
  std::vector<uint8_t> bytes = codec::FrameMessage(type, payload);
  size_t sent = 0;
  while (sent < bytes.size()) {
    ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      return Status(StatusCode::kIoError,
                    std::string("send failed: ") + (n < 0 ? std::strerror(errno) : "closed"));
    sent += static_cast<size_t>(n);
  }
  bytesOut_ += bytes.size();
  return Status::Ok();
}

ibr::StatusOr<codec::Message> MessageSocket::ReceiveBuffered() { return parser_.Next(); }

ibr::StatusOr<codec::Message> MessageSocket::Receive() {
  uint8_t buf[1 << 16];
  while (true) {
    auto m = parser_.Next();
    if (m.ok() || m.status().code() != StatusCode::kNeedMoreBytes) return m;
    ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) return Status(StatusCode::kIoError, "connection closed");
    if (n < 0)
      return Status(StatusCode::kIoError,
                    errno == EAGAIN || errno == EWOULDBLOCK ? "timed out waiting for data"
                                                            : std::string(std::strerror(errno)));
    bytesIn_ += static_cast<uint64_t>(n);
    parser_.Feed({buf, static_cast<size_t>(n)});
  }
}

bool SplitAddress(const std::string& address, std::string* host, int* port) {
  auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  *host = address.substr(0, colon);
  try {
    size_t used = 0;
    *port = std::stoi(address.substr(colon + 1), &used);
    return used == address.size() - colon - 1 && *port >= 0 && *port <= 65535;
  } catch (...) {
    return false;
  }
}

ibr::StatusOr<std::string> ReadToken(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, "cannot read the token file " + file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string token = ss.str();
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r')) token.pop_back();
  if (token.empty()) return Status(StatusCode::kInvalidArgument, file + ": the token is empty");
  if (token.size() > codec::kMaxTokenBytes)
    return Status(StatusCode::kInvalidArgument, file + ": the token is over 256 bytes");
  return token;
}

}  // namespace app
