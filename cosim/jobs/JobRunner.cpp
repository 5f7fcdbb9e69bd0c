#include "cosim/jobs/JobRunner.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <optional>
#include <ostream>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>

extern char** environ;

#include "cosim/config/ResourcePaths.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/jobs/ProgressLine.h"
#include "cosim/jobs/Subprocess.h"
#include "cosim/records/OutputCommit.h"
#include "cosim/records/RunDirectory.h"

namespace canyon::cosim {
namespace {

using Clock = std::chrono::steady_clock;

/// The last `n` non-empty lines of a file, joined with " | ".
std::string lastLines(const std::filesystem::path& file, int n) {
  std::ifstream in(file);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    // A redrawn progress line keeps only its last state.
    const std::size_t cr = line.rfind('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (line.empty()) continue;
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > n) lines.pop_front();
  }
  std::string out;
  for (const std::string& l : lines) out += (out.empty() ? "" : " | ") + l;
  return out;
}

std::string fileSafe(const std::string& id) {
  std::string s = id;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  return s.empty() ? "job" : s;
}

/// A job's result is there: a complete cosim output directory, or a file.
bool isFinished(const std::filesystem::path& result) {
  std::error_code ec;
  if (result.empty() || !std::filesystem::exists(result, ec)) return false;
  return std::filesystem::is_directory(result, ec) ? isCompleteRunDirectory(result) : true;
}

struct Running {
  std::size_t index;
  pid_t pid;
  Clock::time_point start;
  std::filesystem::path err_file;
};

/// The job counts as one progress line: finished jobs split into ok, failed and skipped.
class ProgressBar {
 public:
  ProgressBar(std::ostream* out, bool terminal, std::size_t total)
      : line_(out, terminal), total_(total) {}

  void draw(std::size_t finished, std::size_t failed, std::size_t skipped, std::size_t running,
            double elapsed_s, double eta_s, bool important) {
    constexpr int kWidth = 28;
    const int filled = total_ ? static_cast<int>(kWidth * finished / total_) : kWidth;
    std::string bar(filled, '#');
    bar.append(kWidth - filled, '-');
    char text[320];
    std::snprintf(text, sizeof text,
                  "[%s] %zu/%zu finished: %zu ok, %zu failed, %zu skipped; %zu running, %s",
                  bar.c_str(), finished, total_, finished - failed - skipped, failed, skipped,
                  running, formatDuration(elapsed_s).c_str());
    std::string s = text;
    if (finished < total_)
      s += std::isfinite(eta_s) ? ", ETA " + formatDuration(eta_s) : ", ETA after the first job";
    line_.update(s, important);
  }
  void note(const std::string& msg) { line_.note(msg); }
  void finish() { line_.finish(); }

 private:
  ProgressLine line_;
  std::size_t total_;
};

class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/cosim-jobs-XXXXXX";
    if (!::mkdtemp(tmpl.data()))
      throw std::runtime_error(tmpl +
                               ": cannot create a temporary directory: " + std::strerror(errno));
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// This process's environment plus OMP_NUM_THREADS=`threads` unless it is set already, so
/// that N workers on C cores use C / N threads each instead of C.
std::vector<std::string> workerEnvironment(int threads) {
  std::vector<std::string> env;
  bool has_omp = false;
  for (char** e = environ; *e != nullptr; ++e) {
    env.emplace_back(*e);
    has_omp = has_omp || env.back().starts_with("OMP_NUM_THREADS=");
  }
  if (!has_omp) env.push_back("OMP_NUM_THREADS=" + std::to_string(threads));
  return env;
}

pid_t spawnWorker(const std::filesystem::path& exe, const Job& job,
                  const std::filesystem::path& out_file, const std::filesystem::path& err_file,
                  const std::vector<std::string>& env) {
  ProcessSpec spec;
  spec.argv.push_back(exe.string());
  spec.argv.insert(spec.argv.end(), job.args.begin(), job.args.end());
  spec.stdout_file = out_file;
  spec.stderr_file = err_file;
  spec.stdin_null = true;
  spec.environment = &env;
  try {
    return startProcess(spec);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) + " (a worker for job '" + job.id + "')");
  }
}

}  // namespace

