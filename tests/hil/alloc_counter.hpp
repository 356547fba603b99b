#pragma once
// Test helper: counts heap allocations made by the current thread while a CountAllocations is alive
// (the test binary replaces the global operator new; see alloc_counter.cpp).
#include <cstddef>

namespace darwin::hil::test {

class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  std::size_t count() const;

 private:
  std::size_t start_;
};

}  // namespace darwin::hil::test
