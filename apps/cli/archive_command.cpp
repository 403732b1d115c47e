// segue archive: an indexed catalog of a motion library, with a static HTML view.
#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "helpers.h"
#include "progress.h"
#include "segue/archive/catalog.h"
#include "segue/base/suggest.h"

namespace segue::cli {
namespace {

// ---- archive ------------------------------------------------------------------------------------
int cmd_archive_index(const std::string& dir, const std::string& catalog, const std::string& html) {
  std::unique_ptr<cli::Progress> bar;
  IndexOptions o;
  o.progress = [&bar](int done, int total) {
    if (!bar) bar = std::make_unique<cli::Progress>("index", static_cast<std::size_t>(total), "files");
    bar->advance();
    if (done == total) bar->finish();
  };
  auto st = index_archive(dir, catalog, o);
  if (!st) return std::fprintf(stderr, "segue: %s\n", st.error().to_string().c_str()), kBadInput;
  std::printf("%s: %d motion files, %d read, %d unchanged, %d removed, %d unreadable (%.2f s)\n", catalog.c_str(), st->scanned, st->read, st->unchanged,
              st->removed, st->failed, st->seconds);
  if (!html.empty()) {
    // Thumbnails need GL: the segue-render helper draws them when it is installed.
    if (const int t = run_helper("segue-render", {"thumbnails", dir, catalog, html}); t > 0)
      return t;
    else if (t < 0)
      std::fprintf(stderr, "segue: no thumbnails in the HTML (segue-render is not installed)\n");
    if (auto s = write_archive_html(catalog, html); !s) return std::fprintf(stderr, "segue: %s\n", s.error().to_string().c_str()), kBadInput;
    std::printf("%s/index.html\n", html.c_str());
  }
  return kOk;
}

int cmd_archive_list(const std::string& catalog, const std::string& family, const std::string& category, bool json) {
  ListFilter f;
  if (!family.empty()) f.family = family;
  if (!category.empty()) f.category = category;
  auto rows = list_archive(catalog, f);
  if (!rows) return std::fprintf(stderr, "segue: %s\n", rows.error().to_string().c_str()), kBadInput;
  if (rows->empty() && (f.family || f.category)) {
    // Nothing matched a filter: name what the catalog holds.
    auto all = list_archive(catalog);
    std::vector<std::string> families, categories;
    if (all)
      for (const auto& e : *all) {
        if (!e.family.empty() && std::find(families.begin(), families.end(), e.family) == families.end()) families.push_back(e.family);
        if (std::find(categories.begin(), categories.end(), e.category) == categories.end()) categories.push_back(e.category);
      }
    if (f.family && !families.empty())
      std::fprintf(stderr, "segue: no files of family '%s'%s; the catalog's families: %s\n", family.c_str(), did_you_mean(family, families).c_str(),
                   name_list(families, 12).c_str());
    if (f.category && !categories.empty())
      std::fprintf(stderr, "segue: no files in category '%s'%s; the catalog's categories: %s\n", category.c_str(), did_you_mean(category, categories).c_str(),
                   name_list(categories, 12).c_str());
  }
  if (json) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : *rows)
      a.push_back({{"path", e.path},
                   {"category", e.category},
                   {"size", e.size},
                   {"hash", e.hash},
                   {"format", e.format},
                   {"family", e.family},
                   {"signature", e.signature},
                   {"joints", e.joints},
                   {"frames", e.frames},
                   {"fps", e.fps},
                   {"duration", e.duration},
                   {"root", e.root},
                   {"mapping", e.mapping},
                   {"mapping_note", e.mapping_note},
                   {"error", e.error}});
    std::printf("%s\n", a.dump(2).c_str());
    return kOk;
  }
  for (const auto& e : *rows) {
    if (!e.error.empty()) {
      std::printf("%-60s ERROR %s\n", e.path.c_str(), e.error.c_str());
      continue;
    }
    std::printf("%-60s %-7s %4d joints %6d frames %6.1f fps %8.2f s  %-28s map %s\n", e.path.c_str(), e.format.c_str(), e.joints, e.frames, e.fps, e.duration,
                e.family.c_str(), e.mapping.c_str());
  }
  return kOk;
}

}  // namespace

void add_archive_command(CLI::App& app, int& rc) {
  // Option storage must outlive parsing: static, as each add_* function runs once per process.
  auto* archive = app.add_subcommand("archive", "An indexed catalog of a motion library (SQLite), with a static HTML view");
  archive->require_subcommand(1);
  static std::string ar_dir, ar_catalog = "segue-archive.sqlite", ar_html, ar_family, ar_category;
  static bool ar_json = false;
  auto* ar_index = archive->add_subcommand("index", "Scan a folder tree of BVH/ASF/AMC files into the catalog; re-indexing reads only changed files");
  ar_index->add_option("dir", ar_dir, "Folder to scan")->required()->check(CLI::ExistingDirectory);
  ar_index->add_option("--catalog", ar_catalog, "Catalog file")->capture_default_str();
  ar_index->add_option("--html", ar_html, "Also write OUT_DIR/index.html");
  ar_index->callback([&] { rc = cmd_archive_index(ar_dir, ar_catalog, ar_html); });
  auto* ar_list = archive->add_subcommand("list", "List catalogued files");
  ar_list->add_option("--catalog", ar_catalog, "Catalog file")->capture_default_str();
  ar_list->add_option("--family", ar_family, "Only this skeleton family: its label, a part of it (joint_Root, 65j) or a signature's first digits");
  ar_list->add_option("--category", ar_category, "Only this category (folder, with its subfolders)");
  ar_list->add_flag("--json", ar_json, "Print JSON");
  ar_list->callback([&] { rc = cmd_archive_list(ar_catalog, ar_family, ar_category, ar_json); });
}

}  // namespace segue::cli
