// Headless rendering (EGL surfaceless): a golden image, the skeleton where its joints project,
// frames that change as the motion plays, videos of the right length.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <set>
#include <sys/wait.h>

#include "segue/database/database.h"
#include "segue/io/bvh.h"
#include "segue/io/load.h"
#include "segue/io/motion.h"
#include "segue/io/scene.h"
#include "segue/retarget/definition.h"
#include "segue/sample/locomotion.h"
#include "segue/view/offscreen.h"
#include "test_util.h"

using namespace segue;

#if defined(__SANITIZE_ADDRESS__)
// Mesa's llvmpipe keeps allocations alive until exit.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libLLVM\nleak:libgallium\nleak:swrast_dri\nleak:libEGL_mesa\nleak:libglapi\nleak:libdrm\n";
}
#endif

namespace {
Character sample_walk() {
  const Skeleton s = sample_humanoid();
  return Character::make("walk", s, generate_locomotion(s, builtin_sample_specs().front(), 30));
}

OffscreenRenderer& renderer(int w, int h) {
  static std::unique_ptr<OffscreenRenderer> r;
  if (!r || r->width() != w || r->height() != h) {
    auto made = OffscreenRenderer::create(w, h);
    if (!made) {
      ADD_FAILURE() << made.error().to_string();
      std::abort();
    }
    r = std::move(made).value();
  }
  return *r;
}

Image render(const std::vector<Character>& cs, int frame, const SceneOptions& so, Camera* out_cam = nullptr, int w = 320, int h = 180) {
  Camera cam = initial_camera(cs, CameraMode::Track, frame);
  Image im;
  renderer(w, h).render(build_draw_list(cs, {frame}, so), cam, im);
  if (out_cam) *out_cam = cam;
  return im;
}

const std::uint8_t* px(const Image& im, int x, int y) {
  return im.rgba.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(x)) * 4;
}
}  // namespace

TEST(Render, MatchesTheGoldenImage) {
  const Image im = render({sample_walk()}, 40, {});
  const std::string golden = std::string(SEGUE_GOLDEN) + "/walk_frame40_320x180.png";
  if (std::getenv("SEGUE_UPDATE_GOLDEN")) {
    ASSERT_TRUE(write_png(golden, im).ok());
  }
  auto want = read_png(golden);
  ASSERT_TRUE(want.ok()) << want.error().to_string();
  const ImageDiff d = compare_images(im, *want, 16);
  // Small differences (another Mesa build's rounding) pass; a moved bone does not.
  EXPECT_LT(static_cast<double>(d.mismatched) / static_cast<double>(d.pixels), 0.003)
      << d.mismatched << " of " << d.pixels << " pixels differ, by up to " << d.max_channel_diff;
  if (d.mismatched > 0) {
    const std::string actual = ::testing::TempDir() + "/segue_render_actual.png";  // kept for a look
    EXPECT_TRUE(write_png(actual, im).ok());
    std::printf("rendered image differs from %s: see %s\n", golden.c_str(), actual.c_str());
  }
}

// One file per rig family of the shared data, drawn as segue render draws it (the mannequin, the
// track camera): a golden image each, so a body that goes wrong on one rig shows here.
TEST(Render, EveryRigFamilyMatchesItsGoldenImage) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const std::pair<const char*, const char*> families[] = {{"bandai", "bandai-namco/dataset-1_walk_normal_001.bvh"},
                                                          {"cc", "cmu-iclone/001_01.bvh"},
                                                          {"cc_z_up", "cmu-iclone/002_01.bvh"},
                                                          {"cmu_asf", "cmu-fairmotion/01_01.amc"},
                                                          {"cmu_bvh", "cmu-fairmotion/01_01.bvh"},
                                                          {"daz", "cmu-daz-ganimator-pr17/08_01_trimmed.bvh"},
                                                          {"mixamo", "mixamo-bvh-python/test_freebvh.bvh"},
                                                          {"mixamo_joe", "mixamo-ganimator/Joe_Walk-In-Circle.bvh"},
                                                          {"mocapbank", "mocapbank-bvh-python/test_mocapbank.bvh"},
                                                          {"xia", "xia-ganimator/xia_normal.bvh"},
                                                          {"cmu31", "cmu31-deepmotionediting/example.bvh"},
                                                          {"crab", "truebones-ganimator/Crab-dance-long.bvh"}};
  for (const auto& [name, file] : families) {
    auto lm = load_motion(root + "/" + file);
    ASSERT_TRUE(lm.ok()) << file;
    const std::vector<Character> cs{Character::make(name, lm->motion.skeleton, lm->motion.clip)};
    const Image im = render(cs, 40, {});
    const std::string golden = std::string(SEGUE_GOLDEN) + "/family_" + name + "_320x180.png";
    if (std::getenv("SEGUE_UPDATE_GOLDEN")) {
      ASSERT_TRUE(write_png(golden, im).ok());
    }
    auto want = read_png(golden);
    ASSERT_TRUE(want.ok()) << want.error().to_string();
    const ImageDiff d = compare_images(im, *want, 16);
    EXPECT_LT(static_cast<double>(d.mismatched) / static_cast<double>(d.pixels), 0.003)
        << name << ": " << d.mismatched << " of " << d.pixels << " pixels differ";
  }
}

