#include "event_queue.h"

namespace pkm::cell {

EventQueue::EventQueue(std::size_t capacity) {
  std::size_t size = 2;
  while (size < capacity) size *= 2;
  slots_ = std::make_unique<Slot[]>(size);
  mask_ = size - 1;
  for (std::size_t i = 0; i < size; ++i) slots_[i].sequence.store(i, std::memory_order_relaxed);
}

bool EventQueue::push(const msg::Event& event) noexcept {
  std::size_t position = enqueue_.load(std::memory_order_relaxed);
  for (;;) {
    Slot& slot = slots_[position & mask_];
    const std::size_t sequence = slot.sequence.load(std::memory_order_acquire);
    const auto difference =
        static_cast<std::ptrdiff_t>(sequence) - static_cast<std::ptrdiff_t>(position);
    if (difference == 0) {
      if (enqueue_.compare_exchange_weak(position, position + 1, std::memory_order_relaxed)) {
        slot.event = event;  // fixed-size fields: no allocation
        slot.sequence.store(position + 1, std::memory_order_release);
        bell_.fetch_add(1, std::memory_order_release);
        bell_.notify_one();
        return true;
      }
    } else if (difference < 0) {
      dropped_.fetch_add(1, std::memory_order_relaxed);  // full
      return false;
    } else {
      position = enqueue_.load(std::memory_order_relaxed);
    }
  }
}

bool EventQueue::pop(msg::Event& event) noexcept {
  std::size_t position = dequeue_.load(std::memory_order_relaxed);
  for (;;) {
    Slot& slot = slots_[position & mask_];
    const std::size_t sequence = slot.sequence.load(std::memory_order_acquire);
    const auto difference =
        static_cast<std::ptrdiff_t>(sequence) - static_cast<std::ptrdiff_t>(position + 1);
    if (difference == 0) {
      if (dequeue_.compare_exchange_weak(position, position + 1, std::memory_order_relaxed)) {
        event = slot.event;
        slot.sequence.store(position + mask_ + 1, std::memory_order_release);
        return true;
      }
    } else if (difference < 0) {
      return false;  // empty
    } else {
      position = dequeue_.load(std::memory_order_relaxed);
    }
  }
}

std::uint32_t EventQueue::wait(std::uint32_t seen) noexcept {
  bell_.wait(seen, std::memory_order_acquire);
  return bell_.load(std::memory_order_acquire);
}

void EventQueue::wake() noexcept {
  bell_.fetch_add(1, std::memory_order_release);
  bell_.notify_all();
}

}  // namespace pkm::cell
