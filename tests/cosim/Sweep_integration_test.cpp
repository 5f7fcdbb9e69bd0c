// `cosim sweep`, `run-job`, `merge` and `report` end to end through the real executable: a 2 x 2
// grid of short runs, locally in parallel and through a job list, with identical records; a
// sweep killed with SIGKILL resumes; failing jobs are reported; bad input writes nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cosim/records/CsvFields.h"
#include "cosim/records/OrderedJsonFile.h"
#include "tests/cosim/JsonSchemaCheck.h"
#include "tests/cosim/ScratchDirTest.h"

extern char** environ;

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

/// The sweep's id of a value (SweepCommand: characters outside [A-Za-z0-9._-] become '-').
std::string idSafeForTest(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')) c = '-';
  return s;
}

const std::string kCosim = COSIM_EXECUTABLE;
const std::string kDefaultIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";
// A 2 x 2 grid of 0.2 s runs (20 steps); the tracker runs, so tracking.csv exists.
const std::vector<std::string> kGrid = {"--densities", "20,50", "--seeds",
                                        "1,2",         "--set", "run.duration_s=0.2"};
const std::vector<std::string> kIds = {"d20_s1", "d20_s2", "d50_s1", "d50_s2"};
const std::vector<std::string> kRecords = {"ego.csv",      "traffic.csv", "paths.csv", "radio.csv",
                                           "tracking.csv", "config.ini",  "records.h5"};

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// docs/summary.schema.json's complaints about a fresh run's summary.json.
std::string schemaProblems(const fs::path& summary) {
  static const ordered_json schema = readJsonFile(CANYON_SOURCE_DIR "/docs/summary.schema.json");
  std::string out;
  for (const std::string& e : testing::schemaErrors(schema, readJsonFile(summary))) out += e + "\n";
  return out;
}

std::string quote(const std::string& s) {
  return "'" + s + "'";
}

/// Runs cosim with `args`, output into `log`; returns the exit status.
int cosim(const std::vector<std::string>& args, const fs::path& log) {
  std::string cmd = "SUMO_HOME=/usr/share/sumo " + quote(kCosim);
  for (const std::string& a : args) cmd += " " + quote(a);
  cmd += " > " + quote(log.string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::vector<std::string> sweepArgs(const fs::path& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"sweep", "--config", kDefaultIni, "--out", out.string()};
  a.insert(a.end(), kGrid.begin(), kGrid.end());
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

/// Directories whose name marks a staging directory (RunDirectory's ".<name>.partial-<pid>").
std::vector<std::string> partialDirs(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".partial") != std::string::npos)
      out.push_back(e.path().filename().string());
  return out;
}

class SweepTest : public testing::ScratchDirTest {};