// Blockman (shared/characters: a checker-textured body, a plain blue head) is drawn with its
// texture and colours; the same meshes without their materials are one flat colour.
TEST(Render, ACharacterIsDrawnWithItsTextureAndColours) {
  const std::string file = test::shared_data() + "/../characters/blockman/blockman.glb";
  if (test::shared_data().empty() || !std::filesystem::exists(file)) GTEST_SKIP() << "no shared blockman";
  auto sc = read_scene(file);
  ASSERT_TRUE(sc.ok()) << sc.error().to_string();
  struct Counts {
    long long blue = 0, body = 0;
    std::size_t colours = 0;
  };
  const auto count = [&](bool authored) {
    std::vector<SkinnedMesh> meshes = sc->meshes;
    for (SkinnedMesh& m : meshes) m.material.authored = authored;
    const std::vector<Character> cs{Character::make("blockman", sc->skeleton, sc->clip, character_color(0), meshes)};
    const Image im = render(cs, 0, {}, nullptr, 320, 400);
    Counts c;
    std::set<int> seen;
    for (std::size_t p = 0; p < im.rgba.size(); p += 4) {
      const int r = im.rgba[p], g = im.rgba[p + 1], b = im.rgba[p + 2];
      if (b > 140 && r < 110 && b > g + 40) ++c.blue;
      // Body pixels: saturated (the sky, ground and grid are greys and pale blues).
      if (std::max({r, g, b}) - std::min({r, g, b}) > 60) {
        ++c.body;
        seen.insert((r >> 5) * 64 + (g >> 5) * 8 + (b >> 5));
      }
    }
    c.colours = seen.size();
    return c;
  };
  const Counts authored = count(true), flat = count(false);
  std::printf("authored: %lld blue, %zu colours; flat: %lld blue, %zu colours\n", authored.blue, authored.colours, flat.blue, flat.colours);
  EXPECT_GT(authored.blue, 120) << "the blue head";
  EXPECT_LT(flat.blue, 20);
  EXPECT_GT(authored.colours, 3 * std::max<std::size_t>(flat.colours, 4)) << "the colour grid's many hues against one shaded colour";
  EXPECT_GT(authored.body, 600);
}

TEST(Render, TheSkeletonIsWhereItsJointsProject) {
  const Character walk = sample_walk();
  for (RenderMode mode : {RenderMode::Solid, RenderMode::Lines}) {
    SceneOptions so;
    so.mode = mode;
    Camera cam;
    const Image im = render({walk}, 25, so, &cam, 640, 360);
    const auto p = joint_positions(walk, 25);
    int hits = 0;
    for (const Vec3& q : p) {
      double x = 0, y = 0;
      ASSERT_TRUE(cam.project(q, im.width, im.height, x, y));
      bool orange = false;  // the character's colour (or its lighter joint shade) within 2 px
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int xi = static_cast<int>(x) + dx, yi = static_cast<int>(y) + dy;
          if (xi < 0 || yi < 0 || xi >= im.width || yi >= im.height) continue;
          const std::uint8_t* c = px(im, xi, yi);
          orange = orange || (c[0] > c[2] + 60 && c[0] > 120);
        }
      hits += orange;
    }
    EXPECT_GE(hits, static_cast<int>(p.size()) * 9 / 10) << (mode == RenderMode::Solid ? "solid" : "lines");
    // And the background is not the character's colour far from it.
    const std::uint8_t* corner = px(im, 2, 2);
    EXPECT_FALSE(corner[0] > corner[2] + 60);
  }
}

