// Message I/O over TCP, optionally TLS (asio and asio's OpenSSL support), every operation with
// a deadline: what `ibrac serve` sessions, `ibrac connect`, the load benchmark and the GUI use.
// Asio stays in remote_io.cc.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "codec/net_message.h"

namespace app {

struct ClientTls {
  bool enabled = false;
  std::string caFile;  // trust this certificate (PEM); empty: the system's trust store
};
struct ServerTls {
  std::string certFile, keyFile;  // both empty: plain TCP
  bool enabled() const { return !certFile.empty(); }
};

class MessageSocket {
 public:
  ~MessageSocket();
  MessageSocket(const MessageSocket&) = delete;
  MessageSocket& operator=(const MessageSocket&) = delete;

  // TCP connect to HOST:PORT, then the TLS handshake (server certificate and host name
  // verified) when enabled; each within `timeoutSeconds`.
  static ibr::StatusOr<std::unique_ptr<MessageSocket>> Connect(const std::string& address,
                                                               const ClientTls& tls,
                                                               uint32_t maxIncomingPayload,
                                                               int timeoutSeconds);
  // The server side of TLS on an accepted socket (nothing for plain TCP).
  ibr::Status ServerHandshake();

  ibr::Status Send(codec::MessageType type, std::span<const uint8_t> payload);
  // Blocks for the next whole message, at most the timeout for all of it (a client that
  // trickles bytes is cut off). kIoError on a timeout, a closed
  // connection or a socket error; the parser's errors otherwise.
  ibr::StatusOr<codec::Message> Receive();
  // The next message only if its bytes have already arrived (no waiting): kNeedMoreBytes if not.
  ibr::StatusOr<codec::Message> ReceiveBuffered();
  uint64_t bytesIn() const { return bytesIn_; }
  uint64_t bytesOut() const { return bytesOut_; }
  bool tls() const;
  // Shuts the connection down from any thread: a Receive blocked in another thread returns.
  void Abort();

  struct Impl;

 private:
  friend class MessageListener;
  MessageSocket(std::unique_ptr<Impl> impl, uint32_t maxIncomingPayload);
  ibr::Status ReadSome(std::chrono::steady_clock::time_point deadline);
  std::unique_ptr<Impl> impl_;
  codec::MessageParser parser_;
  uint64_t bytesIn_ = 0, bytesOut_ = 0;
};

class MessageListener {
 public:
  ~MessageListener();
  static ibr::StatusOr<std::unique_ptr<MessageListener>> Open(const std::string& address,
                                                              const ServerTls& tls);
  int port() const;
  // Blocks for the next TCP connection. Its TLS handshake is the session's (ServerHandshake),
  // so a slow client cannot hold up the others.
  ibr::StatusOr<std::unique_ptr<MessageSocket>> Accept(uint32_t maxIncomingPayload,
                                                       int timeoutSeconds);

 private:
  struct Impl;
  explicit MessageListener(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// "host:port" to its parts; false when malformed.
bool SplitAddress(const std::string& address, std::string* host, int* port);
// The token in a file, without a trailing newline. Fails when missing, empty or over 256 bytes.
ibr::StatusOr<std::string> ReadToken(const std::string& file);

}  // namespace app
