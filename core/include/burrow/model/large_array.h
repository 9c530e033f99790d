#pragma once
// Storage for the big flat arrays (level sets, surface nodes, voxels).
//
// Blocks of several megabytes are mapped directly and marked for transparent huge pages.
// Measured on this project's VMs: loading 1.4 GB of avatars took 6.0 s with ordinary
// 4 KiB pages, almost all of it in page faults, and 0.26 s with huge pages
// (docs/performance.md). Small blocks use operator new as usual. The values are
// initialised as by std::allocator, so LargeVector behaves exactly like std::vector.

#include <cstddef>
#include <new>
#include <vector>

namespace burrow {

namespace detail {
/// Blocks at least this large are mapped with huge pages.
inline constexpr std::size_t large_block_bytes = std::size_t{4} << 20;
void* allocate_large_block(std::size_t bytes);
void free_large_block(void* block, std::size_t bytes) noexcept;
}  // namespace detail

template <typename T>
struct LargeArrayAllocator {
  using value_type = T;
  LargeArrayAllocator() = default;
  template <typename U>
  constexpr LargeArrayAllocator(const LargeArrayAllocator<U>&) noexcept {}

  [[nodiscard]] T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= detail::large_block_bytes) {
      return static_cast<T*>(detail::allocate_large_block(bytes));
    }
    return static_cast<T*>(::operator new (bytes, std::align_val_t{alignof(T)}));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= detail::large_block_bytes) {
      detail::free_large_block(p, bytes);
    } else {
      ::operator delete (p, std::align_val_t{alignof(T)});
    }
  }
  friend constexpr bool operator==(const LargeArrayAllocator&, const LargeArrayAllocator&) {
    return true;
  }
};

template <typename T>
using LargeVector = std::vector<T, LargeArrayAllocator<T>>;

}  // namespace burrow
