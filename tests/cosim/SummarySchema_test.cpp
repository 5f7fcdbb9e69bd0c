// docs/summary.schema.json against real summaries (the committed results of `cosim run` and
// `cosim import`) and against summaries it must reject. Fresh runs' summaries are checked in
// Sweep_integration_test.cpp.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cosim/records/OrderedJsonFile.h"
#include "tests/cosim/JsonSchemaCheck.h"

namespace canyon::cosim {
namespace {

using nlohmann::ordered_json;
using testing::schemaErrors;

const std::string kSchema = CANYON_SOURCE_DIR "/docs/summary.schema.json";

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += s + "\n";
  return out;
}

ordered_json parse(const std::string& text) {
  return parseJson(text, "test");
}

// A summary with every key the run and the tracker write, ukf/vpchat/vochat included.
const char* kFull = R"({
  "provenance": {"version": "0.1.0", "git_describe": "673f589-dirty",
                 "git_commit": "673f58900000000000000000000000000000000a", "source_dirty": "yes",
                 "build_type": "Release", "compiler": "GNU 12.2.0", "compiler_flags": "-O3",
                 "instruction_set": "x86-64 sse2", "cpu_supports": "sse2 avx2 fma"},
  "steps": 250, "end": "completed",
  "ego_lateral_offset_abs_m": {"p50": 0.004, "p80": 0.02, "p95": 0.02, "mean": 0.009},
  "ego_heading_deviation_abs_deg": {"p50": 0.06, "p80": 0.16, "p95": 0.22, "mean": 0.08},
  "channel": {
    "los_blocked_fraction": {"front": 0, "back": 0.1, "right": 0, "left": 0, "all_arrays": 0},
    "paths_per_step_median": {"front": 8, "back": 7, "right": 7.5, "left": 7},
    "strongest_path_snr_db": {"min": 31.9, "median": 42.8, "max": 49.2},
    "acquisition": {"timing": "detected", "false_alarm_probability": 1e-3, "searches": 12,
                    "misses": 1, "late_locks": 0, "early_locks": 0,
                    "timing_error_ns": {"median": 0.4, "abs_p95": 1.1, "min": -0.2, "max": 1.3}}},
  "orientation_mode": "true_for_evaluation",
  "position_error_m": {
    "wls": {"p50": 0.1, "p80": 0.2, "p95": 0.4, "mean": 0.15},
    "ekf": {"p50": 0.1, "p80": 0.2, "p95": 0.4, "mean": 0.15},
    "ukf": {"p50": 0.1, "p80": 0.2, "p95": 0.4, "mean": 0.15},
    "vpchat": {"p50": 0.1, "p80": 0.2, "p95": 0.4, "mean": 0.15}},
  "orientation_error_deg": {"vochat": {"p50": 0.5, "p80": 1, "p95": 2, "mean": 0.7}},
  "channel_error": {
    "delay_ns": {"p50": 0.1, "p80": 36, "p95": 43}, "aoa_az_deg": {"p50": 1, "p80": 30, "p95": 106},
    "aoa_el_deg": {"p50": 0.1, "p80": 2, "p95": 6}, "aod_az_deg": {"p50": 0.1, "p80": 4, "p95": 14},
    "aod_el_deg": {"p50": 0.1, "p80": 2, "p95": 6}, "matched_paths": 1308,
    "strong_paths": {"delay_ns": {"p50": 0.1, "p80": 41, "p95": 44}},
    "weak_paths": null},
  "track": {"no_fix_steps": 0, "losses": 2, "reacquisitions": 2},
  "crlb": {
    "position_m": {"p50": 2e-5, "p80": 6e-5, "p95": 1e-4, "mean": 4e-5},
    "heading_deg": {"p50": 1e-5, "p80": 3e-5, "p95": 7e-5, "mean": 2e-5},
    "clock_ns": {"p50": 7e-5, "p80": 2e-4, "p95": 3e-4, "mean": 1e-4},
    "position_known_heading_m": null,
    "delay_ns": {"p50": 6e-6, "p80": 3e-5, "p95": 2e-4, "mean": 4e-5},
    "aoa_az_deg": {"p50": 8e-5, "p80": 4e-4, "p95": 4e-3, "mean": 1e-3},
    "aoa_el_deg": {"p50": 6e-5, "p80": 3e-4, "p95": 4e-3, "mean": 1e-3},
    "aod_az_deg": {"p50": 8e-5, "p80": 4e-4, "p95": 3e-3, "mean": 8e-4},
    "aod_el_deg": {"p50": 6e-5, "p80": 3e-4, "p95": 2e-3, "mean": 4e-4},
    "bounded_steps": 250, "unbounded_steps": 0, "reference_paths": 1000,
    "los_reference_paths": 900},
  "efficiency": {"wls": {"position": 2e4, "position_known_heading": 2.1e4},
                 "ekf": {"position": 3e4, "heading": 4e4}, "vochat": {"heading": 5e3},
                 "fused": {"position": 1e3}},
  "timing_ms_per_step": {"raytrace": 0.3, "radio": 1.7, "fmomp": 21.9, "localization": 0.04,
                         "nets": 1.2, "crlb": 2.5, "sumo": 0.47, "driver": 0.004, "total": 26.5,
                         "over_budget_fraction": 0.25}
})";

