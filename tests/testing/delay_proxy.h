// Test helper: a TCP proxy on 127.0.0.1 that delays what it forwards, in both directions, in
// place of `tc netem` (which this project's machines' kernels do not have).
//
// Each chunk read from one side is written to the other `delay` +- `jitter` (uniform) after it
// was read, never before an earlier chunk of the same direction (TCP keeps order, so jitter
// delays the chunks behind a late one too). Every `hold_every`-th chunk (0: none) from the
// client is held `hold` longer: how a lost segment looks to the application over TCP (it waits
// for the retransmission). One connection at a time; a new one replaces the old.
// Units: std::chrono durations; the random jitter is seeded, so a run is repeatable up to how
// the kernel splits the stream into chunks. Threading: port() and holds() from any thread.
// Failure: construction throws if it cannot listen; a connection that fails is simply closed.
#pragma once

#include <atomic>
#include <boost/asio.hpp>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

namespace mocap::testing {

class DelayProxy {
 public:
  using Clock = std::chrono::steady_clock;
  struct Options {
    std::chrono::microseconds delay{0};
    std::chrono::microseconds jitter{0};
    int hold_every = 0;  // chunks client -> server
    std::chrono::microseconds hold{0};
    uint32_t seed = 1;
  };

  DelayProxy(uint16_t target_port, Options options)
      : options_(options),
        target_port_(target_port),
        acceptor_(io_, {boost::asio::ip::address_v4::loopback(), 0}),
        port_(acceptor_.local_endpoint().port()) {
    accept_thread_ = std::thread([this] { AcceptLoop(); });
  }

  ~DelayProxy() {
    stopping_ = true;
    {  // unblock the accept with a connection of our own
      boost::asio::io_context io;
      boost::asio::ip::tcp::socket poke(io);
      boost::system::error_code ec;
      poke.connect({boost::asio::ip::address_v4::loopback(), port_}, ec);
      accept_thread_.join();
    }
    std::lock_guard<std::mutex> lock(mu_);
    links_.clear();
  }

  uint16_t port() const { return port_; }
  int holds() const { return holds_; }

 private:
  // One direction of a connection: a reader thread queues chunks with their release time, a
  // writer thread sends each at that time.
  struct Pump {
    struct Chunk {
      Clock::time_point release;
      std::vector<uint8_t> bytes;
    };
    std::mutex mu;
    std::condition_variable cv;
    std::deque<Chunk> chunks;
    bool done = false;
    Clock::time_point last_release{};
    std::thread reader, writer;
  };
  struct Link {
    boost::asio::ip::tcp::socket client, server;
    Pump to_server, to_client;
    explicit Link(boost::asio::io_context& io) : client(io), server(io) {}
    ~Link() {
      boost::system::error_code ec;
      client.shutdown(boost::asio::socket_base::shutdown_both, ec);
      server.shutdown(boost::asio::socket_base::shutdown_both, ec);
      for (Pump* p : {&to_server, &to_client}) {
        {
          std::lock_guard<std::mutex> lock(p->mu);
          p->done = true;
        }
        p->cv.notify_all();
        if (p->reader.joinable()) p->reader.join();
        if (p->writer.joinable()) p->writer.join();
      }
    }
  };

  void AcceptLoop() {
    while (!stopping_) {
      auto link = std::make_unique<Link>(io_);
      boost::system::error_code ec;
      acceptor_.accept(link->client, ec);
      if (ec || stopping_) return;
      link->server.connect({boost::asio::ip::address_v4::loopback(), target_port_}, ec);
      if (ec) continue;
      link->client.set_option(boost::asio::ip::tcp::no_delay(true), ec);
      link->server.set_option(boost::asio::ip::tcp::no_delay(true), ec);
      Start(&link->to_server, &link->client, &link->server, true);
      Start(&link->to_client, &link->server, &link->client, false);
      std::lock_guard<std::mutex> lock(mu_);
      links_.clear();  // the old connection, if any
      links_.push_back(std::move(link));
    }
  }

  void Start(Pump* pump, boost::asio::ip::tcp::socket* from, boost::asio::ip::tcp::socket* to,
             bool from_client) {
    pump->reader = std::thread([this, pump, from, from_client] {
      std::vector<uint8_t> buffer(64 * 1024);
      while (true) {
        boost::system::error_code ec;
        const size_t n = from->read_some(boost::asio::buffer(buffer), ec);
        if (ec || n == 0) break;
        auto release = Clock::now() + Delay();
        if (from_client && options_.hold_every > 0 && ++client_chunks_ % options_.hold_every == 0) {
          release += options_.hold;
          ++holds_;
        }
        std::lock_guard<std::mutex> lock(pump->mu);
        release = std::max(release, pump->last_release);
        pump->last_release = release;
        pump->chunks.push_back({release, {buffer.begin(), buffer.begin() + n}});
        pump->cv.notify_one();
      }
      std::lock_guard<std::mutex> lock(pump->mu);
      pump->done = true;
      pump->cv.notify_one();
    });
    pump->writer = std::thread([pump, to] {
      std::unique_lock<std::mutex> lock(pump->mu);
      while (true) {
        pump->cv.wait(lock, [&] { return pump->done || !pump->chunks.empty(); });
        if (pump->chunks.empty()) return;
        const auto release = pump->chunks.front().release;
        if (Clock::now() < release) {
          pump->cv.wait_until(lock, release);
          continue;
        }
        std::vector<uint8_t> bytes = std::move(pump->chunks.front().bytes);
        pump->chunks.pop_front();
        lock.unlock();
        boost::system::error_code ec;
        boost::asio::write(*to, boost::asio::buffer(bytes), ec);
        lock.lock();
        if (ec) return;
      }
    });
  }

  std::chrono::microseconds Delay() {
    std::lock_guard<std::mutex> lock(rng_mu_);
    std::uniform_int_distribution<int64_t> jitter(-options_.jitter.count(),
                                                  options_.jitter.count());
    return std::max(std::chrono::microseconds(0),
                    options_.delay + std::chrono::microseconds(jitter(rng_)));
  }

  const Options options_;
  const uint16_t target_port_;
  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  const uint16_t port_;
  std::atomic<bool> stopping_{false};
  std::atomic<int> holds_{0};
  std::atomic<uint64_t> client_chunks_{0};
  std::mutex rng_mu_;
  std::mt19937 rng_{options_.seed};
  std::mutex mu_;
  std::vector<std::unique_ptr<Link>> links_;
  std::thread accept_thread_;
};

}  // namespace mocap::testing
