// segue build | add | prune | graph | transitions: the motion database from the command line.
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <fnmatch.h>
#include <regex.h>

#include <cctype>

#include "commands.h"
#include "mpi_scan.h"
#include "progress.h"
#include "segue/database/database.h"
#include "segue/database/tags.h"
#include "segue/database/actions.h"
#include "segue/graph/clusters.h"
#include "segue/match/features.h"
#include "segue/retarget/definition.h"
#include "segue/base/suggest.h"
#include "options.h"

namespace segue::cli {
namespace {

// A number with thousands separators: 29,808.
std::string grouped(long long n) {
  std::string d = std::to_string(n < 0 ? -n : n), out;
  for (std::size_t k = 0; k < d.size(); ++k) {
    if (k && (d.size() - k) % 3 == 0) out += ',';
    out += d[k];
  }
  return (n < 0 ? "-" : "") + out;
}

// What a build, add, prune or tag made, for a newcomer: clips, frames, the transitions synthesis
// uses, how much of the motion a walk can reach, and the time. `verbose`: also every pruning
// rule's count, the scan's work and the stage times (verbose_counts).
void print_db(const DatabaseInfo& i, bool verbose = false);

void verbose_counts(const DatabaseInfo& i) {
  // A prune starts from the stored candidates: it scans no pairs, so it shows no pair count or rate.
  const bool sparse = i.transition_frames == TransitionFrames::ContactChanges;
  const std::string pairs =
      i.counts.pairs > 0 ? (sparse ? "pairs of contact-change frames " : "pairs ") + std::to_string(i.counts.pairs) + " -> " : "from the stored candidates: ";
  const char* minima = sparse ? "pairs" : "local minima";
  if (i.counts.local_minima == i.counts.after_contacts && i.counts.after_contacts == i.candidates)
    // The cuts were known before the scan (sigma per pair of clips, or given): only what can be kept is counted.
    std::printf(
        "  %skept candidates %lld (%s, feet agreeing, each frame's best under its pair's cap) -> after the threshold %lld -> after trivial ones %lld -> each "
        "frame's best "
        "%lld, + the best between clips %lld -> after removing dead ends %lld\n",
        pairs.c_str(), i.counts.after_contacts, minima, i.counts.after_threshold, i.counts.after_trivial, i.counts.after_frame_limit, i.counts.connected,
        i.counts.after_dead_ends);
  else
    std::printf(
        "  %s%s %lld -> after contacts %lld -> after the threshold %lld -> after trivial ones %lld -> each frame's best %lld, + the best between clips "
        "%lld -> after removing dead ends %lld\n",
        pairs.c_str(), minima, i.counts.local_minima, i.counts.after_contacts, i.counts.after_threshold, i.counts.after_trivial, i.counts.after_frame_limit,
        i.counts.connected, i.counts.after_dead_ends);
  if (const ScanWork& w = i.work; w.pairs > 0) {
    // What this scan computed: pairs in the kernel's tiles (halos and padding included).
    const double all = static_cast<double>(w.pairs);
    long long stopped = 0;
    for (int s = 0; s < DistanceKernel::kStages; ++s) stopped += w.stopped[s];
    std::printf("  scan: %lld pairs in tiles; %.1f%% skipped by the partial-distance bound (", w.pairs, 100.0 * static_cast<double>(stopped) / all);
    for (int s = 0; s < DistanceKernel::kStages; ++s) std::printf("%s%.1f%%", s ? " / " : "", 100.0 * static_cast<double>(w.stopped[s]) / all);
    std::printf(" at its %d checkpoints), %.1f%% evaluated in full; work %.1f%% of a full scan; %lld %s seen, %lld with feet agreeing", DistanceKernel::kStages,
                100.0 * static_cast<double>(w.stopped[DistanceKernel::kStages]) / all, 100.0 * w.work / all, w.local_minima, minima, w.after_contacts);
    if (w.old_pairs > 0) std::printf("; %lld stored pairs not rescanned", w.old_pairs);
    if (w.seed_seconds > 0) std::printf("; first candidates of clip pairs found in %.2f s", w.seed_seconds);
    std::printf("\n");
  }
  if (i.times.total > 0) {
    char scan[96] = "";
    if (i.times.pairs > 0 && i.counts.pairs > 0)
      std::snprintf(scan, sizeof scan, ", pairs %.2f (%.0f million/s)", i.times.pairs, static_cast<double>(i.counts.pairs) / i.times.pairs / 1e6);
    std::printf("  %.2f s: load %.2f, features %.2f%s, prune %.2f, write %.2f; %lld candidates kept for re-thresholding\n", i.times.total, i.times.load,
                i.times.features, scan, i.times.prune, i.times.write, i.candidates);
  }
}

void print_db(const DatabaseInfo& i, bool verbose) {
  std::printf(
      "%zu clips, %s frames; %s transitions between them; %.1f%% of the frames can be reached and left again (the largest strongly connected "
      "component)\n",
      i.clips.size(), grouped(i.frames).c_str(), grouped(i.transitions).c_str(), i.frames ? 100.0 * i.frames_in_largest / i.frames : 0.0);
  std::printf("  kept: transitions of probability %.3g or more (the threshold; sigma %s%.4g)%s%s\n", i.min_probability,
              i.sigma_per_pair ? "per pair of clips, median " : "", i.sigma, i.definition.empty() ? "" : (", on the '" + i.definition + "' skeleton").c_str(),
              i.rig.empty() ? "" : ("; synthesis writes onto the clips' own rig (as in " + i.rig_clip + ")").c_str());
  if (i.times.total > 0) std::printf("  took %.2f s; %s candidates stored for segue prune\n", i.times.total, grouped(i.candidates).c_str());
  if (verbose) {
    verbose_counts(i);
  } else if (i.times.total > 0) {
    std::printf("  (--verbose: the count after each pruning rule and the scan's work)\n");
  }
}

// Warnings of a build, add or prune: the library's, then clips no transition joins to the rest
// (a random walk never reaches them), with what changes that.
void print_warnings(const std::string& db, const DatabaseInfo& i) {
  for (const auto& w : i.warnings) std::fprintf(stderr, "segue: warning: %s\n", w.c_str());
  auto m = transition_matrix(db);
  if (!m) return;
  const std::size_t C = i.clips.size();
  std::vector<std::string> alone;
  for (std::size_t a = 0; a < C; ++a) {
    long long other = 0;
    for (std::size_t b = 0; b < C; ++b)
      if (b != a) other += (*m)[a * C + b] + (*m)[b * C + a];
    if (other == 0 && C > 1) alone.push_back(i.clips[a]);
  }
  if (alone.empty()) return;
  std::fprintf(
      stderr,
      "segue: warning: %zu of %zu clips have no transitions to or from the other clips: %s. Synthesis never reaches them. A lower threshold keeps more "
      "(segue prune %s --threshold %.2g re-thresholds without a rebuild, down to the --keep the database was built with), and clips like them give them "
      "partners.\n",
      alone.size(), C, name_list(alone).c_str(), db.c_str(), i.min_probability / 2);
}

struct BuildFlags {
  std::string config, to = DatabaseOptions{}.definition, match_schema;
  std::optional<double> threshold, sigma, quantile, keep, nu, variation_factor;
  std::optional<std::string> sigma_rule, transitions_at;
  std::optional<int> window;
  int jobs = 0;
  bool no_retarget = false, mpi = false, mirror = false, full_scan = false, bounded_scan = false, skip_bad = false, verbose = false;
  std::optional<int> clusters;
  std::vector<std::string> no_rules;
};

// Options from --config (JSON, database/options.h's keys) and then the flags given, checked once.
Result<DatabaseOptions> options_of(const BuildFlags& b) {
  DatabaseOptions o;
  o.retarget = !b.no_retarget;
  o.definition = b.to;
  TransitionOptions& t = o.transitions;
  if (!b.config.empty()) {
    auto text = read_text_file(b.config);
    if (!text) return text.error();
    if (auto s = options_from_text(*text, o, b.config); !s) return s.error();
  }
  if (b.mirror) o.mirror = true;
  if (b.clusters) o.clusters = *b.clusters;
  if (!b.match_schema.empty()) {
    auto text = read_text_file(b.match_schema);
    if (!text) return text.error();
    auto schema = schema_from_text(*text, b.match_schema);
    if (!schema) return schema.error();
    o.match = std::move(schema).value();
  }
  if (b.threshold) t.min_probability = *b.threshold;
  if (b.sigma) t.sigma = *b.sigma;
  if (b.quantile) {
    t.sigma_quantile = *b.quantile;
    t.sigma_rule = SigmaRule::Quantile;
  }
  if (b.sigma_rule)
    t.sigma_rule = *b.sigma_rule == "clip_pairs" ? SigmaRule::ClipPairs : *b.sigma_rule == "quantile" ? SigmaRule::Quantile : SigmaRule::Variation;
  if (b.variation_factor) t.variation_factor = *b.variation_factor;
  if (b.keep) t.keep_probability = *b.keep;
  if (b.window) t.window = *b.window;
  if (b.transitions_at) {
    auto m = transition_frames_from_name(*b.transitions_at);
    if (!m) return Error("--transitions-at: " + m.error().message);
    t.frames = *m;
  }
  if (b.nu) o.weights.nu = *b.nu;
  t.threads = b.jobs;
  o.full_scan = b.full_scan;
  o.bounded_scan = b.bounded_scan;
  o.skip_bad = b.skip_bad;
  if (b.full_scan && b.bounded_scan) return Error("--full-scan and --bounded-scan: one or the other");
  for (const auto& r : b.no_rules) {
    bool* flag = r == "contacts" ? &t.prune_contacts
        : r == "local-maxima"    ? &t.prune_local_maxima
        : r == "threshold"       ? &t.prune_threshold
        : r == "trivial"         ? &t.prune_trivial
        : r == "dead-ends"       ? &t.prune_dead_ends
        : r == "connect"         ? &t.connect_clips
                                 : nullptr;
    if (!flag) return Error("--no-prune: unknown rule '" + r + "' (contacts, local-maxima, threshold, connect, trivial, dead-ends)");
    *flag = false;
  }
  if (auto s = o.validate(); !s) return s.error();
  return o;
}

// A progress bar per stage on a terminal.
struct StageBars {
  std::unique_ptr<Progress> bar;
  std::string stage;
  void operator()(const char* s, long long done, long long total) {
    if (stage != s) {
      bar.reset();
      stage = s;
      const bool files = stage == "load" || stage == "read";  // read: FBX/glTF files, before the load
      bar = std::make_unique<Progress>(files ? stage + " " : "pairs", static_cast<std::size_t>(total), files ? "clips" : "blocks");
    }
    bar->set(static_cast<std::size_t>(done), static_cast<std::size_t>(total));
  }
};

int run_build(const std::string& db, const std::vector<std::string>& inputs, const BuildFlags& b, bool add) {
  auto o = options_of(b);
  if (!o) return std::fprintf(stderr, "segue: %s\n", o.error().to_string().c_str()), kBadInput;
  if (!add)
    if (auto w = check_output_path(db); !w) return std::fprintf(stderr, "segue: %s\n", w.error().to_string().c_str()), kBadInput;
  std::unique_ptr<DistributedScan> mpi;
  if (b.mpi) {
    mpi = make_mpi_scan();
    if (!mpi) return kUsage;
    o->distributed = mpi.get();
  }
  o->notice = [](const std::string& m) { std::fprintf(stderr, "segue: %s\n", m.c_str()); };
  auto bars = std::make_shared<StageBars>();
  if (!mpi || mpi->is_root()) o->progress = [bars](const char* s, long long d, long long t) { (*bars)(s, d, t); };
  auto r = add ? add_to_database(db, inputs, *o) : build_database(db, inputs, *o);
  bars->bar.reset();
  if (mpi && !mpi->is_root()) return r ? kOk : kBadInput;
  if (!r) return std::fprintf(stderr, "segue: %s\n", with_mapping_hint(r.error().to_string(), false).c_str()), kBadInput;
  std::printf("%s: ", db.c_str());
  print_db(*r, b.verbose);
  print_warnings(db, *r);
  return kOk;
}

// Clip groups for the clip-type matrix: the first capture of `pattern` (POSIX extended regular
// expression) in each clip's name; with no pattern, the name without a trailing number.
// (POSIX regex.h rather than std::regex, whose GCC 12 headers trip -Werror=maybe-uninitialized.)
Result<std::vector<std::string>> group_names(const std::vector<std::string>& clips, const std::string& pattern) {
  std::vector<std::string> out;
  if (pattern.empty()) {
    for (const auto& c : clips) {
      std::size_t e = c.size();
      while (e > 0 && std::isdigit(static_cast<unsigned char>(c[e - 1]))) --e;
      if (e < c.size() && e > 0 && (c[e - 1] == '_' || c[e - 1] == '-')) --e;
      out.push_back(e > 0 ? c.substr(0, e) : c);
    }
    return out;
  }
  regex_t re;
  if (const int rc = regcomp(&re, pattern.c_str(), REG_EXTENDED); rc != 0) {
    char msg[256];
    regerror(rc, &re, msg, sizeof msg);
    return Error("--group: bad regular expression '" + pattern + "': " + msg);
  }
  for (const auto& c : clips) {
    regmatch_t m[2];
    const bool hit = regexec(&re, c.c_str(), 2, m, 0) == 0 && m[1].rm_so >= 0;
    out.push_back(hit ? c.substr(static_cast<std::size_t>(m[1].rm_so), static_cast<std::size_t>(m[1].rm_eo - m[1].rm_so)) : c);
  }
  regfree(&re);
  return out;
}

int run_graph(const std::string& db, bool json, const std::string& group, bool per_clip) {
  auto r = read_database_info(db);
  if (!r) return std::fprintf(stderr, "segue: %s\n", r.error().to_string().c_str()), kBadInput;
  auto m = transition_matrix(db);
  if (!m) return std::fprintf(stderr, "segue: %s\n", m.error().to_string().c_str()), kBadInput;
  const std::size_t C = r->clips.size();
  auto grouped = group_names(r->clips, group);
  if (!grouped) return std::fprintf(stderr, "segue: %s\n", grouped.error().to_string().c_str()), kUsage;
  const std::vector<std::string> groups = std::move(grouped).value();
  std::vector<std::string> gl;
  for (const auto& g : groups)
    if (std::find(gl.begin(), gl.end(), g) == gl.end()) gl.push_back(g);
  const std::size_t G = gl.size();
  std::vector<long long> gm(G * G, 0);
  std::vector<int> gi(C);
  for (std::size_t c = 0; c < C; ++c) gi[c] = static_cast<int>(std::find(gl.begin(), gl.end(), groups[c]) - gl.begin());
  for (std::size_t a = 0; a < C; ++a)
    for (std::size_t b = 0; b < C; ++b) gm[static_cast<std::size_t>(gi[a]) * G + static_cast<std::size_t>(gi[b])] += (*m)[a * C + b];
  if (json) {
    nlohmann::json clips = nlohmann::json::array();
    for (std::size_t c = 0; c < C; ++c) clips.push_back({{"name", r->clips[c]}, {"frames", r->clip_frames[c]}, {"group", groups[c]}});
    nlohmann::json cm = nlohmann::json::array(), gmj = nlohmann::json::array();
    for (std::size_t a = 0; a < C; ++a)
      cm.push_back(std::vector<long long>(m->begin() + static_cast<std::ptrdiff_t>(a * C), m->begin() + static_cast<std::ptrdiff_t>((a + 1) * C)));
    for (std::size_t a = 0; a < G; ++a)
      gmj.push_back(std::vector<long long>(gm.begin() + static_cast<std::ptrdiff_t>(a * G), gm.begin() + static_cast<std::ptrdiff_t>((a + 1) * G)));
    const nlohmann::json out = {{"clips", clips},
                                {"frames", r->frames},
                                {"transitions", r->transitions},
                                {"candidates", r->candidates},
                                {"frames_in_largest_component", r->frames_in_largest},
                                {"share_in_largest_component", r->frames ? static_cast<double>(r->frames_in_largest) / r->frames : 0.0},
                                {"sigma", r->sigma},
                                {"threshold", r->min_probability},
                                {"definition", r->definition},
                                {"counts", counts_to_json(r->counts)},
                                {"clip_matrix", cm},
                                {"groups", gl},
                                {"group_matrix", gmj}};
    std::printf("%s\n", out.dump(2).c_str());
    return kOk;
  }
  print_db(*r, true);
  std::printf("\ntransitions between clip groups (row: from, column: to; %s):\n",
              group.empty() ? "names without their trailing number" : ("groups by --group '" + group + "'").c_str());
  std::size_t w = 6;
  for (const auto& g : gl) w = std::max(w, g.size());
  std::printf("  %-*s", static_cast<int>(w), "");
  for (std::size_t b = 0; b < G; ++b) std::printf(" %8s", ("[" + std::to_string(b) + "]").c_str());
  std::printf("\n");
  for (std::size_t a = 0; a < G; ++a) {
    std::printf("  %-*s", static_cast<int>(w), ("[" + std::to_string(a) + "] " + gl[a]).c_str());
    for (std::size_t b = 0; b < G; ++b) std::printf(" %8lld", gm[a * G + b]);
    std::printf("\n");
  }
  if (per_clip) {
    std::printf("\ntransitions between clips (from -> to: count):\n");
    for (std::size_t a = 0; a < C; ++a)
      for (std::size_t b = 0; b < C; ++b)
        if ((*m)[a * C + b]) std::printf("  %s -> %s: %lld\n", r->clips[a].c_str(), r->clips[b].c_str(), (*m)[a * C + b]);
  } else {
    std::printf("\nclips:\n");
    for (std::size_t c = 0; c < C; ++c) std::printf("  %-40s %6d frames  group [%d]\n", r->clips[c].c_str(), r->clip_frames[c], gi[c]);
  }
  return kOk;
}

int run_transitions(const std::string& db, const std::string& clip, int frame, double threshold, bool json) {
  auto r = transitions_at(db, clip, frame, threshold);
  if (!r) return std::fprintf(stderr, "segue: %s\n", r.error().to_string().c_str()), kBadInput;
  if (json) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& t : *r) a.push_back({{"clip", t.clip}, {"frame", t.frame}, {"probability", t.probability}, {"distance", t.distance}});
    std::printf("%s\n", a.dump(2).c_str());
    return kOk;
  }
  std::printf("%zu transitions from %s frame %d\n", r->size(), clip.c_str(), frame);
  for (const auto& t : *r) std::printf("  -> %-40s frame %5d  p %.3f  D %.4g\n", t.clip.c_str(), t.frame, t.probability, t.distance);
  return kOk;
}