bool JobRunnerOptions::IsValid(std::string* why) const {
  if (jobs < 0) {
    if (why) *why = "jobs: allowed >= 0 (0 = the number of cores)";
    return false;
  }
  if (message_lines < 1) {
    if (why) *why = "message_lines: allowed >= 1";
    return false;
  }
  return true;
}

std::vector<JobOutcome> runJobs(const std::vector<Job>& jobs, const JobRunnerOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("JobRunnerOptions: " + why);
  std::set<std::string> ids;
  for (const Job& j : jobs)
    if (!ids.insert(j.id).second)
      throw std::runtime_error("job list: the id '" + j.id + "' appears twice");

  const std::filesystem::path exe =
      options.executable.empty() ? executablePath() : options.executable;
  int limit =
      options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
  limit = std::max(1, limit);
  std::vector<std::string> env =
      workerEnvironment(std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / limit));

  std::vector<JobOutcome> outcomes(jobs.size());
  std::vector<std::size_t> todo;
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    outcomes[i].id = jobs[i].id;
    std::error_code ec;
    if (isFinished(jobs[i].result_dir)) {
      outcomes[i].ok = true;
      outcomes[i].skipped = true;
      ++skipped;
    } else {
      todo.push_back(i);
    }
  }

  std::optional<TempDir> temp;
  std::filesystem::path log_dir = options.log_dir;
  if (log_dir.empty() && !todo.empty()) {
    temp.emplace();
    log_dir = temp->path();
  } else if (!log_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(log_dir, ec);
    if (ec) throw std::runtime_error(log_dir.string() + ": cannot create: " + ec.message());
  }

  InterruptScope signals;
  ProgressBar bar(options.progress, options.progress_terminal, jobs.size());
  const Clock::time_point t0 = Clock::now();
  std::vector<Running> running;
  std::size_t next = 0, done = skipped, failed = 0, finished_runs = 0;
  double finished_seconds = 0.0;
  auto redraw = [&](bool important) {
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    // The work left at the mean duration of the finished jobs: the jobs not started, plus what
    // the running ones probably still need, shared by the workers.
    double eta = NAN;
    if (finished_runs > 0) {
      const double mean_s = finished_seconds / finished_runs;
      double work_s = mean_s * static_cast<double>(todo.size() - next);
      for (const Running& r : running)
        work_s += std::max(0.0, mean_s - std::chrono::duration<double>(now - r.start).count());
      const std::size_t left = todo.size() - next + running.size();
      eta = work_s / static_cast<double>(std::max<std::size_t>(
                         1, std::min<std::size_t>(static_cast<std::size_t>(limit), left)));
    }
    bar.draw(done, failed, skipped, running.size(), elapsed, eta, important);
  };

  auto finishJob = [&](const Running& r, int status) {
    JobOutcome& o = outcomes[r.index];
    const Job& job = jobs[r.index];
    o.seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
    o.exit_code = exitStatusOf(status);
    std::error_code ec;
    if (o.exit_code == 0 && !job.result_dir.empty() && !isFinished(job.result_dir)) {
      o.ok = false;
      o.message = "exited 0 but did not write " + job.result_dir.string();
    } else if (o.exit_code == 0) {
      o.ok = true;
    } else if (o.exit_code == kExitOutputConflict && !job.result_dir.empty() &&
               isFinished(job.result_dir)) {
      // Another worker of the same job (a second sweep into DIR) committed first: the job's
      // result is there, and this worker's copy is kept under the name its log gives.
      o.ok = true;
    } else {
      o.ok = false;
      const std::string tail = lastLines(r.err_file, options.message_lines);
      if (WIFSIGNALED(status))
        o.message = "killed by " + signalName(WTERMSIG(status)) + (tail.empty() ? "" : ": ") + tail;
      else
        o.message =
            tail.empty() ? "exit code " + std::to_string(o.exit_code) + ", no message" : tail;
    }
    // What a killed earlier attempt left (its writer may have died only after this one began).
    if (!job.result_dir.empty()) removeStaleStaging(job.result_dir);
    if (!o.ok) {
      ++failed;
      bar.note("job " + job.id + " failed (exit " + std::to_string(o.exit_code) +
               "): " + o.message);
    }
    ++done;
    ++finished_runs;
    finished_seconds += o.seconds;
  };

  redraw(true);
  Clock::time_point last_draw = Clock::now();
  while ((next < todo.size() || !running.empty()) && interruptSignal() == 0) {
    while (next < todo.size() && static_cast<int>(running.size()) < limit &&
           interruptSignal() == 0) {
      const std::size_t i = todo[next++];
      const Job& job = jobs[i];
      if (!job.result_dir.empty()) removeStaleStaging(job.result_dir);
      const std::string base = fileSafe(job.id);
      Running r{i, -1, Clock::now(), log_dir / (base + ".err")};
      r.pid = spawnWorker(exe, job, log_dir / (base + ".out"), r.err_file, env);
      running.push_back(r);
      redraw(false);
    }
    bool changed = false;
    for (std::size_t k = 0; k < running.size();) {
      int status = 0;
      const pid_t got = ::waitpid(running[k].pid, &status, WNOHANG);
      if (got == running[k].pid) {
        finishJob(running[k], status);
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
        changed = true;
      } else if (got < 0 && errno != EINTR) {
        // Not our child any more (reaped elsewhere): nothing to wait for.
        JobOutcome& o = outcomes[running[k].index];
        o.ok = false;
        o.exit_code = 1;
        o.message = std::string("lost the worker: ") + std::strerror(errno);
        ++failed;
        ++done;
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
        changed = true;
      } else {
        ++k;
      }
    }
    if (changed || Clock::now() - last_draw > std::chrono::seconds(1)) {
      redraw(changed);
      last_draw = Clock::now();
    }
    if (!changed) ::usleep(20000);  // a signal cuts the sleep short
  }

  if (interruptSignal() != 0) {
    const int sig = interruptSignal();
    bar.note("cosim: " + signalName(sig) + ": stopping " + std::to_string(running.size()) +
             " worker(s); finished results are kept, rerun to resume");
    for (const Running& r : running) ::kill(r.pid, SIGTERM);
    const Clock::time_point deadline = Clock::now() + std::chrono::seconds(5);
    while (!running.empty()) {
      for (std::size_t k = 0; k < running.size();) {
        int status = 0;
        const pid_t got = ::waitpid(running[k].pid, &status, WNOHANG);
        if (got == running[k].pid || (got < 0 && errno != EINTR)) {
          JobOutcome& o = outcomes[running[k].index];
          const Job& job = jobs[running[k].index];
          std::error_code ec;
          // A worker may have committed its result just before the signal.
          if (got == running[k].pid && WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
              (job.result_dir.empty() || isFinished(job.result_dir))) {
            o.ok = true;
          } else {
            o.interrupted = true;
            o.message = "interrupted by " + signalName(sig);
          }
          if (!job.result_dir.empty()) removeStaleStaging(job.result_dir);
          running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
        } else {
          ++k;
        }
      }
      if (running.empty()) break;
      if (Clock::now() > deadline)
        for (const Running& r : running) ::kill(r.pid, SIGKILL);
      ::usleep(20000);
    }
    for (; next < todo.size(); ++next) {
      outcomes[todo[next]].interrupted = true;
      outcomes[todo[next]].message = "not started: interrupted by " + signalName(sig);
    }
  } else {
    redraw(true);
  }
  bar.finish();
  return outcomes;
}

}  // namespace canyon::cosim
