// OpenStreetMap's building tags: lengths with units, storeys, materials.
#include "channel/raytrace/BuildingTags.h"

#include <string>

#include <gtest/gtest.h>

namespace canyon::channel {
namespace {

double length(const char* text) {
  double m = -1.0;
  EXPECT_TRUE(parseOsmLength_m(text, &m)) << text;
  return m;
}

TEST(BuildingTags, LengthsInEveryUnitOsmAllows) {
  EXPECT_DOUBLE_EQ(length("12"), 12.0);
  EXPECT_DOUBLE_EQ(length(" 12.5 "), 12.5);
  EXPECT_DOUBLE_EQ(length("12 m"), 12.0);
  EXPECT_DOUBLE_EQ(length("12m"), 12.0);
  EXPECT_DOUBLE_EQ(length("0.05 km"), 50.0);
  EXPECT_DOUBLE_EQ(length("100 ft"), 30.48);
  EXPECT_DOUBLE_EQ(length("12'"), 12 * 0.3048);
  EXPECT_DOUBLE_EQ(length("12'6\""), 12 * 0.3048 + 6 * 0.0254);
  EXPECT_DOUBLE_EQ(length("1 mi"), 1609.344);
}

TEST(BuildingTags, RejectsWhatIsNotALength) {
  double m = 7.0;
  for (const char* bad :
       {"", "m", "tall", "12 meters", "12 m high", "12'6", "nan", "inf", "1e999", "12,5", "~10"}) {
    EXPECT_FALSE(parseOsmLength_m(bad, &m)) << "'" << bad << "' was accepted";
    EXPECT_EQ(m, 7.0) << "a rejected text must not write the output";
  }
}

TEST(BuildingTags, MaterialsMapToP2040Classes) {
  MaterialId id = MaterialId::kVacuum;
  ASSERT_TRUE(materialFromOsm("glass", &id));
  EXPECT_EQ(id, MaterialId::kGlass);
  ASSERT_TRUE(materialFromOsm("Reinforced_Concrete", &id));
  EXPECT_EQ(id, MaterialId::kConcrete);
  ASSERT_TRUE(materialFromOsm("stone", &id));
  EXPECT_EQ(id, MaterialId::kBrick);
  ASSERT_TRUE(materialFromOsm(" steel ", &id));
  EXPECT_EQ(id, MaterialId::kMetal);
  ASSERT_TRUE(materialFromOsm("timber_framing", &id));
  EXPECT_EQ(id, MaterialId::kWood);
  EXPECT_FALSE(materialFromOsm("adobe", &id));
  EXPECT_FALSE(materialFromOsm("", &id));
}

TEST(BuildingTags, OptionsNameTheFieldAndRange) {
  std::string why;
  EXPECT_TRUE(BuildingTagOptions{}.IsValid(&why));
  BuildingTagOptions o;
  o.level_height_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("level_height_m"), std::string::npos) << why;
  o = BuildingTagOptions{};
  o.default_height_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("default_height_m"), std::string::npos) << why;
}

}  // namespace
}  // namespace canyon::channel
