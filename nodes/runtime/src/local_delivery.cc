#include "local_delivery.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <stdexcept>
#include <thread>
#include <tuple>

namespace pkm::runtime::detail {

namespace {
std::size_t aligned(std::size_t n) {
  constexpr std::size_t a = alignof(std::max_align_t);
  return (n + a - 1) / a * a;
}
}  // namespace

LocalQueue::LocalQueue(std::size_t capacity, std::size_t record_size)
    : capacity_(std::max<std::size_t>(capacity, 1)),
      record_size_(record_size),
      stride_(aligned(record_size)),
      cells_(capacity_ + 1),
      storage_(cells_.size() * stride_) {
  for (std::size_t i = 0; i < cells_.size(); ++i) cells_[i].sequence.store(i);
}

// A cell is free for position p when its sequence is p, holds position p's record when it is
// p + 1; a pop of p hands it to position p + cells. With one cell the two states would be the
// same number (a push on a full queue taken for a free cell, then a pop that never finds its
// record: seen, a reader spinning for ever), so there is always one cell more than the
// capacity, and push makes room first.
bool LocalQueue::try_push(const void* record, std::uint64_t writer) noexcept {
  std::size_t pos = enqueue_.load(std::memory_order_relaxed);
  for (;;) {
    Cell& cell = cells_[pos % cells_.size()];
    const std::size_t seq = cell.sequence.load(std::memory_order_acquire);
    const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos);
    if (diff == 0) {
      if (enqueue_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
        std::memcpy(bytes(pos % cells_.size()), record, record_size_);
        cell.writer = writer;
        cell.sequence.store(pos + 1, std::memory_order_release);
        return true;
      }
    } else if (diff < 0) {
      return false;  // full
    } else {
      pos = enqueue_.load(std::memory_order_relaxed);
    }
  }
}

bool LocalQueue::try_pop(void* record, std::uint64_t* writer) noexcept {
  std::size_t pos = dequeue_.load(std::memory_order_relaxed);
  for (;;) {
    Cell& cell = cells_[pos % cells_.size()];
    const std::size_t seq = cell.sequence.load(std::memory_order_acquire);
    const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos + 1);
    if (diff == 0) {
      if (dequeue_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
        if (record) std::memcpy(record, bytes(pos % cells_.size()), record_size_);
        if (writer) *writer = cell.writer;
        cell.sequence.store(pos + cells_.size(), std::memory_order_release);
        return true;
      }
    } else if (diff < 0) {
      return false;  // empty
    } else {
      pos = dequeue_.load(std::memory_order_relaxed);
    }
  }
}

void LocalQueue::push(const void* record, std::uint64_t writer) noexcept {
  for (;;) {
    // Keep-last: at most capacity records, the oldest dropped to make room.
    while (enqueue_.load() - dequeue_.load() >= capacity_)
      if (try_pop(nullptr, nullptr)) dropped_.fetch_add(1, std::memory_order_relaxed);
    if (try_push(record, writer)) return;
  }
}

bool LocalQueue::pop(void* record, std::uint64_t& writer) noexcept {
  return try_pop(record, &writer);
}

void LocalChannel::add_reader(LocalSink* reader) {
  std::lock_guard<std::mutex> l(lock_);
  auto free = std::find_if(readers_.begin(), readers_.end(),
                           [](const auto& slot) { return slot.load() == nullptr; });
  if (free == readers_.end())
    throw std::runtime_error("more than " + std::to_string(kMaxReaders) +
                             " readers of one topic in one process");
  for (const auto& w : writers_) reader->local_writer_matched(w.id, w.guid.data());
  free->store(reader);
  reader_count_.fetch_add(1);
}

void LocalChannel::remove_reader(LocalSink* reader) {
  {
    std::lock_guard<std::mutex> l(lock_);
    for (auto& slot : readers_)
      if (slot.load() == reader) {
        slot.store(nullptr);
        reader_count_.fetch_sub(1);
      }
  }
  // A writer that saw the reader before it was taken out counted itself in first (seq_cst:
  // its increment comes before its load of the slot, our store before this load).
  while (in_flight_.load() != 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
}

void LocalChannel::add_writer(const WriterInfo& writer) {
  std::lock_guard<std::mutex> l(lock_);
  writers_.push_back(writer);
  for (auto& slot : readers_)
    if (LocalSink* r = slot.load()) r->local_writer_matched(writer.id, writer.guid.data());
}

void LocalChannel::remove_writer(std::uint64_t writer) {
  std::lock_guard<std::mutex> l(lock_);
  writers_.erase(std::remove_if(writers_.begin(), writers_.end(),
                                [&](const WriterInfo& w) { return w.id == writer; }),
                 writers_.end());
  for (auto& slot : readers_)
    if (LocalSink* r = slot.load()) r->local_writer_gone(writer);
}

void LocalChannel::deliver(const void* record, std::uint64_t writer) noexcept {
  if (reader_count_.load(std::memory_order_acquire) == 0) return;
  in_flight_.fetch_add(1);
  for (auto& slot : readers_)
    if (LocalSink* r = slot.load()) r->deliver(record, writer);
  in_flight_.fetch_sub(1);
}

int LocalChannel::writers() const {
  std::lock_guard<std::mutex> l(lock_);
  return static_cast<int>(writers_.size());
}

bool LocalChannel::writer_guid(std::uint64_t id, std::array<unsigned char, 16>& guid) const {
  std::lock_guard<std::mutex> l(lock_);
  for (const auto& w : writers_)
    if (w.id == id) {
      guid = w.guid;
      return true;
    }
  return false;
}

std::shared_ptr<LocalChannel> local_channel(int domain, const std::string& topic,
                                            const std::string& type_name) {
  static std::mutex lock;
  static std::map<std::tuple<int, std::string, std::string>, std::weak_ptr<LocalChannel>> channels;
  std::lock_guard<std::mutex> l(lock);
  auto& slot = channels[{domain, topic, type_name}];
  std::shared_ptr<LocalChannel> channel = slot.lock();
  if (!channel) {
    channel = std::make_shared<LocalChannel>();
    slot = channel;
  }
  return channel;
}

bool local_delivery_enabled() {
  static const bool on = [] {
    const char* e = std::getenv("PKM_LOCAL_DELIVERY");
    return !(e && std::strcmp(e, "dds") == 0);
  }();
  return on;
}

}  // namespace pkm::runtime::detail
