#include "burrow/model/large_array.h"

#include <sys/mman.h>

namespace burrow::detail {

namespace {
constexpr std::size_t huge_page = std::size_t{2} << 20;
std::size_t mapped_size(std::size_t bytes) {
  return (bytes + huge_page - 1) / huge_page * huge_page;
}
}  // namespace

void* allocate_large_block(std::size_t bytes) {
  const std::size_t size = mapped_size(bytes);
  void* block = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (block == MAP_FAILED) {
    throw std::bad_alloc();
  }
  // Advice only: without transparent huge pages the block still works, just slower.
  ::madvise(block, size, MADV_HUGEPAGE);
  return block;
}

void free_large_block(void* block, std::size_t bytes) noexcept {
  ::munmap(block, mapped_size(bytes));
}

}  // namespace burrow::detail
