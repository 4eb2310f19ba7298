#pragma once
/// @file triple_buffer.hpp
/// The newest value from one writer thread to one reader thread, wait-free on both sides: the writer
/// fills back() and publish()es it; the reader take()s the newest published value into front().
/// Neither side ever waits for the other, allocates, or makes a system call (three slots: the one
/// being written, the one being read, and the newest finished one in the middle). Values the reader
/// did not take in time are overwritten: the reader always gets the newest. The slots are set up
/// once (e.g. their buffers sized) by the constructor's `init`, so copies into them do not allocate.
#include <atomic>

namespace telewalk::io {

template <class T>
class TripleBuffer {
 public:
  TripleBuffer() = default;
  /// Calls init(slot) for each of the three slots (preallocation).
  template <class Init>
  explicit TripleBuffer(Init&& init) {
    for (T& s : slots_) init(s);
  }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Writer: the slot to fill. Stays the writer's until publish().
  T& back() { return slots_[back_]; }
  /// Writer: makes back() the newest value and gets a fresh back().
  void publish() { back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex; }

  /// Reader: true when a value newer than front() was published; it is then in front().
  bool take() {
    if (!(middle_.load(std::memory_order_acquire) & kFresh)) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    has_front_ = true;
    return true;
  }
  /// Reader: the newest value taken (valid once take() returned true).
  const T& front() const { return slots_[front_]; }
  bool hasFront() const { return has_front_; }

 private:
  static constexpr unsigned kIndex = 3u, kFresh = 4u;
  T slots_[3];
  unsigned back_ = 0, front_ = 2;  // each touched by its own side only
  bool has_front_ = false;
  std::atomic<unsigned> middle_{1};
};

}  // namespace telewalk::io
