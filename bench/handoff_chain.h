// The floor under BM_LoopbackLatency: the same threads and hand-offs with no mocap work in them.
//
// N sender threads (one io_context each, as each ServerLink has) are posted a message by the
// caller; each writes it (`message_bytes`, the size of a 41-point Frame2D) over its own loopback
// TCP connection to one receiver thread (one io_context, as the server's network thread), which
// counts the group's messages under a mutex and wakes one worker thread (a condition variable,
// as the pipeline) when all N arrived. Latency: the worker's wake-up minus the time the caller
// stamped just before posting the group's last message; steady clock, ns.
// Threading: Send and Latencies from one thread; the rest is internal. Throws on a socket error.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace mocap::bench {

class HandOffChain {
 public:
  HandOffChain(int senders, size_t message_bytes);
  ~HandOffChain();
  HandOffChain(const HandOffChain&) = delete;
  HandOffChain& operator=(const HandOffChain&) = delete;

  // Posts one message of group `sequence` to every sender, stamping each just before its post.
  void SendGroup(uint64_t sequence);
  // Waits until every group sent so far reached the worker (at most 2 s), then returns the
  // latencies in ns, one per group, in order.
  std::vector<int64_t> Latencies();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocap::bench