// segue transitions --clusters: the options at a frame as actions (database/actions.h).
int run_actions(const std::string& path, const std::string& clip, int frame, double threshold, bool json) {
  auto db = load_database(path);
  if (!db) return std::fprintf(stderr, "segue: %s\n", db.error().to_string().c_str()), kBadInput;
  const int c = find_clip(db->info.clips, clip);
  if (c < 0) return std::fprintf(stderr, "segue: %s\n", unknown_clip(db->info.clips, clip, path).to_string().c_str()), kBadInput;
  const int frames = db->info.clip_frames[c];
  if (frame < 0 || frame >= frames)
    return std::fprintf(stderr, "segue: %s: clip '%s' has frames 0..%d, not %d\n", path.c_str(), clip.c_str(), frames - 1, frame), kBadInput;
  const int row = db->info.clip_first_row[c] + frame;
  ActionOptions ao;
  ao.min_probability = threshold;
  const std::vector<Action> actions = actions_at(*db, row, ao);
  const auto where = [&](int target) -> std::pair<std::string, int> {
    const int r = target == kPlayOn ? row + 1 : target;
    const int k = db->clip_of(r);
    return {db->info.clips[k], r - db->info.clip_first_row[k]};
  };
  if (json) {
    nlohmann::json a = nlohmann::json::array();
    for (const Action& x : actions) {
      nlohmann::json opts = nlohmann::json::array();
      for (std::size_t k = 0; k < x.targets.size(); ++k) {
        const auto [cn, f] = where(x.targets[k]);
        opts.push_back({{"clip", cn}, {"frame", f}, {"probability", x.probability[k]}, {"play_on", x.targets[k] == kPlayOn}});
      }
      a.push_back({{"clusters", x.path}, {"options", opts}});
    }
    std::printf("%s\n", nlohmann::json{{"actions", a}}.dump(2).c_str());
    return kOk;
  }
  std::size_t n = 0;
  for (const Action& x : actions) n += x.targets.size();
  std::printf("%zu actions (%zu options) at %s frame %d\n", actions.size(), n, clip.c_str(), frame);
  for (const Action& x : actions) {
    std::string path_text;
    for (const int k : x.path) path_text += (path_text.empty() ? "" : " > ") + std::to_string(k);
    const auto [cn, f] = where(x.representative());
    std::printf("  clusters %-16s %2zu option%s, e.g. %s%s frame %d (p %.3f)\n", path_text.c_str(), x.targets.size(), x.targets.size() == 1 ? "" : "s",
                x.representative() == kPlayOn ? "play on to " : "-> ", cn.c_str(), f, x.probability.front());
  }
  return kOk;
}

