// The trace plot helper: runs scripts/plot_trace.py on a traced canyon step (skipped when this
// machine has no python3 with matplotlib and h5py), and reports missing tools clearly.
#include "cosim/records/TracePlot.h"
#include "cosim/sumo/NetFile.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/sources/SyntheticTraffic.h"
#include "cosim/config/ResourcePaths.h"

namespace canyon::cosim {
using namespace canyon::channel;  // the traced scene
namespace {

namespace fs = std::filesystem;
const std::string kScript = std::string(CANYON_SOURCE_DIR) + "/scripts/plot_trace.py";

bool haveMatplotlib() {
  return checkPython(pythonInterpreter()).empty();
}

struct Fixture {
  Scene scene =
      loadScene(std::string(CANYON_SOURCE_DIR) + "/scenarios/urban_canyon/canyon.poly.xml");
  TrafficSnapshot snap;
  PathSet paths;
  Fixture() {
    SyntheticTrafficOptions t;
    t.num_vehicles = 30;
    EgoPose ego;
    ego.center_world_m = Eigen::Vector2d(130, -1.75);
    snap = makeSyntheticTraffic(t, ego);
    ImageMethodTracer tracer(scene, radio::BsArray{}, radio::EgoArrayLayout{});
    tracer.paths(snap, &paths);
  }
  TracePlotInput input() const {
    TracePlotInput in;
    in.scene = &scene;
    in.snapshot = &snap;
    in.paths = &paths;
    in.title = "test";
    in.lanes = cosim::readNetLaneShapes(std::string(CANYON_SOURCE_DIR) +
                                        "/scenarios/crossroads/crossroads.net.xml");
    return in;
  }
};

TEST(TracePlot, WritesAPng) {
  if (!haveMatplotlib()) GTEST_SKIP() << checkPython(pythonInterpreter());
  const Fixture f;
  const fs::path png = fs::temp_directory_path() / "canyon_trace_plot_test.png";
  fs::remove(png);
  TracePlotOptions o;
  o.script_path = kScript;
  o.python = pythonInterpreter();
  std::string error;
  ASSERT_TRUE(writeTracePlot(f.input(), png.string(), o, &error)) << error;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(png), 10000u);
  EXPECT_FALSE(fs::exists(stagingPathOf(png))) << "staging left";
  fs::remove(png);
}

TEST(TracePlot, MissingPythonOrScriptIsAClearError) {
  const Fixture f;
  TracePlotOptions o;
  o.script_path = kScript;
  o.python = "/nonexistent/python3";
  std::string error;
  EXPECT_FALSE(writeTracePlot(f.input(), "/tmp/never.png", o, &error));
  EXPECT_NE(error.find("python3 not found"), std::string::npos) << error;
  o = {};
  o.script_path = "/nonexistent/plot_trace.py";
  EXPECT_FALSE(writeTracePlot(f.input(), "/tmp/never.png", o, &error));
  EXPECT_NE(error.find("script not found"), std::string::npos) << error;
  // A python without matplotlib: /bin/false stands in (it exits non-zero).
  o = {};
  o.script_path = kScript;
  o.python = "/bin/false";
  EXPECT_FALSE(writeTracePlot(f.input(), "/tmp/never.png", o, &error));
  EXPECT_NE(error.find("matplotlib"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists("/tmp/never.png"));
}

}  // namespace
}  // namespace canyon::cosim
