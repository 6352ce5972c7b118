#pragma once
// For tests of the real-time contract: counts every heap allocation the process makes. Linking
// pkm_testing replaces malloc, calloc, realloc and the aligned allocators (glibc), so operator new,
// Eigen's aligned_malloc and C code are all seen — not only what goes through operator new.
#include <cstddef>

namespace pkm::testing {

/// Heap allocations made by this process so far (thread-safe, monotone).
std::size_t allocation_count() noexcept;

/// Heap allocations made by the calling thread so far: what a test of one thread's cycle counts
/// while a DDS participant's own threads allocate on their own schedule.
std::size_t thread_allocation_count() noexcept;

/// Counts the allocations made while it lives (by every thread, or by its own thread only).
class AllocationScope {
 public:
  enum class Of { kProcess, kThisThread };
  explicit AllocationScope(Of of = Of::kProcess) noexcept : of_(of), start_(now()) {}
  std::size_t allocations() const noexcept { return now() - start_; }

 private:
  std::size_t now() const noexcept {
    return of_ == Of::kProcess ? allocation_count() : thread_allocation_count();
  }
  Of of_;
  std::size_t start_;
};

}  // namespace pkm::testing
