#include "runtime/campaign_slurm.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

namespace telewalk::runtime::campaign {

namespace {

using Clock = std::chrono::steady_clock;

std::string quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'') r.append("'\\''");
    else r.push_back(c);
  }
  r.push_back('\'');
  return r;
}

/// Runs a shell command, returns (exit code, stdout + stderr).
std::pair<int, std::string> capture(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

// The jobs still to run: scenario jobs without a result and each chain's next probe.
struct Round {
  std::vector<Job> jobs;
  std::vector<int> chain;  // per job: chain index or -1
};

}  // namespace

int slurmTaskPort(int index) { return 26000 + 4 * (index % 1500); }

std::string jobListLine(const Job& job) {
  std::string s = job.id + "\t" + fmt::format("{}", job.timeout_s);
  for (const auto& a : job.args) {
    s += '\t';
    s += a;
  }
  return s;
}

Job readJobListLine(const fs::path& list, int index) {
  std::ifstream in(list);
  if (!in) throw std::runtime_error(list.string() + ": cannot read the job list");
  std::string line;
  for (int k = 0; std::getline(in, line); ++k) {
    if (k != index) continue;
    std::vector<std::string> parts;
    std::stringstream ss(line);
    std::string p;
    while (std::getline(ss, p, '\t')) parts.push_back(p);
    if (parts.size() < 3) throw std::runtime_error(fmt::format("{}:{}: malformed job line", list.string(), k + 1));
    Job j;
    j.id = parts[0];
    j.timeout_s = std::stod(parts[1]);
    j.args.assign(parts.begin() + 2, parts.end());
    return j;
  }
  throw std::runtime_error(fmt::format("{}: no job {} (index from 0)", list.string(), index));
}

CampaignResults runSlurm(const CampaignSpec& spec, const std::vector<std::string>& solvers, const ResultStore& store,
                         const SlurmOptions& o) {
  const fs::path exe = o.executable.empty() ? fs::read_symlink("/proc/self/exe") : o.executable;
  const fs::path sdir = store.dir() / "slurm";
  fs::create_directories(sdir);
  auto log = [&](const std::string& m) {
    if (o.log) o.log(m);
  };
  int done = 0, failed = 0;
  double wall_sum = 0;
  for (int round = 0;; ++round) {
    // Replay what the store holds (this is also how a resumed campaign starts).
    CampaignResults res = collect(spec, solvers, store, o.robot_override);
    Round r;
    for (const Job& j : res.scenario_jobs) {
      const auto it = res.results.find(j.id);
      if (it == res.results.end() || (o.retry_failed && !it->second.completed && round == 0)) {
        r.jobs.push_back(j);
        r.chain.push_back(-1);
      }
    }
    for (std::size_t k = 0; k < res.chains.size(); ++k) {
      const PushChain& c = res.chains[k];
      if (c.broken) continue;
      if (const auto imp = c.bisection.next()) {
        r.jobs.push_back(makeProbeJob(spec, c, *imp, o.robot_override));
        r.chain.push_back(static_cast<int>(k));
      }
    }
    if (r.jobs.empty() || (o.cancel && o.cancel())) {
      res.cancelled = o.cancel && o.cancel();
      res.jobs_run = done;
      res.jobs_reused = std::max(0, res.jobs_reused - done);
      return res;
    }
    // The job files, the list and the array script; the tasks find them on the shared filesystem.
    const fs::path list = sdir / fmt::format("round-{}.jobs", round);
    const fs::path script = sdir / fmt::format("round-{}.sh", round);
    {
      std::string text;
      for (const Job& j : r.jobs) {
        store.forget(j.id);  // a retried failure must not be mistaken for this round's result
        writeFileAtomically(store.jobsDir() / (j.id + ".toml"), j.config_text);
        text += jobListLine(j) + "\n";
      }
      writeFileAtomically(list, text);
      std::string sh = "#!/bin/sh\n";
      sh += "#SBATCH --job-name=telewalk-campaign\n";
      sh += fmt::format("#SBATCH --array=0-{}{}\n", r.jobs.size() - 1,
                        o.max_parallel > 0 ? fmt::format("%{}", o.max_parallel) : "");
      sh += fmt::format("#SBATCH --output={}/round-{}-%a.log\n", sdir.string(), round);
      sh += "#SBATCH --cpus-per-task=1\n";
      sh += fmt::format("exec {} campaign-job --dir {} --list {} --index \"$SLURM_ARRAY_TASK_ID\"\n", quote(exe.string()),
                        quote(store.dir().string()), quote(list.string()));
      writeFileAtomically(script, sh);
    }
    std::string cmd = "sbatch --parsable";
    if (!o.sbatch_args.empty()) cmd.append(" ").append(o.sbatch_args);
    cmd.append(" ").append(quote(script.string()));
    const auto [rc, out] = capture(cmd);
    if (rc != 0) throw std::runtime_error(fmt::format("`{}` failed (exit {}): {}", cmd, rc, trim(out)));
    const std::string id = trim(out.substr(0, out.find(';')));  // "ID" or "ID;cluster"
    log(fmt::format("round {}: {} jobs as Slurm array {} ({})", round, r.jobs.size(), id, script.string()));

    std::set<std::string> seen;
    auto poll_results = [&] {
      for (const Job& j : r.jobs) {
        if (seen.count(j.id)) continue;
        const auto jr = store.load(j.id);
        if (!jr) continue;
        seen.insert(j.id);
        ++done;
        wall_sum += jr->wall_s;
        if (!jr->completed) ++failed;
        if (o.progress) {
          ProgressEvent e;
          e.job = &j;
          e.result = &*jr;
          e.done = done;
          e.failed = failed;
          const int left = static_cast<int>(r.jobs.size() - seen.size());
          e.total = done + left;
          e.eta_s = wall_sum / done * left / std::max(1, o.max_parallel > 0 ? o.max_parallel : 2);
          o.progress(e);
        }
      }
    };
    Clock::time_point gone{};
    bool queue_empty = false;
    while (true) {
      poll_results();
      if (seen.size() == r.jobs.size() && queue_empty) break;
      if (o.cancel && o.cancel()) {
        capture(fmt::format("scancel {}", id));
        log(fmt::format("cancelled: scancel {}", id));
        CampaignResults c = collect(spec, solvers, store, o.robot_override);
        c.cancelled = true;
        c.jobs_run = done;
        return c;
      }
      if (!queue_empty) {
        const auto [qrc, q] = capture(fmt::format("squeue -h -j {} -o %i", id));
        // Once the controller has purged the job, squeue says "Invalid job id": gone as well.
        if ((qrc == 0 && trim(q).empty()) || q.find("Invalid job id") != std::string::npos) {
          queue_empty = true;
          gone = Clock::now();
        }
      } else if (std::chrono::duration<double>(Clock::now() - gone).count() > o.result_grace_s) {
        break;  // the array left the queue; the step processes may outlive it briefly, hence the grace
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_s));
    }
    // Tasks that left no result (node failure, killed before writing): recorded as failed, not lost.
    for (std::size_t k = 0; k < r.jobs.size(); ++k) {
      if (seen.count(r.jobs[k].id)) continue;
      JobResult jr;
      jr.id = r.jobs[k].id;
      jr.reason = fmt::format("Slurm task {}_{} left no result (see {}/round-{}-{}.log)", id, k, sdir.string(), round, k);
      store.save(jr, "");
      ++done;
      ++failed;
    }
  }
}

}  // namespace telewalk::runtime::campaign
