#include "dst/sweep/slurm.hpp"

#include <fmt/format.h>

namespace dst::sweep {

int SubmitToSlurm(const std::string&, const Workflow&, const std::vector<RunTask>&, const SlurmOptions&,
                  const std::string&) {
  fmt::print(stderr, "dst make: the slurm backend is not built yet\n");
  return 1;
}

int RunSlurmTask(const std::string&, int) { return 1; }

void PrintSlurmStatus(const std::string&, const Workflow&) {}

}  // namespace dst::sweep
