#pragma once
// Where burrow_core hands work to TBB's threads: tbb::parallel_for and
// tbb::parallel_reduce, and, in a ThreadSanitizer build, the two edges TSan cannot see.
//
// TBB's scheduler lives in libtbb, which Debian does not build with ThreadSanitizer. TSan
// therefore cannot see that a task starts after the code that spawned it, nor that the
// loop returns after every task ended, and reports every read of data prepared before a
// loop as a race (278 reports in one watershed test). Here each loop publishes (a TSan
// release) before it starts and at the end of each task, and receives (an acquire) at the
// start of each task and after it returns: exactly the ordering TBB guarantees. Elsewhere
// publish and receive are empty and the wrappers compile to the TBB calls.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#if defined(__SANITIZE_THREAD__)
#define BURROW_THREAD_SANITIZER 1
extern "C" void __tsan_acquire(void* address);
extern "C" void __tsan_release(void* address);
#endif

namespace burrow::parallel {

/// The ordering point of one loop.
class Handoff {
 public:
  void publish() {
#ifdef BURROW_THREAD_SANITIZER
    __tsan_release(this);
#endif
  }
  void receive() {
#ifdef BURROW_THREAD_SANITIZER
    __tsan_acquire(this);
#endif
  }

 private:
  [[maybe_unused]] char address_{0};
};

/// tbb::parallel_for(range, body): body(part) for disjoint parts of `range`.
template <class Range, class Body>
void for_each(const Range& range, const Body& body) {
  Handoff handoff;
  handoff.publish();
  tbb::parallel_for(range, [&](const Range& part) {
    handoff.receive();
    body(part);
    handoff.publish();
  });
  handoff.receive();
}

/// tbb::parallel_for(first, last, body): body(i) for every i in [first, last).
template <class Index, class Body>
void for_each(Index first, Index last, const Body& body) {
  Handoff handoff;
  handoff.publish();
  tbb::parallel_for(first, last, [&](Index i) {
    handoff.receive();
    body(i);
    handoff.publish();
  });
  handoff.receive();
}

/// tbb::parallel_reduce(range, identity, body, join).
template <class Range, class Value, class Body, class Join>
Value reduce(const Range& range, const Value& identity, const Body& body, const Join& join) {
  Handoff handoff;
  handoff.publish();
  Value result = tbb::parallel_reduce(
      range, identity,
      [&](const Range& part, const Value& value) {
        handoff.receive();
        Value out = body(part, value);
        handoff.publish();
        return out;
      },
      [&](const Value& a, const Value& b) {
        handoff.receive();
        Value out = join(a, b);
        handoff.publish();
        return out;
      });
  handoff.receive();
  return result;
}

}  // namespace burrow::parallel