TEST_F(SweepTest, LocalSweepAndJobListGiveIdenticalRecordsMergeAndReport) {
  const fs::path local = dir_ / "local", cluster = dir_ / "cluster";
  ASSERT_EQ(cosim(sweepArgs(local, {"--jobs", "2"}), dir_ / "local.log"), 0)
      << readFile(dir_ / "local.log");

  // The same grid as a job list, each job run on its own (as Slurm array tasks would).
  const fs::path list = dir_ / "jobs.json";
  ASSERT_EQ(cosim(sweepArgs(cluster, {"--emit-jobs", list.string()}), dir_ / "emit.log"), 0)
      << readFile(dir_ / "emit.log");
  EXPECT_FALSE(fs::exists(cluster / "jobs" / kIds[0])) << "--emit-jobs must not run anything";
  ASSERT_EQ(cosim({"run-job", list.string(), "--count"}, dir_ / "count.log"), 0);
  EXPECT_EQ(readFile(dir_ / "count.log"), "4\n");
  for (int i = 3; i >= 0; --i)  // any order
    ASSERT_EQ(cosim({"run-job", list.string(), "--index", std::to_string(i)}, dir_ / "job.log"), 0)
        << readFile(dir_ / "job.log");
  EXPECT_NE(cosim({"run-job", list.string(), "--index", "4"}, dir_ / "bad.log"), 0);
  EXPECT_NE(readFile(dir_ / "bad.log").find("jobs 0..3"), std::string::npos)
      << readFile(dir_ / "bad.log");

  for (const std::string& id : kIds) {
    for (const std::string& f : kRecords) {
      const std::string a = readFile(local / "jobs" / id / f);
      ASSERT_FALSE(a.empty()) << id << "/" << f;
      EXPECT_TRUE(a == readFile(cluster / "jobs" / id / f))
          << id << "/" << f << " differs between the local sweep (2 workers) and run-job";
    }
    EXPECT_EQ(schemaProblems(local / "jobs" / id / "summary.json"), "") << id;
    // The axis values reached the run.
    const std::string ini = readFile(local / "jobs" / id / "config.ini");
    const std::string density = id.substr(1, 2);
    EXPECT_NE(ini.find("density_veh_per_km_per_lane = " + density), std::string::npos) << id;
    EXPECT_NE(ini.find("seed = " + id.substr(5)), std::string::npos) << id;
  }
  // Two seeds give different traffic (the seed axis is real).
  EXPECT_NE(readFile(local / "jobs/d50_s1/traffic.csv"),
            readFile(local / "jobs/d50_s2/traffic.csv"));
  EXPECT_TRUE(partialDirs(local / "jobs").empty());

  // A rerun finds every job finished and leaves the results alone.
  const auto stamp = fs::last_write_time(local / "jobs" / kIds[0] / "summary.json");
  ASSERT_EQ(cosim(sweepArgs(local, {"--jobs", "2"}), dir_ / "rerun.log"), 0);
  EXPECT_EQ(fs::last_write_time(local / "jobs" / kIds[0] / "summary.json"), stamp);
  // ... but not with another configuration.
  EXPECT_EQ(cosim(sweepArgs(local, {"--set", "ego.start_x_m=100"}), dir_ / "other.log"), 2);
  EXPECT_NE(readFile(dir_ / "other.log").find("another configuration"), std::string::npos);

  // merge: one row per job with the axis values and the metrics.
  ASSERT_EQ(cosim({"merge", cluster.string()}, dir_ / "merge.log"), 0)
      << readFile(dir_ / "merge.log");
  std::ifstream csv(cluster / "sweep.csv");
  std::string header, line;
  ASSERT_TRUE(std::getline(csv, header));
  EXPECT_EQ(header.rfind("job_id,status,ego.speed_kmh,ego.lane,traffic.density_veh_per_km_per_lane,"
                         "traffic.truck_share,run.seed,",
                         0),
            0u)
      << header;
  EXPECT_NE(header.find("position_error_m.wls.p50"), std::string::npos);
  EXPECT_NE(header.find("position_error_m.ekf.p95"), std::string::npos);
  // The fused pose and its heading, and the Cramer-Rao bound with the efficiency against it.
  for (const char* c :
       {"position_error_m.fused.p50", "orientation_error_deg.fused.p50", "crlb.position_m.p50",
        "crlb.heading_deg.p95", "efficiency.fused.position", "efficiency.fused.heading"})
    EXPECT_NE(header.find(std::string(",") + c + ","), std::string::npos) << c;
  // The code that made each job, from its summary.
  const std::vector<std::string> columns = splitCsvFields(header);
  const int describe_column = csvColumn(columns, "provenance.git_describe");
  const int isa_column = csvColumn(columns, "provenance.instruction_set");
  ASSERT_GE(describe_column, 0) << header;
  ASSERT_GE(isa_column, 0) << header;
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(line.rfind(kIds[rows] + ",done,", 0), 0u) << line;
    const std::vector<std::string> cells = splitCsvFields(line);
    ASSERT_GT(cells.size(), static_cast<std::size_t>(std::max(describe_column, isa_column)))
        << line;
    const ordered_json job_summary = readJsonFile(cluster / "jobs" / kIds[rows] / "summary.json");
    EXPECT_EQ(cells[static_cast<std::size_t>(describe_column)],
              job_summary.value("/provenance/git_describe"_json_pointer, std::string("?")));
    EXPECT_EQ(cells[static_cast<std::size_t>(isa_column)],
              job_summary.value("/provenance/instruction_set"_json_pointer, std::string("?")));
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  const ordered_json sweep = readJsonFile(cluster / "sweep.json");
  EXPECT_EQ(sweep.value("/counts/done"_json_pointer, -1), 4);
  ASSERT_EQ(sweep.value("jobs", ordered_json::array()).size(), 4u);
  const ordered_json& job2 = sweep.at("jobs").at(2);
  EXPECT_EQ(memberText(job2, "id"), "d50_s1");
  // Config keys contain dots: one member each, not a path.
  const ordered_json* config = member(job2, "config");
  ASSERT_NE(config, nullptr);
  const ordered_json* density = member(*config, "traffic.density_veh_per_km_per_lane");
  ASSERT_NE(density, nullptr);
  EXPECT_EQ(*density, 50);
  EXPECT_TRUE(density->is_number_integer()) << "\"50\" is written 50, not 50.0";
  EXPECT_GT(job2.value("/summary/position_error_m/wls/p50"_json_pointer, 0.0), 0.0);

  // report: on the sweep and on one run directory.
  ASSERT_EQ(cosim({"report", local.string()}, dir_ / "report.log"), 0)
      << readFile(dir_ / "report.log");
  const std::string md = readFile(local / "report.md");
  EXPECT_NE(md.find("d50_s2"), std::string::npos);
  EXPECT_NE(md.find("traffic.density_veh_per_km_per_lane"), std::string::npos);
  // The per-value tables pool per-step errors: every column they list has them (no empty "-"
  // cells for an estimator that every job ran).
  const std::size_t per_value = md.find("## Per value of");
  ASSERT_NE(per_value, std::string::npos) << md;
  const std::string tables = md.substr(per_value, md.find("## Plots") - per_value);
  EXPECT_EQ(tables.find("| - |"), std::string::npos) << tables;
  EXPECT_NE(tables.find("fused [deg]"), std::string::npos) << tables;
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(local / "report"))
    if (e.path().extension() == ".png" && fs::file_size(e.path()) > 1000) ++pngs;
  EXPECT_GE(pngs, 3) << "CDF, error vs axis, time series";
  const fs::path run = local / "jobs" / kIds[0];
  ASSERT_EQ(cosim({"report", run.string()}, dir_ / "run_report.log"), 0)
      << readFile(dir_ / "run_report.log");
  EXPECT_TRUE(fs::exists(run / "report.md"));
  EXPECT_TRUE(fs::exists(run / "report" / "cdf_position_error.png"));
  EXPECT_TRUE(fs::exists(run / "report" / "trajectory.png"));
}

