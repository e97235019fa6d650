#include "bench/handoff_chain.h"

#include <array>
#include <boost/asio.hpp>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

namespace mocap::bench {
namespace asio = boost::asio;
using asio::ip::tcp;

namespace {
int64_t NowNs() { return std::chrono::steady_clock::now().time_since_epoch().count(); }
}  // namespace

struct HandOffChain::Impl {
  struct Sender {
    asio::io_context io;
    std::unique_ptr<tcp::socket> socket;
    std::thread thread;
  };
  struct Receiver {
    std::unique_ptr<tcp::socket> socket;
    std::vector<uint8_t> buffer;
  };

  Impl(int n, size_t bytes) : message_bytes(bytes), senders(n), receivers(n) {
    tcp::acceptor acceptor(receiver_io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
    for (int i = 0; i < n; ++i) {
      Sender& s = senders[i];
      s.socket = std::make_unique<tcp::socket>(s.io);
      s.socket->connect(acceptor.local_endpoint());
      s.socket->set_option(tcp::no_delay(true));
      receivers[i].socket = std::make_unique<tcp::socket>(acceptor.accept());
      receivers[i].socket->set_option(tcp::no_delay(true));
      receivers[i].buffer.resize(bytes);
      Read(i);
    }
    for (Sender& s : senders) {
      s.thread = std::thread([&s] {
        auto guard = asio::make_work_guard(s.io);
        s.io.run();
      });
    }
    receiver_thread = std::thread([this] {
      auto guard = asio::make_work_guard(receiver_io);
      receiver_io.run();
    });
    worker = std::thread([this] { Work(); });
  }

  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(mu);
      stop = true;
    }
    cv.notify_all();
    worker.join();
    for (Sender& s : senders) {
      s.io.stop();
      s.thread.join();
    }
    receiver_io.stop();
    receiver_thread.join();
  }

  // The message carries its group's sequence in its first 8 bytes.
  void Read(int i) {
    Receiver& r = receivers[i];
    asio::async_read(
        *r.socket, asio::buffer(r.buffer), [this, i](boost::system::error_code ec, size_t) {
          if (ec) return;
          uint64_t sequence = 0;
          std::memcpy(&sequence, receivers[i].buffer.data(), sizeof sequence);
          bool complete = false;
          {
            std::lock_guard<std::mutex> lock(mu);
            complete = ++arrived[sequence % arrived.size()] == static_cast<int>(senders.size());
            if (complete) {
              arrived[sequence % arrived.size()] = 0;
              ready.push_back(sequence);
            }
          }
          if (complete) cv.notify_one();
          Read(i);
        });
  }

  void Work() {
    std::unique_lock<std::mutex> lock(mu);
    while (true) {
      cv.wait(lock, [this] { return stop || !ready.empty(); });
      if (stop) return;
      const int64_t now = NowNs();
      for (uint64_t sequence : ready)
        latencies.push_back(now - last_stamp_ns[sequence % last_stamp_ns.size()]);
      ready.clear();
      done_cv.notify_all();
    }
  }

  const size_t message_bytes;
  std::vector<Sender> senders;
  asio::io_context receiver_io;
  std::vector<Receiver> receivers;
  std::thread receiver_thread, worker;
  std::mutex mu;
  std::condition_variable cv, done_cv;
  bool stop = false;
  std::array<int, 64> arrived{};            // messages per group in flight, by sequence mod 64
  std::array<int64_t, 64> last_stamp_ns{};  // guarded by mu
  std::vector<uint64_t> ready;
  std::vector<int64_t> latencies;
  uint64_t sent_groups = 0;
};

HandOffChain::HandOffChain(int senders, size_t message_bytes)
    : impl_(std::make_unique<Impl>(senders, message_bytes)) {}

HandOffChain::~HandOffChain() = default;

void HandOffChain::SendGroup(uint64_t sequence) {
  for (auto& s : impl_->senders) {
    auto message = std::make_shared<std::vector<uint8_t>>(impl_->message_bytes);  // as a Frame2D's
    std::memcpy(message->data(), &sequence, sizeof sequence);
    {
      std::lock_guard<std::mutex> lock(impl_->mu);
      impl_->last_stamp_ns[sequence % impl_->last_stamp_ns.size()] = NowNs();
    }
    asio::post(s.io, [&s, message] { asio::write(*s.socket, asio::buffer(*message)); });
  }
  ++impl_->sent_groups;
}

std::vector<int64_t> HandOffChain::Latencies() {
  std::unique_lock<std::mutex> lock(impl_->mu);
  impl_->done_cv.wait_for(lock, std::chrono::seconds(2),
                          [this] { return impl_->latencies.size() >= impl_->sent_groups; });
  return impl_->latencies;
}

}  // namespace mocap::bench
