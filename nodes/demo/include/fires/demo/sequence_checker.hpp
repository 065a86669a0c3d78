// fires/demo/sequence_checker.hpp — verifies that a stream of sequence numbers is complete and ordered.
// Used by the demo sink and by tests to prove zero loss end to end.
#pragma once

#include <cstdint>
#include <string>

namespace fires::demo {

/// Feeds consecutive values; counts what is missing or out of order.
///   SequenceChecker c(0);  c.add(0); c.add(1); c.add(3);  // c.missing() == 1
class SequenceChecker {
 public:
  /// first_expected: the value the stream must start with (the first message counts too).
  explicit SequenceChecker(std::uint64_t first_expected = 0) : next_(first_expected), first_(first_expected) {}

  void add(std::uint64_t v) {
    ++received_;
    if (v == next_) {
      ++next_;
    } else if (v > next_) {
      missing_ += v - next_;
      ++gaps_;
      next_ = v + 1;
    } else {
      ++out_of_order_;
    }
  }

  std::uint64_t received() const { return received_; }
  /// Values skipped (sum of gap lengths).
  std::uint64_t missing() const { return missing_; }
  /// Number of separate gaps.
  std::uint64_t gaps() const { return gaps_; }
  /// Values that were ≤ an already seen one (duplicates or reordering).
  std::uint64_t out_of_order() const { return out_of_order_; }
  /// The next value expected (one past the highest seen).
  std::uint64_t next() const { return next_; }
  std::uint64_t first_expected() const { return first_; }
  bool complete() const { return missing_ == 0 && out_of_order_ == 0; }

  /// One JSON object with every counter.
  std::string json() const;

 private:
  std::uint64_t next_;
  std::uint64_t first_;
  std::uint64_t received_ = 0;
  std::uint64_t missing_ = 0;
  std::uint64_t gaps_ = 0;
  std::uint64_t out_of_order_ = 0;
};

}  // namespace fires::demo