TEST(Render, FramesChangeAsTheMotionPlays) {
  const Character walk = sample_walk();
  const Image a = render({walk}, 0, {}), b = render({walk}, 15, {});
  const ImageDiff d = compare_images(a, b, 16);
  EXPECT_GT(d.mismatched, d.pixels / 200);
  SceneOptions lines;
  lines.mode = RenderMode::Lines;
  EXPECT_GT(compare_images(a, render({walk}, 0, lines), 16).mismatched, d.pixels / 200);
}

TEST(Render, VideosHaveTheirFrameCountAndSize) {
  if (std::system("command -v ffprobe >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg absent";
  for (const char* ext : {".mp4", ".gif"}) {
    const std::string path = test::temp_path(std::string("video") + ext);
    auto v = VideoWriter::open(path, 96, 64, 30);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    const Character walk = sample_walk();
    Image im;
    for (int f = 0; f < 12; ++f) {
      Camera cam = initial_camera({walk}, CameraMode::Track, f);
      renderer(96, 64).render(build_draw_list({walk}, {f}, {}), cam, im);
      ASSERT_TRUE(v->add(im.rgba).ok());
    }
    ASSERT_TRUE(v->finish().ok());
    const std::string probe = test::temp_path("probe.txt");
    ASSERT_EQ(
        std::system(("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height -of csv=p=0 '" + path + "' >" + probe)
                        .c_str()),
        0);
    std::ifstream in(probe);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "96,64,12") << ext;
  }
  EXPECT_FALSE(VideoWriter::open(test::temp_path("odd.mp4"), 95, 64, 30).ok());  // H.264 wants even sizes
  EXPECT_FALSE(VideoWriter::open(test::temp_path("x.avi"), 96, 64, 30).ok());
}

TEST(Render, TheCommandWritesPicturesAndRefusesBadInput) {
  const std::string dir = test::write_sample_clips("render_cli");
  const std::string cli = SEGUE_CLI;
  EXPECT_EQ(std::system((cli + " render " + dir + "/walk.bvh --out " + dir + "/walk.png --frames 10 --size 200x120 >/dev/null").c_str()), 0);
  auto im = read_png(dir + "/walk.png");
  ASSERT_TRUE(im.ok());
  EXPECT_EQ(im->width, 200);
  EXPECT_EQ(im->height, 120);
  EXPECT_EQ(std::system((cli + " render " + dir + "/walk.bvh " + dir + "/run.bvh --out " + dir +
                         "/two.gif --frames 0:9 --size 160x90 --mode lines --camera fixed >/dev/null")
                            .c_str()),
            0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/two.gif"));
  EXPECT_NE(std::system((cli + " render " + test::fixture("bad/29_value_not_a_number.bvh") + " --out " + dir + "/bad.png 2>/dev/null").c_str()), 0);
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.png"));
  EXPECT_NE(std::system((cli + " render " + dir + "/walk.bvh --out " + dir + "/x.png --frames 900 2>/dev/null").c_str()), 0);
}

// Several motions are all seen: side by side under the track camera, each character's colour
// covers part of the picture (the run used to leave the picture while the camera tracked the walk).
TEST(Render, SeveralMotionsAreAllInThePicture) {
  const std::string dir = test::write_sample_clips("render_group");
  const std::string cli = SEGUE_CLI;
  if (std::system((cli + " render --help >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "segue built without headless rendering";
  for (const char* frame : {"0", "60", "-1"}) {
    const std::string png = dir + "/two_" + frame + ".png";
    ASSERT_EQ(
        std::system(
            (cli + " render " + dir + "/walk.bvh " + dir + "/run.bvh -o " + png + " --frames " + frame + " --size 320x180 --no-trajectory >/dev/null").c_str()),
        0);
    auto im = read_png(png);
    ASSERT_TRUE(im.ok());
    int orange = 0, blue = 0;  // character_color(0) and (1), shaded
    for (int y = 0; y < im->height; ++y)
      for (int x = 0; x < im->width; ++x) {
        const std::uint8_t* c = px(*im, x, y);
        orange += c[0] > c[1] + 30 && c[1] > c[2] + 15;
        blue += c[2] > c[0] + 60 && c[2] > c[1] + 20;
      }
    // At the walk's last frame the run has long ended 10 m ahead: both are in the picture, smaller.
    const int least = std::string(frame) == "-1" ? 40 : 150;
    EXPECT_GT(orange, least) << "frame " << frame << ": the walk";
    EXPECT_GT(blue, least) << "frame " << frame << ": the run";
  }
}

// The viewer under Xvfb, driven by a script: each screenshot shows what it should.
namespace {
bool character_pixel_near(const Image& im, double x, double y, const std::uint8_t* bg) {
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int xi = static_cast<int>(x) + dx, yi = static_cast<int>(y) + dy;
      if (xi < 0 || yi < 0 || xi >= im.width || yi >= im.height) continue;
      const std::uint8_t* c = px(im, xi, yi);
      int diff = 0;
      for (int k = 0; k < 3; ++k) diff = std::max(diff, std::abs(c[k] - bg[k]));
      // Neither the sky nor the ground (light grey), nor a grid line.
      if (diff > 40 && !(c[0] > 200 && c[1] > 200 && c[2] > 200) && !(std::abs(c[0] - c[2]) < 12 && std::abs(c[0] - c[1]) < 12)) return true;
    }
  return false;
}
// Runs `CLI view --script SCRIPT` under Xvfb, the session's output in DIR/view.log. Returns the
// viewer's own exit code, kept inside the X session: xvfb-run's exit code can also be its own (5
// when it fails to remove its temporary directory, as it once did on CI after a good session).
std::string run_viewer_script(const std::string& cli, const std::string& script, const std::string& dir) {
  const std::string rc_file = dir + "/view.rc";
  std::filesystem::remove(rc_file);
  std::system(("xvfb-run -a -s '-screen 0 1280x720x24' sh -c '\"$0\" view --script \"$1\"; echo $? >\"$2\"' " + cli + " " + script + " " + rc_file + " > " +
               dir + "/view.log 2>&1")
                  .c_str());
  std::string rc;
  std::ifstream(rc_file) >> rc;
  return rc;
}
}  // namespace

TEST(Viewer, ScriptedSessionUnderXvfb) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run absent";
  const std::string cli = SEGUE_CLI;
  if (std::system((cli + " view --help >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "segue built without the viewer";
  const std::string dir = test::write_sample_clips("viewer");
  ASSERT_EQ(std::system((cli + " build " + dir + "/db.sqlite " + dir + " >/dev/null 2>&1").c_str()), 0);
  std::ofstream(dir + "/bad.bvh") << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n";
  const std::string script = dir + "/script.txt";
  std::ofstream(script) << "open " << dir << "/walk.bvh\nopen " << dir << "/run.bvh\nwait 2\nscreenshot " << dir << "/s1.png\nplay\nwait 30\nscreenshot " << dir
                        << "/s2.png\nmode lines\ncamera glue\nselect LeftKnee\npanel browser on\nwait 2\nscreenshot " << dir
                        << "/s3.png\npanel browser off\nopen " << dir << "/bad.bvh\nwait 1\nscreenshot " << dir
                        << "/s4.png\nbuild-option threshold 0.35\nbuild-option LeftHand 0\nbuild-option nu 0.004\nbuild " << dir
                        << "/built.db\npanel graphs on\nsynth base walk\npause\nseek 1.0\nhighlight 0\nwait 2\nscreenshot " << dir
                        << "/s5.png\nchoose 0\nplay\nwait 10\npath 0 0 0 3 2 5 4 5\nwait 20\nscreenshot " << dir
                        << "/s6.png\nsteer 90 1.3\nwait 60\nscreenshot " << dir << "/s7.png\npanel convert on\nconvert\nwait 2\nscreenshot " << dir
                        << "/s8.png\nquit\n";
  const std::string view_rc = run_viewer_script(cli, script, dir);
  std::ostringstream log;
  {
    std::ifstream in(dir + "/view.log");
    if (in) log << in.rdbuf();
  }
  // The bad file is an error of the script (exit 2), shown in the app, and the session went on.
  EXPECT_EQ(view_rc, "2") << "the session printed:\n" << log.str();
  const std::uint8_t sky[3] = {204, 214, 224};
  std::vector<Image> shots;
  for (int k = 1; k <= 8; ++k) {
    const std::string png = dir + "/s" + std::to_string(k) + ".png";
    auto im = read_png(png);
    ASSERT_TRUE(im.ok()) << png << ": " << im.error().to_string();
    EXPECT_EQ(im->width, 1280);
    std::ifstream js(png + ".json");
    const auto j = nlohmann::json::parse(js);
    // Joints on screen (outside the panels) show the skeleton's pixels.
    int tested = 0, hits = 0;
    for (const auto& c : j["characters"])
      for (const auto& p : c["joints_px"]) {
        const double x = p[0], y = p[1];
        if (x < 3 || y < 3 || x > im->width - 4 || y > im->height - 4) continue;
        bool under_panel = false;
        for (const auto& [name, r] : j["panels"].items())
          under_panel = under_panel ||
              (x >= r[0].get<double>() - 3 && x <= r[0].get<double>() + r[2].get<double>() + 3 && y >= r[1].get<double>() - 3 &&
               y <= r[1].get<double>() + r[3].get<double>() + 3);
        if (under_panel) continue;
        ++tested;
        hits += character_pixel_near(*im, x, y, sky);
      }
    std::printf("%s: %d joints on screen outside panels, %d show the skeleton\n", png.c_str(), tested, hits);
    EXPECT_GE(tested, k <= 2 ? 20 : k == 8 ? 0 : 3) << png;  // later shots have panels over much of the scene
    EXPECT_GE(hits, tested * 8 / 10) << png << ": " << hits << " of " << tested << " joints show the skeleton";
    // Panels are drawn where ImGui put them: dark pixels inside.
    EXPECT_TRUE(j["panels"].contains("main")) << png;
    for (const auto& [name, r] : j["panels"].items()) {
      const int cx = static_cast<int>(r[0].get<double>() + r[2].get<double>() / 2), cy = static_cast<int>(r[1].get<double>() + 12);
      const std::uint8_t* c = px(*im, std::clamp(cx, 0, im->width - 1), std::clamp(cy, 0, im->height - 1));
      EXPECT_LT(c[0] + c[1] + c[2], 3 * 110) << png << ": panel " << name;
    }
    if (k == 3) {
      EXPECT_TRUE(j["panels"].contains("skeleton") && j["panels"].contains("browser")) << png;
    }
    if (k == 4) {
      EXPECT_NE(j["error"].get<std::string>().find("bad.bvh"), std::string::npos) << j["error"];
    }
    if (k == 5) {
      EXPECT_TRUE(j["panels"].contains("database") && j["panels"].contains("graphs")) << png;
    }
    if (k == 8) {
      EXPECT_TRUE(j["panels"].contains("convert")) << png;
      EXPECT_NE(j["characters"].back()["name"].get<std::string>().find("(humanoid)"), std::string::npos);  // the retargeted overlay
    }
    shots.push_back(std::move(im).value());
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/built.db"));  // built in the app from the open files
  {
    // ... with the build options the script set (threshold, nu, a joint's weight).
    auto info = read_database_info(dir + "/built.db");
    ASSERT_TRUE(info.ok()) << info.error().to_string();
    EXPECT_NEAR(info->min_probability, 0.35, 1e-6);
    const auto params = nlohmann::json::parse(info->parameters);
    EXPECT_NEAR(params.at("nu").get<double>(), 0.004, 1e-6);
    auto def = find_definition("humanoid");
    ASSERT_TRUE(def.ok());
    const auto& w = params.at("joint_weights");
    for (std::size_t k = 0; k < def->joints.size(); ++k)
      EXPECT_NEAR(w.at(k).get<double>(), def->joints[k].name == "LeftHand" ? 0.0 : def->joints[k].weight, 1e-6) << def->joints[k].name;
  }
  // Playback moves the picture.
  EXPECT_GT(compare_images(shots[0], shots[1], 16).mismatched, 500);
  EXPECT_GT(compare_images(shots[5], shots[6], 16).mismatched, 500);
}

// Choices as actions, and a spline path edited by script: the path is drawn (its blue curve on
// screen) and the motion re-planned when a control point moves.
TEST(Viewer, ActionsAndSplinePathUnderXvfb) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run absent";
  const std::string cli = SEGUE_CLI;
  if (std::system((cli + " view --help >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "segue built without the viewer";
  const std::string dir = test::write_sample_clips("viewer_spline");
  ASSERT_EQ(std::system((cli + " build " + dir + "/db.sqlite " + dir + " >/dev/null 2>&1").c_str()), 0);
  const std::string script = dir + "/script.txt";
  std::ofstream(script) << "db " << dir << "/db.sqlite\nsynth base walk\npause\nseek 2.0\nactions on\nwait 2\nscreenshot " << dir
                        << "/a.png\nspline catmull-rom 0 0 1 3 -1 6 0 9\ncamera frame\nwait 2\nscreenshot " << dir
                        << "/b.png\nspline-move 2 -2 6\nwait 2\nscreenshot " << dir << "/c.png\nquit\n";
  EXPECT_EQ(run_viewer_script(cli, script, dir), "0");
  const auto json = [&](const char* name) {
    std::ifstream js(dir + "/" + name + ".json");
    return nlohmann::json::parse(js);
  };
  const auto a = json("a.png"), b = json("b.png"), c = json("c.png");
  EXPECT_GT(a["choices"]["options"].get<int>(), 0);
  EXPECT_LE(a["choices"]["actions"].get<int>(), a["choices"]["options"].get<int>() + 1);
  EXPECT_EQ(b["spline"]["points"].get<int>(), 4);
  EXPECT_GT(b["spline"]["curve_points"].get<int>(), 80);
  EXPECT_NE(b["status"].get<std::string>().find("Catmull-Rom path of 4 control points"), std::string::npos) << b["status"];
  EXPECT_GT(c["spline"]["replan_ms"].get<double>(), 0);
  // The drawn curve: blue pixels (0.1, 0.3, 0.95) in the picture, and they move with the point.
  auto ib = read_png(dir + "/b.png"), ic = read_png(dir + "/c.png");
  ASSERT_TRUE(ib.ok() && ic.ok());
  int blue = 0;
  for (int y = 0; y < ib->height; ++y)
    for (int x = 0; x < ib->width; ++x) {
      const std::uint8_t* p = px(*ib, x, y);
      blue += p[2] > 180 && p[0] < 80 && p[1] < 120;
    }
  EXPECT_GT(blue, 100);
  EXPECT_GT(compare_images(*ib, *ic, 16).mismatched, 200);
}

// Steering switched live between the graph and motion matching, matching's debugger (wanted and
// predicted trajectories drawn, the best candidates with a cost per channel) and a matched crowd.
TEST(Viewer, MatchingSteeringAndCrowdUnderXvfb) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run absent";
  const std::string cli = SEGUE_CLI;
  if (std::system((cli + " view --help >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "segue built without the viewer";
  const std::string dir = test::write_sample_clips("viewer_match");
  ASSERT_EQ(std::system((cli + " build " + dir + "/db.sqlite " + dir + " >/dev/null 2>&1").c_str()), 0);
  const std::string script = dir + "/script.txt";
  std::ofstream(script) << "db " << dir << "/db.sqlite\npanel steer on\nsteer 0 1.3\nwait 20\nscreenshot " << dir
                        << "/graph.png\nsteer-mode match\nsteer 90 1.3\nwait 40\nscreenshot " << dir << "/match.png\ncrowd 100\nwait 10\nscreenshot " << dir
                        << "/crowd.png\ncrowd off\nsteer-mode graph\nwait 5\nscreenshot " << dir << "/back.png\nquit\n";
  EXPECT_EQ(run_viewer_script(cli, script, dir), "0");
  const auto json = [&](const char* name) {
    std::ifstream js(dir + "/" + name + ".json");
    return nlohmann::json::parse(js);
  };
  const auto g = json("graph.png"), m = json("match.png"), c = json("crowd.png"), b = json("back.png");
  EXPECT_EQ(g["steering"]["mode"], "graph");
  EXPECT_EQ(m["steering"]["mode"], "match");
  EXPECT_GT(m["steering"]["searches"].get<int>(), 3);
  EXPECT_EQ(m["steering"]["desired_points"].get<int>(), 3);
  EXPECT_EQ(m["steering"]["predicted_points"].get<int>(), 3);
  ASSERT_EQ(m["steering"]["candidates"].size(), 5u);
  for (const auto& cand : m["steering"]["candidates"]) {
    ASSERT_EQ(cand["channels"].size(), 7u);  // the default schema's channels
    double sum = 0;
    for (const auto& x : cand["channels"]) sum += x.get<double>();
    EXPECT_NEAR(sum, cand["cost"].get<double>(), 1e-3 * (1 + sum));
  }
  EXPECT_EQ(c["steering"]["crowd"].get<int>(), 100);
  // The database opened alone plays a walk at once (the first screen shows a character): 1 + 1 + 100.
  EXPECT_EQ(c["characters"].size(), 102u);
  EXPECT_EQ(b["steering"]["mode"], "graph");
  EXPECT_EQ(b["characters"].size(), 2u);
  // The trajectories are drawn: cyan (0.1, 0.85, 0.9) and magenta (0.9, 0.2, 0.8) pixels.
  auto im = read_png(dir + "/match.png");
  ASSERT_TRUE(im.ok());
  int cyan = 0, magenta = 0;
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x) {
      const std::uint8_t* p = px(*im, x, y);
      cyan += p[0] < 80 && p[1] > 170 && p[2] > 170;
      magenta += p[0] > 170 && p[1] < 90 && p[2] > 150;
    }
  EXPECT_GT(cyan, 20);
  EXPECT_GT(magenta, 20);
}

// The viewer's first minute: the hint until the first interaction, and the empty start's
// "open the sample motions", whose five characters are all on screen side by side.
TEST(Viewer, FirstMinuteHintAndSampleMotions) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run absent";
  const std::string cli = SEGUE_CLI;
  if (std::system((cli + " view --help >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "segue built without the viewer";
  const std::string dir = test::temp_path("viewer_first");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/script.txt") << "screenshot " << dir << "/none.png\nhint on\nwait 2\nscreenshot " << dir << "/empty.png\nsamples\nwait 2\nscreenshot "
                                     << dir << "/samples.png\nquit\n";
  ASSERT_EQ(run_viewer_script(cli, dir + "/script.txt", dir), "0");
  const auto json_of = [&](const char* name) { return nlohmann::json::parse(std::ifstream(dir + "/" + name + ".png.json")); };
  EXPECT_FALSE(json_of("none")["panels"].contains("hint"));  // a script starts without it
  EXPECT_TRUE(json_of("empty")["panels"].contains("hint"));
  const auto j = json_of("samples");
  ASSERT_EQ(j["characters"].size(), 5u);
  for (const auto& c : j["characters"]) {
    int inside = 0, total = 0;
    for (const auto& p : c["joints_px"]) {
      ++total;
      inside += p[0].get<double>() > 0 && p[0].get<double>() < 1280 && p[1].get<double>() > 0 && p[1].get<double>() < 720;
    }
    EXPECT_EQ(inside, total) << c["name"] << ": " << inside << " of " << total << " joints on screen";
  }
}

// With a character chosen, synthesized motion is drawn on it (its skeleton and meshes), not on
// the database's skeleton.
TEST(Viewer, SynthesizedMotionWearsTheChosenCharacter) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run absent";
  const std::string cli = SEGUE_CLI;
  if (std::system((cli + " view --help >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "segue built without the viewer";
  const std::string geno = std::string(SEGUE_SHARED_DATA) + "/../characters/geno/Geno.fbx";
  if (!std::filesystem::exists(geno)) GTEST_SKIP() << "shared data absent";
  const std::string dir = test::write_sample_clips("viewer_character_synth");
  ASSERT_EQ(std::system((cli + " build " + dir + "/db.sqlite " + dir + " >/dev/null 2>&1").c_str()), 0);
  const std::string script = dir + "/script.txt";
  // Synthesized, then steered, then a crowd of two: every one of them on Geno's skeleton.
  std::ofstream(script) << "db " << dir << "/db.sqlite\ncharacter " << geno << "\nsynth random 4\nwait 3\nscreenshot " << dir
                        << "/a.png\nsteer 90 1.3\nwait 20\ncrowd 2\nwait 20\nscreenshot " << dir << "/b.png\nquit\n";
  EXPECT_EQ(run_viewer_script(cli, script, dir), "0");
  const auto g = load_motion(geno);
  ASSERT_TRUE(g.ok());
  const std::size_t joints = static_cast<std::size_t>(g->motion.skeleton.num_joints());
  std::ifstream js(dir + "/a.png.json");
  const auto j = nlohmann::json::parse(js);
  ASSERT_EQ(j["characters"].size(), 1u);
  EXPECT_EQ(j["characters"][0]["joints_px"].size(), joints);
  std::ifstream js2(dir + "/b.png.json");
  const auto k = nlohmann::json::parse(js2);
  ASSERT_EQ(k["characters"].size(), 4u) << "synthesized, steered, two of the crowd";
  for (const auto& c : k["characters"]) EXPECT_EQ(c["joints_px"].size(), joints) << c.dump().substr(0, 200);
}

// What a newcomer sees first (issue 30): a database opened alone showed sky and two panels. Now a
// character walks on the ground with its options at the playhead and the hint says what is next;
// the panels fit 1280x720 without covering each other; the time line runs while steering; a
// crowd is framed, not a speck on the horizon.
TEST(Viewer, TheFirstScreenShowsTheGroundACharacterAndTheNextStep) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run absent";
  const std::string cli = SEGUE_CLI;
  if (std::system((cli + " view --help >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "segue built without the viewer";
  const std::string dir = test::write_sample_clips("viewer_first");
  ASSERT_EQ(std::system((cli + " build " + dir + "/db.sqlite " + dir + " >/dev/null 2>&1").c_str()), 0);
  const std::string script = dir + "/script.txt";
  std::ofstream(script) << "db " << dir << "/db.sqlite\nhint on\nwait 10\nscreenshot " << dir
                        << "/first.png\npanel steer on\nsteer 90 1.3\nwait 30\nscreenshot " << dir << "/steer.png\nsteer off\ncrowd 9\nwait 5\nscreenshot "
                        << dir << "/crowd.png\nquit\n";
  ASSERT_EQ(run_viewer_script(cli, script, dir), "0");
  const auto json = [&](const char* name) {
    std::ifstream js(dir + "/" + name + ".json");
    return nlohmann::json::parse(js);
  };
  const auto f = json("first.png"), s = json("steer.png"), c = json("crowd.png");
  ASSERT_EQ(f["characters"].size(), 1u);
  EXPECT_GT(f["choices"]["options"].get<int>(), 0);
  EXPECT_NE(f["status"].get<std::string>().find("Next:"), std::string::npos) << f["status"];
  // The ground: its light grey fills much of the lower half (sky above is blue-grey).
  auto im = read_png(dir + "/first.png");
  ASSERT_TRUE(im.ok());
  int ground = 0;
  for (int y = im->height / 2; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x) {
      const std::uint8_t* p = px(*im, x, y);
      ground += p[0] > 215 && p[1] > 215 && p[2] > 205 && std::abs(p[0] - p[2]) < 20;
    }
  EXPECT_GT(ground, im->width * im->height / 10);
  // Every panel inside the window; the steer panel clear of the database panel.
  for (const auto& [name, r] : s["panels"].items()) {
    EXPECT_GE(r[0].get<double>(), 0) << name;
    EXPECT_LE(r[0].get<double>() + r[2].get<double>(), 1280.5) << name;
    EXPECT_LE(r[1].get<double>() + r[3].get<double>(), 720.5) << name;
  }
  ASSERT_TRUE(s["panels"].contains("steer") && s["panels"].contains("database"));
  const auto& st = s["panels"]["steer"];
  const auto& db = s["panels"]["database"];
  const bool apart = st[0].get<double>() + st[2].get<double>() <= db[0].get<double>() || st[1].get<double>() >= db[1].get<double>() + db[3].get<double>();
  EXPECT_TRUE(apart) << st << " " << db;
  EXPECT_GT(s["live_seconds"].get<double>(), 0.3);  // the time line shows the steered character playing
  // The crowd on screen, spread over more than a speck.
  double lo = 1e9, hi = -1e9;
  int crowd = 0;
  for (const auto& ch : c["characters"]) {
    if (ch["name"].get<std::string>().rfind("crowd", 0) != 0) continue;
    ++crowd;
    for (const auto& p : ch["joints_px"]) lo = std::min(lo, p[0].get<double>()), hi = std::max(hi, p[0].get<double>());
  }
  EXPECT_EQ(crowd, 9);
  EXPECT_GT(hi - lo, 300) << "the crowd spans " << hi - lo << " px";
  EXPECT_GE(lo, 0);
  EXPECT_LE(hi, 1280);
}
