// view/image.h, view/headless.h, view/renderer.h: PNG round trips and comparisons; an EGL context
// and framebuffer of the asked size that reads back what was cleared into it; a renderer that
// draws a draw list into it (built with headless rendering only).
#include <gtest/gtest.h>

#include <GL/gl.h>

#include "segue/sample/locomotion.h"
#include "segue/view/offscreen.h"
#include "segue/view/headless.h"
#include "segue/view/image.h"
#include "segue/view/renderer.h"
#include "test_util.h"

using namespace segue;

namespace {
Image gradient(int w, int h) {
  Image im{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h * 4))};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = im.rgba.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 4;
      p[0] = static_cast<std::uint8_t>(x * 7);
      p[1] = static_cast<std::uint8_t>(y * 11);
      p[2] = static_cast<std::uint8_t>(x + y);
      p[3] = 255;
    }
  return im;
}
}  // namespace

TEST(Image, PngRoundTripsExactly) {
  const Image a = gradient(37, 21);
  const std::string path = test::temp_path("g.png");
  ASSERT_TRUE(write_png(path, a).ok());
  auto b = read_png(path);
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  EXPECT_EQ(b->width, 37);
  EXPECT_EQ(b->height, 21);
  const ImageDiff d = compare_images(a, *b, 0);
  EXPECT_EQ(d.max_channel_diff, 0);
  EXPECT_EQ(d.mismatched, 0);
  EXPECT_EQ(d.pixels, 37 * 21);
}

TEST(Image, DifferencesAreCountedAndBadFilesRefused) {
  Image a = gradient(8, 8), b = a;
  b.rgba[0] = static_cast<std::uint8_t>(b.rgba[0] + 9);
  EXPECT_EQ(compare_images(a, b, 10).mismatched, 0);
  EXPECT_EQ(compare_images(a, b, 5).mismatched, 1);
  EXPECT_EQ(compare_images(a, b, 5).max_channel_diff, 9);
  EXPECT_EQ(compare_images(a, gradient(4, 4), 0).mismatched, 64);  // sizes differ: every pixel
  EXPECT_FALSE(read_png(test::temp_path("missing.png")).ok());
  EXPECT_FALSE(write_png(test::temp_path("no/such/dir/x.png"), a).ok());
}

TEST(Headless, AFramebufferOfTheAskedSizeReadsBackItsClearColour) {
  auto gl = HeadlessGl::create(64, 32);
  ASSERT_TRUE(gl.ok()) << gl.error().to_string();
  (*gl)->bind();
  glClearColor(1.0f, 0.5f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  std::vector<std::uint8_t> px;
  (*gl)->read_rgba(px);
  ASSERT_EQ(px.size(), 64u * 32u * 4u);
  EXPECT_EQ(px[0], 255);
  EXPECT_NEAR(px[1], 128, 1);
  EXPECT_EQ(px[2], 0);
}

TEST(Renderer, DrawsACharacterOverTheBackground) {
  auto gl = HeadlessGl::create(160, 90);
  ASSERT_TRUE(gl.ok());
  (*gl)->bind();
  auto r = Renderer::create();
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const Skeleton s = sample_humanoid();
  std::vector<Character> cs{Character::make("walk", s, generate_locomotion(s, builtin_sample_specs().front(), 30))};
  const Camera cam = initial_camera(cs, CameraMode::Track, 10);
  RenderStyle style;
  style.grid_on = style.shadow_on = false;
  (*r)->draw(DrawList{}, cam, 0, 0, 160, 90, style);
  std::vector<std::uint8_t> empty, full;
  (*gl)->read_rgba(empty);
  (*r)->draw(build_draw_list(cs, {10}, {}), cam, 0, 0, 160, 90, style);
  (*gl)->read_rgba(full);
  long long changed = 0;
  for (std::size_t i = 0; i < empty.size(); i += 4) changed += empty[i] != full[i] || empty[i + 1] != full[i + 1] || empty[i + 2] != full[i + 2];
  EXPECT_GT(changed, 200);  // the body covers a good part of a 160 x 90 frame
}
