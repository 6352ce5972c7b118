#pragma once
// Events handed from a node's real-time cycle to its reporter thread, which publishes and logs
// them (a DDS write of a reliable topic and a log line take locks and may allocate: not in the
// cycle). A bounded queue of preallocated msg::Event slots (D. Vyukov's bounded MPMC queue: a
// sequence number per slot), so that any thread may raise; the reporter sleeps on a futex word
// (std::atomic::wait) that push() rings. RT: push() allocates nothing, takes no lock and throws
// nothing (one FUTEX_WAKE syscall when the reporter sleeps). Full: the event is counted as
// dropped, and the reporter says how many.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <pkm/msg/pkm_msgs.h>

namespace pkm::cell {

class EventQueue {
 public:
  /// `capacity`: a power of two ≥ 2 (rounded up).
  explicit EventQueue(std::size_t capacity);

  /// RT. Queues a copy of `event`; false (counted in dropped()) when full.
  bool push(const msg::Event& event) noexcept;
  /// Takes the oldest event; false when empty.
  bool pop(msg::Event& event) noexcept;
  /// Sleeps until push() or wake() after the `seen` ring (0 to start), and returns the newest.
  std::uint32_t wait(std::uint32_t seen) noexcept;
  /// Wakes the sleeper in wait() (to stop it).
  void wake() noexcept;
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    std::atomic<std::size_t> sequence;
    msg::Event event;
  };
  std::unique_ptr<Slot[]> slots_;
  std::size_t mask_;
  alignas(64) std::atomic<std::size_t> enqueue_{0};
  alignas(64) std::atomic<std::size_t> dequeue_{0};
  alignas(64) std::atomic<std::uint32_t> bell_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace pkm::cell