class SummarySchema : public ::testing::Test {
 protected:
  ordered_json schema_ = readJsonFile(kSchema);
};

TEST_F(SummarySchema, IsADraft07Schema) {
  ASSERT_TRUE(schema_.is_object());
  EXPECT_EQ(memberText(schema_, "$schema"), "http://json-schema.org/draft-07/schema#");
  // Every top-level key is documented.
  ASSERT_NE(member(schema_, "properties"), nullptr);
  for (const auto& [key, sub] : schema_.at("properties").items())
    EXPECT_NE(member(sub, "description"), nullptr) << key;
}

TEST_F(SummarySchema, CommittedRunAndImportSummariesAreValid) {
  for (const char* f : {"/results/default-run/summary.json", "/results/ds1-import/summary.json",
                        "/results/crlb/default-summary.json", "/results/crlb/ds1-summary.json"}) {
    const ordered_json summary = readJsonFile(std::string(CANYON_SOURCE_DIR) + f);
    const std::vector<std::string> errors = schemaErrors(schema_, summary);
    EXPECT_TRUE(errors.empty()) << f << ":\n" << joined(errors);
  }
}

TEST_F(SummarySchema, AcceptsEveryEstimatorAndTrackerOffSummaries) {
  EXPECT_TRUE(schemaErrors(schema_, parse(kFull)).empty())
      << joined(schemaErrors(schema_, parse(kFull)));
  // Tracker off: no estimator keys at all.
  const ordered_json off = parse(R"({"steps": 10, "end": "ego_collided", "end_message": "x",
    "channel": {"los_blocked_fraction": {"front": 1, "back": 1, "right": 1, "left": 1,
                                         "all_arrays": 1},
                "paths_per_step_median": {"front": 0, "back": 0, "right": 0, "left": 0}},
    "timing_ms_per_step": {"raytrace": 0.3, "radio": 1.7, "total": 2}})");
  EXPECT_TRUE(schemaErrors(schema_, off).empty()) << joined(schemaErrors(schema_, off));
}

TEST_F(SummarySchema, RejectsUnknownKeysWrongTypesAndMissingKeys) {
  struct Case {
    const char* what;
    std::string from, to;  ///< replace `from` by `to` in kFull
  };
  const std::vector<Case> cases = {
      {"unknown top-level key", R"("steps": 250,)", R"("steps": 250, "stepz": 1,)"},
      {"unknown estimator", R"("vpchat": {"p50")", R"("foo": {"p50")"},
      {"missing percentile", R"("p50": 0.5, "p80": 1, )", R"("p50": 0.5, )"},
      {"steps as text", R"("steps": 250)", R"("steps": "250")"},
      {"fraction above 1", R"("back": 0.1)", R"("back": 1.5)"},
      {"unknown end", R"("end": "completed")", R"("end": "finished")"},
      {"negative error", R"("mean": 0.7)", R"("mean": -0.7)"},
      {"missing timing total", R"(, "total": 26.5)", ""},
      {"unknown timing stage", R"("nets": 1.2)", R"("gpu": 1.2)"},
      {"unknown efficiency ratio", R"("heading": 5e3)", R"("speed": 5e3)"},
      {"negative efficiency", R"("position": 1e3)", R"("position": -1e3)"},
      {"missing provenance commit", R"("git_commit": "673f58900000000000000000000000000000000a",)",
       ""},
      {"unknown dirty state", R"("source_dirty": "yes")", R"("source_dirty": "maybe")"},
      {"unknown provenance key", R"("version": "0.1.0",)", R"("version": "0.1.0", "host": "x",)"},
      {"false alarm probability 0", R"("false_alarm_probability": 1e-3)",
       R"("false_alarm_probability": 0)"},
      {"false alarm probability 1", R"("false_alarm_probability": 1e-3)",
       R"("false_alarm_probability": 1)"},
      {"over-budget share above 1", R"("over_budget_fraction": 0.25)",
       R"("over_budget_fraction": 1.25)"},
      {"missing crlb position",
       R"("position_m": {"p50": 2e-5, "p80": 6e-5, "p95": 1e-4, "mean": 4e-5},)", ""},
  };
  for (const Case& c : cases) {
    std::string text = kFull;
    const std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.what;
    text.replace(at, c.from.size(), c.to);
    EXPECT_FALSE(schemaErrors(schema_, parse(text)).empty()) << c.what << " was accepted";
  }
  const ordered_json no_steps = parse(R"({"channel": {}, "timing_ms_per_step": {"total": 1}})");
  EXPECT_FALSE(schemaErrors(schema_, no_steps).empty());
}

}  // namespace
}  // namespace canyon::cosim
