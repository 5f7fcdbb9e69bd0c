// What the loop tells our receiver from the configuration: the back-lobe resolution follows the
// ego elements' pattern (a hardware fact), and the user's switch.
#include <gtest/gtest.h>

#include <string>

#include "cosim/config/CosimConfig.h"
#include "cosim/loop/ReceiverLoop.h"

namespace canyon::cosim {
namespace {

const std::string kDefaultIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

TEST(ReceiverLoopOptions, BackLobesAreResolvedOnlyWhereTheElementsHaveABackLobe) {
  // The default world mounts the elements on the body: nothing arrives from behind.
  EXPECT_FALSE(channelTrackerOptions(loadCosimConfig(kDefaultIni, {})).back_lobe.enabled);
  EXPECT_TRUE(
      channelTrackerOptions(loadCosimConfig(kDefaultIni, {"raytrace.ego_pattern=3gpp38901"}))
          .back_lobe.enabled);
  EXPECT_FALSE(channelTrackerOptions(loadCosimConfig(kDefaultIni, {"raytrace.ego_pattern=3gpp38901",
                                                                   "tracker.back_lobe_resolution="
                                                                   "false"}))
                   .back_lobe.enabled);
}

}  // namespace
}  // namespace canyon::cosim
