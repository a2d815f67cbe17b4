#include <gtest/gtest.h>

#include "dst/sweep/slurm.hpp"

namespace dst::sweep {
namespace {

RunTask Task(const std::string& id, const std::string& source = "") {
  RunTask t;
  t.run.id = id;
  t.run.warm_start_from_id = source;
  return t;
}

TEST(SlurmPacking, IndependentRunsFillTasks) {
  std::vector<RunTask> tasks = {Task("a"), Task("b"), Task("c"), Task("d"), Task("e")};
  auto packed = PackSlurmTasks(tasks, 2);
  ASSERT_EQ(packed.size(), 3u);
  EXPECT_EQ(packed[0].size(), 2u);
  EXPECT_EQ(packed[2].size(), 1u);
}

TEST(SlurmPacking, ChainsStayWholeAndOrdered) {
  // c <- b <- a is a chain (b starts from a, c from b); x is independent.
  std::vector<RunTask> tasks = {Task("c", "b"), Task("x"), Task("a"), Task("b", "a")};
  auto packed = PackSlurmTasks(tasks, 1);
  ASSERT_EQ(packed.size(), 2u);
  const auto& chain = packed[0].size() == 3 ? packed[0] : packed[1];
  ASSERT_EQ(chain.size(), 3u);
  EXPECT_EQ(chain[0]->run.id, "a");
  EXPECT_EQ(chain[1]->run.id, "b");
  EXPECT_EQ(chain[2]->run.id, "c");
}

TEST(SlurmPacking, ASourceAlreadyDoneIsNoDependency) {
  std::vector<RunTask> tasks = {Task("b", "done-elsewhere"), Task("c")};
  EXPECT_EQ(PackSlurmTasks(tasks, 1).size(), 2u);
}

}  // namespace
}  // namespace dst::sweep