TEST_F(SweepTest, SweepKilledWithSigkillResumes) {
  const fs::path out = dir_ / "sweep";
  // Tracker off keeps the jobs short; one worker so that jobs finish one after the other.
  std::vector<std::string> args = sweepArgs(out, {"--jobs", "1", "--set", "tracker.enabled=false"});
  std::vector<std::string> argv_s = {kCosim};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);  // its own process group, workers included
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, (dir_ / "killed.log").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, kCosim.c_str(), &fa, &attr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);

  // Kill the group (the sweep and its running worker) once the first job has finished.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(out / "jobs" / kIds[0]) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(out / "jobs" / kIds[0])) << readFile(dir_ / "killed.log");
  // The second job is under way: its staging directory exists.
  while (partialDirs(out / "jobs").empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the worker is gone too

  // Only finished jobs carry a result name; each is complete.
  int finished = 0;
  for (const auto& e : fs::directory_iterator(out / "jobs")) {
    const std::string name = e.path().filename().string();
    if (name[0] == '.') continue;
    EXPECT_TRUE(fs::exists(e.path() / "summary.json")) << name << " is half-written";
    ++finished;
  }
  EXPECT_GE(finished, 1);
  EXPECT_LT(finished, 4) << "the kill came too late to test anything";
  EXPECT_FALSE(partialDirs(out / "jobs").empty()) << "the killed worker's staging directory";
  ASSERT_EQ(cosim({"merge", out.string()}, dir_ / "merge.log"), 1) << "jobs are missing";
  EXPECT_NE(readFile(dir_ / "merge.log").find("missing"), std::string::npos);

  ASSERT_EQ(cosim(args, dir_ / "resume.log"), 0) << readFile(dir_ / "resume.log");
  for (const std::string& id : kIds) {
    ASSERT_TRUE(fs::exists(out / "jobs" / id / "summary.json"));
    EXPECT_EQ(schemaProblems(out / "jobs" / id / "summary.json"), "") << id << " (tracker off)";
  }
  EXPECT_TRUE(partialDirs(out / "jobs").empty()) << "stale staging directories were left";
  EXPECT_NE(readFile(dir_ / "resume.log").find("4 done"), std::string::npos)
      << readFile(dir_ / "resume.log");
}