// segue clusters: the pose clusters, their agreement with the clip groups, options and actions per frame.
int run_clusters(const std::string& path, const std::string& group, bool json) {
  auto db = load_database(path);
  if (!db) return std::fprintf(stderr, "segue: %s\n", db.error().to_string().c_str()), kBadInput;
  auto groups = group_names(db->info.clips, group);
  if (!groups) return std::fprintf(stderr, "segue clusters: %s\n", groups.error().message.c_str()), kUsage;
  std::vector<std::string> names;
  std::vector<int> label(static_cast<std::size_t>(db->info.frames));
  for (int r = 0; r < db->info.frames; ++r) {
    const std::string& g = (*groups)[db->clip_of(r)];
    auto it = std::find(names.begin(), names.end(), g);
    if (it == names.end()) it = names.insert(names.end(), g);
    label[r] = static_cast<int>(it - names.begin());
  }
  const ClusterAgreement a = cluster_agreement(db->cluster, label);
  const ActionCounts n = count_actions(*db);
  std::vector<int> size(static_cast<std::size_t>(db->clusters), 0);
  for (const int c : db->cluster) ++size[c];
  if (json) {
    std::printf("%s\n",
                nlohmann::json{{"clusters", db->clusters},
                               {"sizes", size},
                               {"groups", names},
                               {"purity", a.purity},
                               {"adjusted_rand", a.adjusted_rand},
                               {"options_per_frame", n.options},
                               {"actions_per_frame", n.actions},
                               {"most_options", n.most_options},
                               {"most_actions", n.most_actions},
                               {"frames_with_transitions", n.frames}}
                    .dump(2)
                    .c_str());
    return kOk;
  }
  const auto [lo, hi] = std::minmax_element(size.begin(), size.end());
  std::printf("%s: %d pose clusters of %d to %d frames (%d frames)\n", path.c_str(), db->clusters, size.empty() ? 0 : *lo, size.empty() ? 0 : *hi,
              db->info.frames);
  std::printf("  agreement with the %zu clip groups (%s): purity %.3f, adjusted Rand index %.3f\n", names.size(),
              group.empty() ? "names without their trailing number" : group.c_str(), a.purity, a.adjusted_rand);
  std::printf(
      "    purity: the share of frames whose cluster's most common group is their own (1: no cluster mixes groups; clusters may still\n"
      "    split one group, as a walk's left and right steps do); adjusted Rand index: 1 when clusters and groups are the same\n"
      "    partition, about 0 when they agree no more than chance. Poses shared by several kinds of motion (a stand, a walk's\n"
      "    passing pose) lower both and are what make good transitions: low figures are not a fault.\n");
  std::printf("  per frame with transitions (%d): %.2f options (transitions and playing on, at most %d) -> %.2f actions (at most %d)\n", n.frames, n.options,
              n.most_options, n.actions, n.most_actions);
  std::printf(
      "    an action groups the options that lead through the same pose clusters (Lee et al. 2002): what `segue transitions --clusters`\n"
      "    and the viewer offer as choices instead of every transition.\n");
  return kOk;
}

