#pragma once
// Intra-process delivery of the loop topics (state, effort, command) between the components of
// one process (issue 27): a writer hands its sample — in the fixed-size C form the Cyclone
// backend already converts to — to every reader of the topic in the process, in the writer's
// thread, with no serialization, no DDS reader cache and no thread wake-up; the same write still
// goes out on DDS when a reader outside the process is matched. The endpoints of such a topic
// ignore their process's own DDS traffic (Cyclone's IGNORELOCAL_PROCESS), so every reader gets a
// sample once, by one path. Vendor-free and DDS-free: tested alone (local_delivery_test.cc).
//
// Real-time: LocalQueue::push/pop and LocalChannel::deliver take no lock and allocate nothing.
// Registration (an endpoint made or deleted) locks the channel; never on the loop's path.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace pkm::runtime::detail {

/// A bounded keep-last queue of fixed-size records, many producers, many consumers, lock-free
/// (D. Vyukov's bounded MPMC queue: a sequence number per cell). Full: push drops the oldest
/// record, as a DDS keep-last history does.
class LocalQueue {
 public:
  LocalQueue(std::size_t capacity, std::size_t record_size);
  LocalQueue(const LocalQueue&) = delete;
  LocalQueue& operator=(const LocalQueue&) = delete;

  /// Copies `record` (record_size bytes) and `writer` in; the oldest record goes when full.
  void push(const void* record, std::uint64_t writer) noexcept;
  /// The oldest record into `record`, and its writer; false when empty.
  bool pop(void* record, std::uint64_t& writer) noexcept;
  /// Records dropped by push because the queue was full (keep-last).
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Cell {
    std::atomic<std::size_t> sequence{0};
    std::uint64_t writer = 0;
  };
  bool try_push(const void* record, std::uint64_t writer) noexcept;
  bool try_pop(void* record, std::uint64_t* writer) noexcept;  // record null: discard
  unsigned char* bytes(std::size_t cell) noexcept { return storage_.data() + cell * stride_; }

  const std::size_t capacity_, record_size_, stride_;
  std::vector<Cell> cells_;
  std::vector<unsigned char> storage_;
  alignas(64) std::atomic<std::size_t> enqueue_{0};
  alignas(64) std::atomic<std::size_t> dequeue_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

/// A reader of the process's local deliveries: what the backend's reader implements.
class LocalSink {
 public:
  virtual ~LocalSink() = default;
  /// RT, in the writer's thread: a sample (the channel's record) from local writer `writer`.
  virtual void deliver(const void* record, std::uint64_t writer) noexcept = 0;
  /// A local writer appeared (its id, its 16-byte GUID) or went away; under the channel's lock.
  virtual void local_writer_matched(std::uint64_t writer, const unsigned char* guid) = 0;
  virtual void local_writer_gone(std::uint64_t writer) = 0;
};

/// The local readers and writers of one topic on one domain in this process.
class LocalChannel {
 public:
  static constexpr std::size_t kMaxReaders = 16;
  struct WriterInfo {
    std::uint64_t id = 0;
    std::array<unsigned char, 16> guid{};
  };

  /// Throws std::runtime_error when kMaxReaders readers are registered already.
  void add_reader(LocalSink* reader);
  /// Returns once no delivery to `reader` is in progress in any thread.
  void remove_reader(LocalSink* reader);
  void add_writer(const WriterInfo& writer);
  void remove_writer(std::uint64_t writer);

  /// RT: `record` to every local reader, in this thread.
  void deliver(const void* record, std::uint64_t writer) noexcept;
  int readers() const noexcept { return reader_count_.load(std::memory_order_acquire); }
  /// (Readers' matched counts) the local writers now.
  int writers() const;
  /// The GUID of local writer `id`; false if it is not (or no longer) here.
  bool writer_guid(std::uint64_t id, std::array<unsigned char, 16>& guid) const;

 private:
  std::array<std::atomic<LocalSink*>, kMaxReaders> readers_{};
  std::atomic<int> reader_count_{0};
  std::atomic<int> in_flight_{0};  // deliveries under way, in any thread
  mutable std::mutex lock_;        // registration only
  std::vector<WriterInfo> writers_;
};

/// The process's channels, one per (domain, topic, type); kept while an endpoint holds it.
std::shared_ptr<LocalChannel> local_channel(int domain, const std::string& topic,
                                            const std::string& type_name);

/// Whether intra-process delivery is asked for: yes, unless PKM_LOCAL_DELIVERY=dds (the vendor's
/// own local delivery instead, for comparison in benchmarks). The backend also leaves it off
/// under PKM_DDS_TIMERS=1 (DDS deadline timers need every sample written on DDS).
bool local_delivery_enabled();

}  // namespace pkm::runtime::detail
