// LinkShaper: an in-process TCP relay that behaves like a link of limited rate and fixed delay.
#include <asio.hpp>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include <sys/socket.h>

#include "app/remote/remote_client.h"

namespace app {

using Clock = std::chrono::steady_clock;

namespace {

// One direction: a reader stamps each packet with the time it leaves the link (serialised at
// the rate after the packets before it, then the delay); a writer delivers it then.
class Pipe {
 public:
  Pipe(int from, int to, double bytesPerSecond, double delayMs)
      : from_(from),
        to_(to),
        rate_(bytesPerSecond),
        delay_(std::chrono::microseconds(static_cast<int64_t>(delayMs * 1000))) {
    reader_ = std::thread([this] { Read(); });
    writer_ = std::thread([this] { Write(); });
  }
  ~Pipe() {
    reader_.join();
    writer_.join();
  }

 private:
  struct Packet {
    Clock::time_point due;
    std::vector<uint8_t> bytes;  // empty: the end of the stream
  };
  void Read() {
    Clock::time_point linkFree = Clock::now();
    uint8_t buf[1448];
    while (true) {
      ssize_t n = ::recv(from_, buf, sizeof(buf), 0);
      Clock::time_point now = Clock::now();
      Packet p;
      if (n > 0) {
        linkFree = std::max(linkFree, now) + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(n / rate_));
        p.bytes.assign(buf, buf + n);
      }
      p.due = std::max(linkFree, now) + delay_;
      {
        std::lock_guard lock(mutex_);
        queue_.push_back(std::move(p));
      }
      ready_.notify_one();
      if (n <= 0) return;
    }
  }
  void Write() {
    while (true) {
      Packet p;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty(); });
        p = std::move(queue_.front());
        queue_.pop_front();
      }
      std::this_thread::sleep_until(p.due);
      if (p.bytes.empty()) {
        ::shutdown(to_, SHUT_WR);
        return;
      }
      size_t sent = 0;
      while (sent < p.bytes.size()) {
        ssize_t n = ::send(to_, p.bytes.data() + sent, p.bytes.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) {
          ::shutdown(from_, SHUT_RD);  // the reader ends; drain what it queued
          break;
        }
        sent += static_cast<size_t>(n);
      }
    }
  }
  int from_, to_;
  double rate_;
  Clock::duration delay_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Packet> queue_;
  std::thread reader_, writer_;
};

}  // namespace

struct LinkShaper::Impl {
  asio::io_context io;
  asio::ip::tcp::acceptor acceptor{io};
  asio::ip::tcp::socket client{io}, server{io};
  std::string target;
  double bytesPerSecond = 0, delayMs = 0;
  std::thread relay;
  std::atomic<bool> stopping{false};

  void Run() {
    std::error_code ec;
    acceptor.accept(client, ec);
    if (ec || stopping) return;
    auto colon = target.rfind(':');
    asio::ip::tcp::resolver resolver(io);
    auto endpoints = resolver.resolve(target.substr(0, colon), target.substr(colon + 1), ec);
    if (!ec) asio::connect(server, endpoints, ec);
    if (ec) return;  // the client sees its connection close
    client.set_option(asio::ip::tcp::no_delay(true), ec);
    server.set_option(asio::ip::tcp::no_delay(true), ec);
    Pipe up(client.native_handle(), server.native_handle(), bytesPerSecond, delayMs);
    Pipe down(server.native_handle(), client.native_handle(), bytesPerSecond, delayMs);
  }
};

LinkShaper::LinkShaper(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

LinkShaper::~LinkShaper() {
  impl_->stopping = true;
  // Unblock whatever waits: the acceptor, or both pipes' readers.
  ::shutdown(impl_->acceptor.native_handle(), SHUT_RDWR);
  if (impl_->client.is_open()) ::shutdown(impl_->client.native_handle(), SHUT_RDWR);
  if (impl_->server.is_open()) ::shutdown(impl_->server.native_handle(), SHUT_RDWR);
  impl_->relay.join();
}

ibr::StatusOr<std::unique_ptr<LinkShaper>> LinkShaper::Start(const std::string& target,
                                                             double megabitsPerSecond,
                                                             double delayMs) {
  std::string host;
  int port = 0;
  if (!SplitAddress(target, &host, &port) || port == 0)
    return ibr::Status(ibr::StatusCode::kInvalidArgument, "the address must be HOST:PORT");
  if (!(megabitsPerSecond > 0) || !(delayMs >= 0) || delayMs > 10000)
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the link needs a rate > 0 and a delay of 0 to 10000 ms");
  auto impl = std::make_unique<Impl>();
  impl->target = target;
  impl->bytesPerSecond = megabitsPerSecond * 1e6 / 8;
  impl->delayMs = delayMs;
  std::error_code ec;
  asio::ip::tcp::endpoint local(asio::ip::make_address("127.0.0.1"), 0);
  impl->acceptor.open(local.protocol(), ec);
  if (!ec) impl->acceptor.bind(local, ec);
  if (!ec) impl->acceptor.listen(1, ec);
  if (ec) return ibr::Status(ibr::StatusCode::kIoError, "link shaper: " + ec.message());
  Impl* raw = impl.get();
  impl->relay = std::thread([raw] { raw->Run(); });
  return std::unique_ptr<LinkShaper>(new LinkShaper(std::move(impl)));
}

std::string LinkShaper::address() const {
  return "127.0.0.1:" + std::to_string(impl_->acceptor.local_endpoint().port());
}

}  // namespace app