void add_build_flags(CLI::App* c, BuildFlags& b) {
  const DatabaseOptions defaults;
  c->add_flag("--skip-bad", b.skip_bad,
              "Skip a file that cannot be read (a warning names it and why; the skipped files are listed at the end) instead of stopping");
  c->add_flag("--verbose", b.verbose, "Print the count after each pruning rule, the scan's work and the stage times");
  const auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  c->add_option("--config", b.config,
                "JSON build options: threshold, sigma, sigma_rule, sigma_quantile, keep, window, nu, height_weight, trivial_frames, weights {joint: w}, prune "
                "{rule: bool}, ... (docs/cli.md); flags given override it (default: none)")
      ->check(CLI::ExistingFile);
  c->add_option("--threshold", b.threshold,
                "Keep transitions with probability exp(-D/sigma) at least this (default " + num(defaults.transitions.min_probability) + ")");
  c->add_option("--sigma", b.sigma, "One sigma for every transition (default: from the data, by --sigma-rule)");
  c->add_option(
       "--sigma-rule", b.sigma_rule,
       "sigma from the data: variation (per pair of clips, from how much each changes in 1/30 s; the default), clip_pairs (one sigma: the median over pairs "
       "of clips of each pair's best candidate) or quantile")
      ->check(CLI::IsMember({"variation", "clip_pairs", "quantile"}));
  c->add_option("--variation-factor", b.variation_factor,
                "variation rule: sigma of clips a and b = this x the mean of their variations (default " + num(kVariationFactor) + ")")
      ->check(CLI::PositiveNumber);
  c->add_option("--sigma-quantile", b.quantile,
                "sigma from this quantile of all candidates' distances, selecting --sigma-rule quantile (default: none; the rule decides)");
  c->add_option("--keep", b.keep, "Keep candidates down to this probability for later thresholds (default " + num(defaults.transitions.keep_probability) + ")");
  c->add_option("--window", b.window, "Frames compared per transition (Kovar's window; default " + std::to_string(defaults.transitions.window) + ")");
  c->add_option(
      "--transitions-at", b.transitions_at,
      "Frames a transition may use: every_frame (the local minima of the distance; the default) or contact_changes (only where a foot plants or lifts, "
      "and every contact_gap s where none does: a scan of ~1/80 of the pairs; docs/motion_database.md)");
  c->add_option("--nu", b.nu, "Weight of the velocity term (Lee's nu; default " + num(defaults.weights.nu) + ")");
  c->add_option("--no-prune", b.no_rules, "Switch a rule off: contacts, local-maxima, threshold, connect, trivial, dead-ends (repeatable; default: all on)");
  add_skeleton_option(*c, b.to, "Skeleton definition the clips are retargeted onto (and whose names find the feet with --no-retarget)");
  c->add_flag("--no-retarget", b.no_retarget, "Use the clips' own skeleton (all must share it)");
  c->add_option("--clusters", b.clusters, "Pose clusters for actions (segue clusters; default: sqrt(frames / 32), 2 to 32)")->check(CLI::Range(1, 4096));
  c->add_flag("--mirror", b.mirror, "Also store every clip mirrored left to right (NAME_mirror): twice the motion, turns both ways (default: off)");
  c->add_option("--match-schema", b.match_schema,
                "JSON feature schema for motion matching, {\"channels\": [{\"kind\", \"joint\" or \"times\", \"weight\"}, ...]} (default: both feet's "
                "positions and velocities, the hips' "
                "velocity, the trajectory's positions and facing at 1/3, 2/3 and 1 s; docs/synthesis.md)")
      ->check(CLI::ExistingFile);
  c->add_option("--jobs", b.jobs, "Threads (0: all cores)");
  c->add_flag("--mpi", b.mpi, "Spread the pair scan over MPI ranks (mpirun -np K segue build ... --mpi); rank 0 writes");
  c->add_flag("--full-scan", b.full_scan, "Evaluate every pair in full, without the scan's bounds: the same database (for comparison)");
  c->add_flag("--bounded-scan", b.bounded_scan,
              "Use the scan's bounds at any size (default: from 65,536 frames on, where they start to pay): the same database");
}
}  // namespace

