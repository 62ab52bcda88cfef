#include "app/remote/remote_io.h"

#include <sys/socket.h>

#include <asio.hpp>
#include <asio/ssl.hpp>
#include <fstream>
#include <optional>
#include <sstream>

namespace app {

using ibr::Status;
using ibr::StatusCode;
using Tcp = asio::ip::tcp;

struct MessageSocket::Impl {
  asio::io_context io;
  Tcp::socket tcp{io};
  std::shared_ptr<asio::ssl::context> context;  // outlives `tls`
  std::unique_ptr<asio::ssl::stream<Tcp::socket&>> tls;
  std::chrono::milliseconds timeout{30000};
  bool broken = false;

  // Runs one asynchronous operation until it completes or the deadline passes. On the deadline
  // the connection is closed (its state is unknown) and `timed_out` returned.
  template <class Start>
  std::error_code Run(Start start, size_t* transferred = nullptr,
                      std::optional<std::chrono::steady_clock::duration> limit = std::nullopt) {
    if (broken) return asio::error::not_connected;
    std::optional<std::error_code> done;
    start([&](const std::error_code& ec, auto... n) {
      done = ec;
      if (transferred) ((*transferred = n), ...);
    });
    io.restart();
    io.run_for(limit ? *limit : std::chrono::steady_clock::duration(timeout));
    if (done) return *done;
    std::error_code ignored;
    tcp.cancel(ignored);
    tcp.close(ignored);
    io.restart();
    io.run();  // the operation ends with operation_aborted
    broken = true;
    return asio::error::timed_out;
  }
};

namespace {
std::string Describe(const std::error_code& ec) {
  if (ec == asio::error::timed_out) return "timed out";
  if (ec == asio::error::eof) return "connection closed";
  return ec.message();
}
}  // namespace

MessageSocket::MessageSocket(std::unique_ptr<Impl> impl, uint32_t maxIncomingPayload)
    : impl_(std::move(impl)), parser_(maxIncomingPayload) {}

MessageSocket::~MessageSocket() {
  std::error_code ignored;
  impl_->tcp.shutdown(Tcp::socket::shutdown_both, ignored);
  impl_->tcp.close(ignored);
}

bool MessageSocket::tls() const { return impl_->tls != nullptr; }

void MessageSocket::Abort() { ::shutdown(impl_->tcp.native_handle(), SHUT_RDWR); }

ibr::StatusOr<std::unique_ptr<MessageSocket>> MessageSocket::Connect(const std::string& address,
                                                                     const ClientTls& tls,
                                                                     uint32_t maxIncomingPayload,
                                                                     int timeoutSeconds) {
  std::string host;
  int port = 0;
  if (!SplitAddress(address, &host, &port) || port == 0)
    return Status(StatusCode::kInvalidArgument, "the address must be HOST:PORT");
  auto impl = std::make_unique<Impl>();
  impl->timeout = std::chrono::seconds(timeoutSeconds);
  std::error_code ec;
  Tcp::resolver resolver(impl->io);
  auto endpoints = resolver.resolve(host, std::to_string(port), ec);
  if (ec) return Status(StatusCode::kIoError, "cannot resolve " + host + ": " + ec.message());
  ec = impl->Run([&](auto handler) {
    asio::async_connect(
        impl->tcp, endpoints,
        [handler](const std::error_code& e, const Tcp::endpoint&) mutable { handler(e); });
  });
  if (ec) return Status(StatusCode::kIoError, "cannot connect to " + address + ": " + Describe(ec));
  impl->tcp.set_option(Tcp::no_delay(true), ec);
  if (tls.enabled) {
    try {
      impl->context = std::make_shared<asio::ssl::context>(asio::ssl::context::tls_client);
      impl->context->set_options(asio::ssl::context::default_workarounds |
                                 asio::ssl::context::no_sslv2 | asio::ssl::context::no_sslv3 |
                                 asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1);
      if (tls.caFile.empty())
        impl->context->set_default_verify_paths();
      else
        impl->context->load_verify_file(tls.caFile);
    } catch (const std::system_error& e) {
      return Status(StatusCode::kInvalidArgument,
                    "TLS: cannot use " + tls.caFile + ": " + e.code().message());
    }
    impl->tls = std::make_unique<asio::ssl::stream<Tcp::socket&>>(impl->tcp, *impl->context);
    impl->tls->set_verify_mode(asio::ssl::verify_peer);
    impl->tls->set_verify_callback(asio::ssl::host_name_verification(host));
    std::error_code isAddress;
    asio::ip::make_address(host, isAddress);
    if (isAddress) SSL_set_tlsext_host_name(impl->tls->native_handle(), host.c_str());
    ec = impl->Run(
        [&](auto handler) { impl->tls->async_handshake(asio::ssl::stream_base::client, handler); });
    if (ec)
      return Status(StatusCode::kIoError,
                    "TLS handshake with " + address + " failed: " + Describe(ec));
  }
  return std::unique_ptr<MessageSocket>(new MessageSocket(std::move(impl), maxIncomingPayload));
}

Status MessageSocket::ServerHandshake() {
  if (!impl_->tls) return Status::Ok();
  auto ec = impl_->Run(
      [&](auto handler) { impl_->tls->async_handshake(asio::ssl::stream_base::server, handler); });
  if (ec) return Status(StatusCode::kIoError, "TLS handshake failed: " + Describe(ec));
  return Status::Ok();
}

Status MessageSocket::Send(codec::MessageType type, std::span<const uint8_t> payload) {
  std::vector<uint8_t> bytes = codec::FrameMessage(type, payload);
  auto ec = impl_->Run([&](auto handler) {
    if (impl_->tls)
      asio::async_write(*impl_->tls, asio::buffer(bytes), handler);
    else
      asio::async_write(impl_->tcp, asio::buffer(bytes), handler);
  });
  if (ec) return Status(StatusCode::kIoError, "send failed: " + Describe(ec));
  bytesOut_ += bytes.size();
  return Status::Ok();
}

Status MessageSocket::ReadSome(std::chrono::steady_clock::time_point deadline) {
  uint8_t buf[1 << 16];
  size_t n = 0;
  auto ec = impl_->Run(
      [&](auto handler) {
        if (impl_->tls)
          impl_->tls->async_read_some(asio::buffer(buf), handler);
        else
          impl_->tcp.async_read_some(asio::buffer(buf), handler);
      },
      &n,
      std::max(deadline - std::chrono::steady_clock::now(),
               std::chrono::steady_clock::duration(0)));
  if (ec)
    return Status(StatusCode::kIoError,
                  Describe(ec) == "timed out" ? "timed out waiting for data" : Describe(ec));
  bytesIn_ += n;
  parser_.Feed({buf, n});
  return Status::Ok();
}

ibr::StatusOr<codec::Message> MessageSocket::Receive() {
  // The whole message within the timeout, however its bytes trickle in.
  const auto deadline = std::chrono::steady_clock::now() + impl_->timeout;
  while (true) {
    auto m = parser_.Next();
    if (m.ok() || m.status().code() != StatusCode::kNeedMoreBytes) return m;
    if (auto s = ReadSome(deadline); !s.ok()) return s;
  }
}

ibr::StatusOr<codec::Message> MessageSocket::ReceiveBuffered() {
  const auto deadline = std::chrono::steady_clock::now() + impl_->timeout;
  while (true) {
    auto m = parser_.Next();
    if (m.ok() || m.status().code() != StatusCode::kNeedMoreBytes) return m;
    std::error_code ec;
    size_t waiting = impl_->broken ? 0 : impl_->tcp.available(ec);
    if (ec || waiting == 0) return m;
    if (auto s = ReadSome(deadline); !s.ok()) return s;
  }
}

struct MessageListener::Impl {
  asio::io_context io;
  Tcp::acceptor acceptor{io};
  std::shared_ptr<asio::ssl::context> context;
};

MessageListener::MessageListener(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MessageListener::~MessageListener() = default;

ibr::StatusOr<std::unique_ptr<MessageListener>> MessageListener::Open(const std::string& address,
                                                                      const ServerTls& tls) {
  std::string host;
  int port = 0;
  if (!SplitAddress(address, &host, &port))
    return Status(StatusCode::kInvalidArgument, "the listen address must be HOST:PORT");
  auto impl = std::make_unique<Impl>();
  if (tls.enabled()) {
    if (tls.keyFile.empty())
      return Status(StatusCode::kInvalidArgument, "a TLS certificate needs its private key");
    try {
      impl->context = std::make_shared<asio::ssl::context>(asio::ssl::context::tls_server);
      impl->context->set_options(asio::ssl::context::default_workarounds |
                                 asio::ssl::context::no_sslv2 | asio::ssl::context::no_sslv3 |
                                 asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1 |
                                 asio::ssl::context::single_dh_use);
      impl->context->use_certificate_chain_file(tls.certFile);
      impl->context->use_private_key_file(tls.keyFile, asio::ssl::context::pem);
    } catch (const std::system_error& e) {
      return Status(StatusCode::kInvalidArgument, "TLS: cannot use " + tls.certFile + " / " +
                                                      tls.keyFile + ": " + e.code().message());
    }
  }
  std::error_code ec;
  auto ip = asio::ip::make_address(host, ec);
  if (ec)
    return Status(StatusCode::kInvalidArgument, "the listen address is not an IP address: " + host);
  Tcp::endpoint endpoint(ip, static_cast<unsigned short>(port));
  impl->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl->acceptor.set_option(Tcp::acceptor::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(endpoint, ec);
  if (!ec) impl->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) return Status(StatusCode::kIoError, "cannot listen on " + address + ": " + ec.message());
  return std::unique_ptr<MessageListener>(new MessageListener(std::move(impl)));
}

int MessageListener::port() const { return impl_->acceptor.local_endpoint().port(); }

ibr::StatusOr<std::unique_ptr<MessageSocket>> MessageListener::Accept(uint32_t maxIncomingPayload,
                                                                      int timeoutSeconds) {
  Tcp::socket accepted(impl_->io);
  std::error_code ec;
  impl_->acceptor.accept(accepted, ec);
  if (ec) return Status(StatusCode::kIoError, "accept failed: " + ec.message());
  auto impl = std::make_unique<MessageSocket::Impl>();
  impl->timeout = std::chrono::seconds(timeoutSeconds);
  auto protocol = accepted.local_endpoint(ec).protocol();
  impl->tcp.assign(protocol, accepted.release(), ec);
  if (ec) return Status(StatusCode::kIoError, "accept failed: " + ec.message());
  impl->tcp.set_option(Tcp::no_delay(true), ec);
  if (impl_->context) {
    impl->context = impl_->context;
    impl->tls = std::make_unique<asio::ssl::stream<Tcp::socket&>>(impl->tcp, *impl->context);
  }
  return std::unique_ptr<MessageSocket>(new MessageSocket(std::move(impl), maxIncomingPayload));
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
