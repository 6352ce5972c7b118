#pragma once
// For tests of the real-time contract: counts every heap allocation the process makes. Linking
// pkm_testing replaces malloc, calloc, realloc and the aligned allocators (glibc), so operator new,
// Eigen's aligned_malloc and C code are all seen — not only what goes through operator new.
#include <cstddef>

namespace pkm::testing {

/// Heap allocations made by this process so far (thread-safe, monotone).
std::size_t allocation_count() noexcept;

/// Counts the allocations made while it lives.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()) {}
  std::size_t allocations() const noexcept { return allocation_count() - start_; }

 private:
  std::size_t start_;
};

}  // namespace pkm::testing