namespace {
// The flags of the database commands (each parses only its own).
struct DatabaseFlags {
  std::string db, clip, group;
  std::vector<std::string> inputs;
  BuildFlags flags;
  double threshold = 0;
  std::optional<double> sigma;
  bool json = false, per_clip = false;
  int frame = 0;
};
struct TagFlags {
  std::string db, clip, frames, tag;
  bool remove = false, list = false, json = false, verbose = false;
};
struct MatchFlags {
  std::string db, schema;
  bool json = false;
};

// segue tag: add or remove a tag on frames of a clip, or list the tags.
int run_tag(const TagFlags& f) {
  if (f.list) {
    if (!f.clip.empty() || !f.tag.empty() || !f.frames.empty() || f.remove) return fail("--list takes no --clip, --frames, --tag or --remove", kUsage, "tag");
    auto tags = read_tags(f.db);
    if (!tags) return fail(tags.error().to_string(), kBadInput, "tag");
    if (f.json) {
      nlohmann::json j = nlohmann::json::array();
      for (const TagRange& t : *tags) j.push_back({{"clip", t.clip}, {"frames", std::to_string(t.first) + ":" + std::to_string(t.last + 1)}, {"tag", t.tag}});
      std::printf("%s\n", nlohmann::json{{"tags", j}}.dump(2).c_str());
    } else {
      for (const TagRange& t : *tags) {
        const std::string frames = std::to_string(t.first) + ":" + std::to_string(t.last + 1);  // the --frames grammar: the last one past the end
        std::printf("%-40s frames %-11s %s\n", t.clip.c_str(), frames.c_str(), t.tag.c_str());
      }
      if (tags->empty()) std::printf("no tags\n");
    }
    return kOk;
  }
  if (f.clip.empty() || f.tag.empty()) return fail("--clip and --tag are required (or --list)", kUsage, "tag");
  auto info = read_database_info(f.db);
  if (!info) return fail(info.error().to_string(), kBadInput, "tag");
  // --clip: a name, or a shell pattern (walk_*, *run?) matched against every clip's name.
  std::vector<int> clips;
  if (f.clip.find_first_of("*?[") != std::string::npos) {
    for (std::size_t c = 0; c < info->clips.size(); ++c)
      if (fnmatch(f.clip.c_str(), info->clips[c].c_str(), 0) == 0) clips.push_back(static_cast<int>(c));
    if (clips.empty()) return fail("--clip " + f.clip + ": no clip's name matches (the clips: " + name_list(info->clips) + ")", kBadInput, "tag");
  } else {
    const int c = find_clip(info->clips, f.clip);
    if (c < 0) return fail(unknown_clip(info->clips, f.clip, f.db).to_string(), kBadInput, "tag");
    clips.push_back(c);
  }
  std::vector<TagRange> ranges;
  for (const int c : clips) {
    const int n = info->clip_frames[static_cast<std::size_t>(c)];
    auto range = f.frames.empty() ? Result<std::pair<int, int>>(std::pair<int, int>{0, n}) : parse_frames(f.frames, n);
    if (!range) return fail(range.error().message + (clips.size() > 1 ? " (clip " + info->clips[c] + ")" : ""), kUsage, "tag");
    ranges.push_back({info->clips[c], range->first, range->second - 1, f.tag});  // TagRange frames are inclusive
  }
  auto out = tag_database(f.db, ranges, f.remove);
  if (!out) return fail(out.error().to_string(), kBadInput, "tag");
  const TagRange& r = ranges.front();
  if (ranges.size() == 1)
    std::printf("%s: %s '%s' %s frames %d:%d of %s (%d frames)\n", f.db.c_str(), f.remove ? "removed" : "tagged", r.tag.c_str(), f.remove ? "from" : "on",
                r.first, r.last + 1, r.clip.c_str(), r.last - r.first + 1);
  else
    std::printf("%s: %s '%s' %s %s of %zu clips: %s\n", f.db.c_str(), f.remove ? "removed" : "tagged", r.tag.c_str(), f.remove ? "from" : "on",
                f.frames.empty() ? "every frame" : ("frames " + f.frames).c_str(), ranges.size(),
                name_list([&] {
                  std::vector<std::string> names;
                  for (const auto& x : ranges) names.push_back(x.clip);
                  return names;
                }())
                    .c_str());
  if (f.verbose) {
    std::printf("%s: ", f.db.c_str());
    print_db(*out, true);
  } else {
    std::printf("%s: %s transitions; %.1f%% of the frames can be reached and left again\n", f.db.c_str(), grouped(out->transitions).c_str(),
                out->frames ? 100.0 * out->frames_in_largest / out->frames : 0.0);
  }
  return kOk;
}

// segue match-features: the stored feature schema and each channel's spread, or a new schema.
int run_match_features(const MatchFlags& f) {
  if (!f.schema.empty()) {
    auto text = read_text_file(f.schema);
    if (!text) return fail(text.error().to_string(), kBadInput, "match-features");
    auto schema = schema_from_text(*text, f.schema);
    if (!schema) return fail(schema.error().to_string(), kBadInput, "match-features");
    auto r = set_match_schema(f.db, *schema);
    if (!r) return fail(r.error().to_string(), kBadInput, "match-features");
  }
  auto db = load_database(f.db);
  if (!db) return fail(db.error().to_string(), kBadInput, "match-features");
  const MatchSchema& schema = db->match_schema;
  const auto norm = FeatureNormalization::of(schema, db->match_features, db->info.frames);
  nlohmann::json channels = nlohmann::json::array();
  std::size_t at = 0;
  for (const auto& c : schema.channels) {
    const std::size_t k = static_cast<std::size_t>(c.values());
    // The channel's spread (its values' mean standard deviation), as the normalization used it.
    const float scale = norm.scale[at];
    const double spread = scale > 0 ? c.weight / static_cast<double>(scale) : 0;
    channels.push_back({{"channel", channel_label(c)}, {"values", k}, {"weight", c.weight}, {"spread", spread}});
    at += k;
  }
  if (f.json) {
    std::printf(
        "%s\n",
        nlohmann::json{{"schema", schema_to_json(schema)}, {"frames", db->info.frames}, {"values", schema.values()}, {"channels", channels}}.dump(2).c_str());
  } else {
    std::printf("%s: %d frames x %d feature values%s\n", f.db.c_str(), db->info.frames, schema.values(),
                f.schema.empty() ? "" : " (stored under the new schema)");
    for (const auto& c : channels)
      std::printf("  %-44s %d values, weight %-5g spread %.4g (length units, per second for velocities)\n", c["channel"].get<std::string>().c_str(),
                  c["values"].get<int>(), c["weight"].get<double>(), c["spread"].get<double>());
  }
  return kOk;
}

// segue prune: a new threshold (and sigma) from the stored candidates.
int run_prune(const std::string& db, double threshold, std::optional<double> sigma, bool verbose) {
  auto r = prune_database(db, threshold, sigma.value_or(-1));
  if (!r) return fail(r.error().to_string());
  std::printf("%s: ", db.c_str());
  print_db(*r, verbose);
  print_warnings(db, *r);
  return kOk;
}

// tag: frames marked for synthesis.
void add_tag_command(CLI::App& app, int& rc) {
  auto tf = std::make_shared<TagFlags>();
  auto* tag = app.add_subcommand(
      "tag", "Tag frames of a clip (exclude: never played; no-enter: no transition lands there; any other tag for --tags), or list the tags");
  tag->add_option("db", tf->db, "Database file")->required()->check(CLI::ExistingFile);
  tag->add_option("--clip", tf->clip, "Clip name (see segue graph), or a shell pattern such as 'walk_*' for every clip it matches; required unless --list");
  tag->add_option("--frames", tf->frames,
                  "Frames A:B as everywhere (0-based, B one past the last; either may be left out or negative, counting from the end), or A for one "
                  "frame; default: the whole clip");
  tag->add_option("--tag", tf->tag, "The tag: exclude, no-enter, or a name of your own (walk, take 3); required unless --list");
  tag->add_flag("--remove", tf->remove, "Take the tag off those frames instead");
  tag->add_flag("--list", tf->list, "List the database's tags (default: add --tag)");
  tag->add_flag("--json", tf->json, "--list: print JSON");
  tag->add_flag("--verbose", tf->verbose, "Print the database's full summary after the change");
  tag->callback([tf, &rc] { rc = run_tag(*tf); });
}

// graph, transitions, match-features, clusters: what a database holds.
void add_inspect_commands(CLI::App& app, int& rc, const std::shared_ptr<DatabaseFlags>& s) {
  auto* graph = app.add_subcommand("graph", "Summarize a motion database: transitions after each pruning rule, connectivity, transitions between clips");
  graph->add_option("db", s->db, "Database file")->required()->check(CLI::ExistingFile);
  graph->add_flag("--json", s->json, "Print JSON (with the clip-by-clip and group matrices)");
  graph->add_option("--group", s->group,
                    "POSIX extended regular expression whose first capture names a clip's group (default: the name without a trailing number)");
  graph->add_flag("--clips", s->per_clip, "Also list the transitions between every pair of clips");
  graph->callback([s, &rc] { rc = run_graph(s->db, s->json, s->group, s->per_clip); });

  auto* trans = app.add_subcommand("transitions", "List the transitions leaving one frame of a clip");
  trans->add_option("db", s->db, "Database file")->required()->check(CLI::ExistingFile);
  trans->add_option("--clip", s->clip, "Clip name (see segue graph)")->required();
  trans->add_option("--frame", s->frame, "Frame (0-based)")->required();
  trans->add_option("--threshold", s->threshold, "Only probabilities at least this");
  trans->add_flag("--json", s->json, "Print JSON");
  trans->add_flag("--clusters", s->per_clip,
                  "Group the options into actions by the pose clusters they lead through (Lee's cluster tree; default: every transition)");
  trans->callback([s, &rc] {
    rc = s->per_clip ? run_actions(s->db, s->clip, s->frame, s->threshold, s->json) : run_transitions(s->db, s->clip, s->frame, s->threshold, s->json);
  });

  auto mf = std::make_shared<MatchFlags>();
  auto* match = app.add_subcommand(
      "match-features", "Show the motion-matching feature schema of a motion database and each channel's spread, or store features under a new schema");
  match->add_option("db", mf->db, "Database file")->required()->check(CLI::ExistingFile);
  match->add_option("--schema", mf->schema, "JSON schema to store features under (rewrites the feature table only; default: show the stored one)")
      ->check(CLI::ExistingFile);
  match->add_flag("--json", mf->json, "Print JSON");
  match->callback([mf, &rc] { rc = run_match_features(*mf); });

  auto* clusters = app.add_subcommand(
      "clusters", "Pose clusters of a motion database (Lee et al. 2002's higher layer): agreement with the clip groups, options and actions per frame");
  clusters->add_option("db", s->db, "Database file")->required()->check(CLI::ExistingFile);
  clusters->add_option("--group", s->group,
                       "POSIX extended regular expression whose first capture names a clip's group (default: the name without a trailing number)");
  clusters->add_flag("--json", s->json, "Print JSON");
  clusters->callback([s, &rc] { rc = run_clusters(s->db, s->group, s->json); });
}

}  // namespace

