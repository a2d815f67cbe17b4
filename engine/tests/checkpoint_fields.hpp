// The checkpoint-field comparison of the engine tests that read the run file's
// internals (engine/src/run_file_parts.hpp); kept apart from test_util.hpp so that
// the validation tests, which use the public API only, need no private header.
#pragma once

#include <cstddef>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "run_file_parts.hpp"

namespace dst::testing {

// Every /checkpoint field of `b` equals the same field of `a`, to the last bit, each
// failure naming the field. It walks the one field list the writer and the reader walk
// (ForEachCheckpointField), so a field added there is compared here too. The archives
// may be of different kinds (a RunArchive and an EndState hold the same fields).
template <class ArchiveA, class ArchiveB>
void ExpectSameCheckpointFields(const ArchiveA& a, const ArchiveB& b) {
  std::vector<const void*> fields_of_a;
  ForEachCheckpointField(a, [&](const CheckpointField&, const auto& value) { fields_of_a.push_back(&value); });
  std::size_t k = 0;
  ForEachCheckpointField(b, [&](const CheckpointField& f, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    ASSERT_LT(k, fields_of_a.size()) << f.name;
    EXPECT_EQ(value, *static_cast<const T*>(fields_of_a[k++])) << "checkpoint field " << f.name;
  });
  EXPECT_EQ(k, fields_of_a.size());
}

}  // namespace dst::testing
