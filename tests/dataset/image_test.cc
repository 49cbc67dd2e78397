// Depth images (dataset/image.h): what is read as depth and what is refused.
#include "dataset/image.h"

#include <gtest/gtest.h>

#include <string>

#include "core/input_error.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

TEST(DepthImage, ReadsSixteenBitAndScales) {
  const test_support::TempDir dir("depth");
  DepthImage d{3, 2, {0, 100, 200, 300, 400, 65535 * 0.1f}};
  SaveDepthPng(dir / "d.png", d, 0.1);  // raw = round(mm / 0.1)
  const DepthImage back = LoadDepthImage(dir / "d.png", 0.1);
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  // float32(raw) * float32(0.1), as bop_toolkit: raw 1000 -> 100.0f exactly in float.
  EXPECT_EQ(back.at(1, 0), 1000.0f * 0.1f);
  EXPECT_EQ(back.at(0, 0), 0.0f);
}

TEST(DepthImage, RefusesRgbAndEightBitImages) {
  const test_support::TempDir dir("depth_bad");
  RgbImage rgb{4, 4, std::vector<std::uint8_t>(48, 7)};
  SaveRgbPng(dir / "rgb.png", rgb);
  Mask mask{4, 4, std::vector<std::uint8_t>(16, 1)};
  SaveMaskPng(dir / "mask.png", mask);
  for (const auto& [name, what] :
       {std::pair<std::string, std::string>{"rgb.png", "depth image has 3 channels"},
        {"mask.png", "depth image is 8-bit"}}) {
    SCOPED_TRACE(name);
    try {
      LoadDepthImage(dir / name, 1.0);
      FAIL() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / name).string());
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace bopeval
