// segue plot: charts of a motion database or a motion (the graphs of the 2003 thesis, docs/references.md) as SVG files.
#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.h"
#include "options.h"
#include "segue/database/plots.h"
#include "segue/base/file.h"
#include "segue/base/suggest.h"
#include "segue/io/load.h"
#include "segue/plot/svg_chart.h"

namespace segue::cli {
namespace {

struct PlotFlags {
  OutputArg out;
  std::string in, kind = "frames", title, style, colors, order = "ZXY";
  std::vector<std::string> clips, joints;
  double threshold = 0;
  bool others = false;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');)
    if (!x.empty()) out.push_back(x);
  return out;
}

// --kind joints: a joint's rotation curves, from a motion file or a database clip.
Result<std::string> joints_chart(const PlotFlags& p, ChartOptions o) {
  // A motion file or a database clip.
  Clip clip;
  Skeleton skel;
  std::string what;
  const bool is_db = p.in.size() > 3 && (p.in.ends_with(".db") || p.in.ends_with(".sqlite"));
  if (is_db) {
    auto db = load_database(p.in);
    if (!db) return Error(db.error().to_string());
    if (p.clips.size() != 1) return Error("--kind joints on a database needs one --clip");
    const int id = find_clip(db->info.clips, p.clips[0]);
    if (id < 0) return unknown_clip(db->info.clips, p.clips[0], p.in);
    clip = db->clips[id];
    skel = db->skeleton;
    what = p.clips[0];
  } else {
    auto m = load_motion(p.in);
    if (!m) return Error(m.error().to_string());
    clip = std::move(m->motion.clip);
    skel = std::move(m->motion.skeleton);
    what = p.in;
  }
  if (p.joints.empty()) return Error("--kind joints needs --joint NAME (repeatable)");
  EulerOrder order;
  const std::string orders[6] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  const auto oi = std::find(std::begin(orders), std::end(orders), p.order);
  if (oi == std::end(orders)) return Error("--order: one of XYZ XZY YXZ YZX ZXY ZYX");
  order = kAllEulerOrders[oi - std::begin(orders)];
  std::vector<Series> series;
  for (const auto& jn : p.joints) {
    const int j = skel.find(jn);
    if (j < 0) {
      std::vector<std::string> names;
      for (int k = 0; k < skel.num_joints(); ++k) names.push_back(skel.name(k));
      const std::string hint = did_you_mean(jn, names);
      return Error("no joint '" + jn + "' in " + what + (hint.empty() ? " (its joints: " + name_list(names, 40) + ")" : hint));
    }
    const auto c = joint_curves(clip, j, order);
    for (int k = 0; k < 3; ++k) {
      Series s;
      s.label = jn + " " + p.order[k];
      for (int f = 0; f < clip.num_frames(); ++f) s.x.push_back(f), s.y.push_back(c[k][f]);
      series.push_back(std::move(s));
    }
  }
  if (o.title.empty()) o.title = "Joint rotations: " + what;
  o.x_label = "frame";
  o.y_label = "degrees (" + p.order + " Euler angles)";
  return line_chart_svg(series, o);
}

// --kind frames | jumps | matrix: a database's transitions.
Result<std::string> database_chart(const PlotFlags& p, ChartOptions o) {
  auto db = load_database(p.in);
  if (!db) return Error(db.error().to_string());
  std::vector<int> ids;
  for (const auto& c : p.clips) {
    const int id = find_clip(db->info.clips, c);
    if (id < 0) return unknown_clip(db->info.clips, c, p.in);
    ids.push_back(id);
  }
  const double thr = p.threshold;
  if (p.kind == "frames") {
    if (ids.empty() || ids.size() > 2) return Error("--kind frames needs one --clip, or two to compare");
    std::vector<Series> series;
    for (int id : ids) {
      const auto k = transitions_per_frame(*db, id, thr, p.others);
      Series s;
      s.label = db->info.clips[id];
      for (std::size_t f = 0; f < k.size(); ++f) s.x.push_back(static_cast<double>(f)), s.y.push_back(k[f]);
      series.push_back(std::move(s));
    }
    if (o.title.empty())
      o.title =
          std::string("Transitions per frame") + (p.others ? " into other clips" : "") + (thr > 0 ? " (p >= " + std::to_string(thr).substr(0, 4) + ")" : "");
    o.x_label = "frame";
    o.y_label = "transitions";
    if (p.style.empty()) o.style = CurveStyle::Steps;
    return line_chart_svg(series, o);
  } else if (p.kind == "jumps") {
    if (ids.size() != 2) return Error("--kind jumps needs two --clip");
    std::vector<Series> series;
    for (int dir = 0; dir < 2; ++dir) {
      const int a = ids[dir], b = ids[1 - dir];
      Series s;
      s.label = db->info.clips[a] + " -> " + db->info.clips[b];
      for (const Jump& j : jumps_between(*db, a, b, thr)) {
        // Both directions in one frame: x in the first clip, y in the second.
        s.x.push_back(dir == 0 ? j.from_frame : j.to_frame);
        s.y.push_back(dir == 0 ? j.to_frame : j.from_frame);
      }
      series.push_back(std::move(s));
    }
    if (o.title.empty()) o.title = "Transitions between " + p.clips[0] + " and " + p.clips[1];
    o.x_label = "frame of " + p.clips[0];
    o.y_label = "frame of " + p.clips[1];
    if (p.style.empty()) o.style = CurveStyle::Points;
    return line_chart_svg(series, o);
  } else if (p.kind == "matrix") {
    auto m = transition_matrix(p.in);
    if (!m) return Error(m.error().to_string());
    HeatMap h;
    h.rows = h.cols = db->info.clips;
    h.values.assign(m->begin(), m->end());
    if (o.title.empty()) o.title = "Transitions from clip (row) to clip (column)";
    return heat_map_svg(h, o);
  }
  return Error("--kind: frames, jumps, joints or matrix");  // (run_plot checks first)
}

int run_plot(const PlotFlags& p) {
  ChartOptions o;
  o.title = p.title;
  o.colors = split(p.colors);
  if (!p.style.empty() && !curve_style_from_name(p.style, o.style)) {
    std::fprintf(stderr, "segue: --style: '%s' is not lines, steps, smooth or points\n", p.style.c_str());
    return kUsage;
  }
  if (p.kind != "joints" && p.kind != "frames" && p.kind != "jumps" && p.kind != "matrix") {
    std::fprintf(stderr, "segue: --kind: frames, jumps, joints or matrix\n");
    return kUsage;
  }
  if (auto e = output_extension(p.out.path(), {".svg"}, "plot writes SVG"); !e.empty()) {
    std::fprintf(stderr, "segue: %s\n", e.c_str());
    return kUsage;
  }
  auto svg = p.kind == "joints" ? joints_chart(p, o) : database_chart(p, o);
  if (!svg) return fail(svg.error().to_string());
  if (auto s = write_file_atomic(p.out.path(), *svg); !s) return fail(s.error().to_string());
  std::printf("wrote %s\n", p.out.path().c_str());
  return kOk;
}
}  // namespace

void add_plot_command(CLI::App& app, int& rc) {
  auto p = std::make_shared<PlotFlags>();
  auto* c = app.add_subcommand("plot", "Plot a motion database or motion as SVG: transitions per frame, jumps between clips, joint curves, the clip matrix");
  c->add_option("in", p->in, "Motion database (.db, .sqlite), or a motion file for --kind joints")->required()->check(CLI::ExistingFile);
  p->out.add(*c, "SVG file to write", false);
  c->add_option("--kind", p->kind, "frames (transitions per frame of one or two clips), jumps (between two clips), joints (rotation curves), matrix")
      ->capture_default_str();
  c->add_option("--clip", p->clips,
                "Clip name (repeat for two; --kind frames and jumps need them, joints on a database one; matrix: not used, default: all clips)");
  c->add_option("--joint", p->joints, "Joint name for --kind joints (repeatable; required there)");
  c->add_option("--order", p->order, "Euler order of the joint curves")->capture_default_str();
  c->add_option("--threshold", p->threshold, "Only transitions with probability at least this");
  c->add_flag("--other-clips", p->others, "--kind frames: count only transitions into other clips");
  c->add_option("--title", p->title, "Chart title (default: what is plotted, of what)");
  c->add_option("--style", p->style, "lines, steps, smooth or points (default: each kind's own)");
  c->add_option("--colors", p->colors, "Comma-separated CSS colours for the series (default: the palette)");
  c->callback([p, &rc] { rc = run_plot(*p); });
}

}  // namespace segue::cli
