// Blocking message I/O on a connected socket, with the socket's own timeouts (SO_RCVTIMEO,
// SO_SNDTIMEO): what both `ibrac serve` sessions and `ibrac connect` use.
#pragma once

#include <string>

#include "codec/net_message.h"

namespace app {

class MessageSocket {
 public:
  // Takes ownership of a connected socket descriptor.
  MessageSocket(int fd, uint32_t maxIncomingPayload, int timeoutSeconds);
  ~MessageSocket();
  MessageSocket(const MessageSocket&) = delete;
  MessageSocket& operator=(const MessageSocket&) = delete;
  ibr::Status Send(codec::MessageType type, std::span<const uint8_t> payload);
  // Blocks for the next whole message. kIoError on a timeout, a closed connection or a
  // socket error; the parser's errors otherwise.
  ibr::StatusOr<codec::Message> Receive();
  // The next message only if it has already arrived whole (no waiting): kNeedMoreBytes if not.
  ibr::StatusOr<codec::Message> ReceiveBuffered();
  uint64_t bytesIn() const { return bytesIn_; }
  uint64_t bytesOut() const { return bytesOut_; }

 private:
  int fd_;
  codec::MessageParser parser_;
  uint64_t bytesIn_ = 0, bytesOut_ = 0;
};

// "host:port" to its parts; false when malformed.
bool SplitAddress(const std::string& address, std::string* host, int* port);
// The token in a file, without a trailing newline. Fails when missing, empty or over 256 bytes.
ibr::StatusOr<std::string> ReadToken(const std::string& file);

}  // namespace app
