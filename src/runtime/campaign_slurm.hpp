#pragma once
// The campaign on a Slurm cluster (`telewalk campaign --slurm`): each round's jobs become one job
// array (`sbatch --parsable --array=0-(N-1)%K`), each array task runs `telewalk campaign-job` on one
// line of the round's job list, which runs the job exactly as the local runner does and writes the
// same DIR/jobs/<id>.json. Round 0 holds every scenario job and the first probe of every push chain;
// each later round holds the chains' next probes (bisection is sequential per chain). Accounting may be
// off: completion is seen from the result files and `squeue -h -j ID` alone.
//
// DIR must be on a filesystem that every node sees at the same path, and the telewalk binary (and
// the configs it names, made absolute in the job files) likewise.
#include <functional>
#include <string>
#include <vector>

#include "runtime/campaign.hpp"

namespace telewalk::runtime::campaign {

struct SlurmOptions {
  fs::path executable;             ///< the telewalk binary the tasks run (default: /proc/self/exe)
  std::string sbatch_args;         ///< extra sbatch arguments, split at spaces (partition, time, account)
  int max_parallel = 0;            ///< the array's %K: tasks running at once (0: Slurm decides)
  double poll_s = 1.0;
  double result_grace_s = 30;      ///< after squeue forgets the array, wait this long for result files
  bool retry_failed = false;
  fs::path robot_override;
  std::function<void(const ProgressEvent&)> progress;
  std::function<bool()> cancel;    ///< then the array is cancelled (scancel) and the store kept
  std::function<void(const std::string&)> log;
};

CampaignResults runSlurm(const CampaignSpec& spec, const std::vector<std::string>& solvers, const ResultStore& store,
                         const SlurmOptions& options);

/// The job list line format: id, timeout, then the arguments, tab-separated.
std::string jobListLine(const Job& job);
/// Reads line `index` of a job list; throws std::runtime_error if there is none.
Job readJobListLine(const fs::path& list, int index);

/// The teleop port of array task `index` (tasks of one node must not collide).
int slurmTaskPort(int index);

}  // namespace telewalk::runtime::campaign
