#include <doctest/doctest.h>

#include "fires/demo/sequence_checker.hpp"

using fires::demo::SequenceChecker;

TEST_CASE("a complete stream is complete") {
  SequenceChecker c(0);
  for (std::uint64_t i = 0; i < 1000; ++i) c.add(i);
  CHECK(c.complete());
  CHECK(c.received() == 1000);
  CHECK(c.next() == 1000);
}

TEST_CASE("a missing first message is a gap") {
  SequenceChecker c(0);
  c.add(1);
  c.add(2);
  CHECK_FALSE(c.complete());
  CHECK(c.missing() == 1);
  CHECK(c.gaps() == 1);
}

TEST_CASE("gaps and reordering are counted separately") {
  SequenceChecker c(10);
  for (std::uint64_t v : {10, 11, 14, 15, 13, 16, 20}) c.add(v);
  CHECK(c.missing() == 2 + 3);
  CHECK(c.gaps() == 2);
  CHECK(c.out_of_order() == 1);
  CHECK(c.next() == 21);
  CHECK(c.json().find("\"missing\":5") != std::string::npos);
}
