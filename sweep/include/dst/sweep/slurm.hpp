// The Slurm backend: one job array per `dst make --backend slurm`, K runs per
// task, a manifest from task id to run ids, followed by `dst status` through
// squeue/sacct.
#pragma once

#include <string>
#include <vector>

#include "dst/sweep/executor.hpp"
#include "dst/sweep/workflow.hpp"

namespace dst::sweep {

// Packs runs into array tasks: independent runs runs_per_task to a task; a
// warm-start chain always whole, in order, inside one task.
std::vector<std::vector<const RunTask*>> PackSlurmTasks(const std::vector<RunTask>& tasks, int runs_per_task);

// Writes results/slurm/<workflow>-<stamp>/{manifest.json,job.sh}, submits with
// sbatch, records the job id. Returns 0 when submitted.
int SubmitToSlurm(const std::string& results_dir, const Workflow& workflow, const std::vector<RunTask>& tasks,
                  const SlurmOptions& options, const std::string& runner);

// `dst sweep-task MANIFEST TASK_ID`: the body of one array task.
int RunSlurmTask(const std::string& manifest_path, int task_id);

// Prints the state of the workflow's latest submission, if any.
void PrintSlurmStatus(const std::string& results_dir, const Workflow& workflow);

}  // namespace dst::sweep