// build, add, prune (and, through the two above, tag and the commands that inspect a database).
void add_database_commands(CLI::App& app, int& rc) {
  auto s = std::make_shared<DatabaseFlags>();
  auto* build = app.add_subcommand("build", "Build a motion database: transitions between frames (Lee et al. 2002), pruned, in SQLite");
  build->add_option("db", s->db, "Database file (replaced in one transaction)")->required();
  build->add_option("clips", s->inputs, "Motion files or folders")->required();
  add_build_flags(build, s->flags);
  build->callback([s, &rc] { rc = run_build(s->db, s->inputs, s->flags, false); });

  auto* add = app.add_subcommand("add", "Add clips to a motion database: only the new pairs are scanned; the result equals a full build");
  add->add_option("db", s->db, "Database file")->required()->check(CLI::ExistingFile);
  add->add_option("clips", s->inputs, "Motion files or folders")->required();
  add->add_option("--jobs", s->flags.jobs, "Threads (0: all cores)");
  add->add_flag("--mpi", s->flags.mpi, "Spread the pair scan over MPI ranks");
  add->add_flag("--full-scan", s->flags.full_scan, "Evaluate every new pair in full, without the scan's bounds (the same database)");
  add->add_flag("--bounded-scan", s->flags.bounded_scan, "Use the scan's bounds at any size (the same database)");
  add->add_flag("--skip-bad", s->flags.skip_bad, "Skip a file that cannot be read (a warning names it and why) instead of stopping");
  add->add_flag("--verbose", s->flags.verbose, "Print the count after each pruning rule and the scan's work");
  add->callback([s, &rc] { rc = run_build(s->db, s->inputs, s->flags, true); });

  auto* prune = app.add_subcommand("prune", "Re-threshold a motion database from its stored candidates, without a rebuild");
  prune->add_option("db", s->db, "Database file")->required()->check(CLI::ExistingFile);
  prune->add_option("--threshold", s->threshold, "New threshold on the probability, in (0, 1]")->required()->check(within(1e-9, 1));
  prune->add_option("--sigma", s->sigma, "New sigma (default: as built)")->check(positive());
  prune->add_flag("--verbose", s->flags.verbose, "Print the count after each pruning rule");
  prune->callback([s, &rc] { rc = run_prune(s->db, s->threshold, s->sigma, s->flags.verbose); });

  add_tag_command(app, rc);
  add_inspect_commands(app, rc, s);
}

}  // namespace segue::cli