TEST_F(SweepTest, FailingJobIsReportedAndTheOthersFinish) {
  // A buildings file that passes the configuration check (it exists; the plausible region is
  // given, so the check does not read it) but is malformed: that job fails in its worker when
  // the ray tracer's scene is loaded.
  const fs::path good = fs::path(kDefaultIni).parent_path() / "canyon.poly.xml";
  const fs::path bad = dir_ / "bad.poly.xml";
  std::ofstream(bad) << "<additional><poly id=\"b\" shape=\"oops\"";
  const fs::path out = dir_ / "sweep";
  const std::vector<std::string> args = {
      "sweep",
      "--config",
      kDefaultIni,
      "--out",
      out.string(),
      "--axis",
      "scenario.buildings_file=" + good.string() + "," + bad.string(),
      "--set",
      "run.duration_s=0.1",
      "--set",
      "tracker.enabled=false",
      "--set",
      "tracker.plausible_region_m=-23,-90,241,70"};
  ASSERT_EQ(cosim(args, dir_ / "sweep.log"), 1) << readFile(dir_ / "sweep.log");
  const std::string log = readFile(dir_ / "sweep.log");
  const std::string good_id = "buildings_file" + idSafeForTest(good.string());
  const std::string bad_id = "buildings_file" + idSafeForTest(bad.string());
  EXPECT_NE(log.find("failed   " + bad_id), std::string::npos) << log;
  EXPECT_NE(log.find("bad.poly.xml"), std::string::npos)
      << "the worker's message is shown: " << log;
  EXPECT_NE(log.find("1 failed"), std::string::npos) << "counted apart from the done: " << log;
  EXPECT_TRUE(fs::exists(out / "jobs" / good_id / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "jobs" / bad_id));
  const ordered_json record = readJsonFile(out / "failed" / (bad_id + ".json"));
  EXPECT_EQ(record.value("exit_code", -1), 1);
  EXPECT_TRUE(fs::exists(out / "logs" / (bad_id + ".err")));
  const ordered_json sweep = readJsonFile(out / "sweep.json");
  EXPECT_EQ(sweep.value("/counts/failed"_json_pointer, -1), 1);
  EXPECT_EQ(sweep.value("/counts/done"_json_pointer, -1), 1);
}

TEST_F(SweepTest, AnOutThatIsNotASweepIsRefused) {
  const fs::path out = dir_ / "mine";
  fs::create_directories(out);
  std::ofstream(out / "data.csv") << "1,2\n";
  EXPECT_EQ(cosim({"sweep", "--config", kDefaultIni, "--out", out.string(), "--seeds", "1,2"},
                  dir_ / "mine.log"),
            2)
      << readFile(dir_ / "mine.log");
  EXPECT_NE(readFile(dir_ / "mine.log").find("not a sweep directory"), std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);
}

TEST_F(SweepTest, BadValuesStopBeforeAnythingIsWritten) {
  const fs::path out = dir_ / "sweep";
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--speeds", "60,fast"},
                                                {"--lanes", "3,99"},
                                                {"--truck-shares", "0.1,1.5"},
                                                {"--seeds", "1,1"},
                                                {"--axis", "no.such_key=1,2"},
                                                {"--set", "ego.lane=2", "--lanes", "1,2"}}) {
    std::vector<std::string> args = {"sweep", "--config", kDefaultIni, "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_EQ(cosim(args, dir_ / "bad.log"), 2)
        << extra[0] << " " << extra[1] << ": " << readFile(dir_ / "bad.log");
    EXPECT_FALSE(fs::exists(out)) << extra[0] << " " << extra[1];
  }
}

}  // namespace
}  // namespace canyon::cosim

namespace canyon::cosim {
namespace {

TEST_F(SweepTest, TheEgoIsInsertedAtEveryLaneSpeedDensityAndStart) {
  // Slower and faster than each lane's limit, dense traffic, starts over the BS-covered range:
  // a refused start is cleared (CoSimulation::clearEgoInsertionGap), never a failed job.
  const fs::path out = dir_ / "sweep";
  const std::vector<std::string> args = {"sweep",
                                         "--config",
                                         kDefaultIni,
                                         "--out",
                                         out.string(),
                                         "--speeds",
                                         "30,60",
                                         "--lanes",
                                         "0,1,2,3",
                                         "--densities",
                                         "50,100",
                                         "--axis",
                                         "ego.start_x_m=70,130",
                                         "--set",
                                         "run.duration_s=0.05",
                                         "--set",
                                         "tracker.enabled=false"};
  ASSERT_EQ(cosim(args, dir_ / "sweep.log"), 0) << readFile(dir_ / "sweep.log");
  int cleared = 0, jobs = 0;
  for (const auto& e : fs::directory_iterator(out / "jobs")) {
    const ordered_json s = readJsonFile(e.path() / "summary.json");
    ASSERT_NE(member(s, "ego_insertion_cleared_vehicles"), nullptr) << e.path();
    cleared += s.at("ego_insertion_cleared_vehicles").get<int>() > 0 ? 1 : 0;
    ++jobs;
  }
  EXPECT_EQ(jobs, 32);
  EXPECT_GT(cleared, 0) << "no start needed clearing: the test no longer exercises the rule";
}

}  // namespace
}  // namespace canyon::cosim
