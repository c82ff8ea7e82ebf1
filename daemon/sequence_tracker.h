#pragma once

// Drop counting at a bounded queue's consumer. Every topic's publisher numbers its samples 1, 2,
// 3, ...; a subscriber whose queue overflowed (iceoryx discards the oldest sample) sees a gap,
// and the gap's size is exactly the number of samples it lost. Counting at the consumer needs no
// cooperation from the queue and also catches loss anywhere upstream of it.

#include <cstdint>

namespace longmap::daemon {

class SequenceTracker {
 public:
  // Records a received sequence number; returns how many were skipped since the previous one.
  // A sequence that does not increase (a publisher restart) restarts the count without a drop.
  uint64_t Observe(uint64_t sequence) {
    uint64_t skipped = 0;
    if (received_ > 0 && sequence > last_) skipped = sequence - last_ - 1;
    if (received_ == 0 && sequence > 1) skipped = sequence - 1;  // lost before the first one
    last_ = sequence;
    ++received_;
    dropped_ += skipped;
    return skipped;
  }

  uint64_t received() const { return received_; }
  uint64_t dropped() const { return dropped_; }
  uint64_t last() const { return last_; }

 private:
  uint64_t last_ = 0;
  uint64_t received_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace longmap::daemon
