// PNG files round-trip every pixel exactly, are written atomically, and damaged or
// missing files are refused with the file named.
#include "humanfit/render/png_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "test_support/error_message.h"
#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

TEST(PngIo, RoundTripsEveryPixelAndTheSize) {
  Image image(37, 21);
  std::mt19937 random(5);
  for (std::uint8_t& byte : image.bytes()) byte = static_cast<std::uint8_t>(random());
  testing::TemporaryDirectory folder("humanfit_png");
  writePng(image, folder.file("noise.png"));
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"noise.png"});  // no temporary file left
  const std::string bytes = testing::readFileBytes(folder.file("noise.png"));
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const Image decoded = readPng(folder.file("noise.png"));
  ASSERT_EQ(decoded.width(), 37);
  ASSERT_EQ(decoded.height(), 21);
  EXPECT_EQ(decoded.bytes(), image.bytes());
}

TEST(PngIo, RefusesDamagedAndMissingFiles) {
  testing::TemporaryDirectory folder("humanfit_png");
  std::vector<std::uint8_t> bytes = encodePng(Image(8, 8, {10, 20, 30}));
  std::ofstream(folder.file("text.png")) << "not a picture\n";
  EXPECT_THAT(testing::errorMessage([&] { readPng(folder.file("text.png")); }),
              HasSubstr("text.png': not a readable PNG"));
  bytes.resize(bytes.size() - 20);  // cut inside the image data
  EXPECT_THAT(testing::errorMessage([&] { decodePng(bytes, "cut.png"); }), HasSubstr("cut.png: "));
  EXPECT_THAT(testing::errorMessage([&] { readPng(folder.file("none.png")); }),
              HasSubstr("cannot read '" + folder.file("none.png") + "'"));
  EXPECT_THAT(testing::errorMessage([&] { writePng(Image(4, 4), folder.file("no/such/folder/a.png")); }),
              HasSubstr("cannot write '" + folder.file("no/such/folder/a.png") + "'"));
}

TEST(Image, RefusesSizesOutOfRange) {
  EXPECT_THAT(testing::errorMessage([] { Image(0, 5); }), HasSubstr("image size 0x5 is out of range"));
  EXPECT_THAT(testing::errorMessage([] { Image(20000, 5); }), HasSubstr("1 to 16384 pixels"));
}

}  // namespace
}  // namespace humanfit
