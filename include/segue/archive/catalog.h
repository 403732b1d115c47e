#pragma once
// An indexed archive of a motion library: a folder tree of BVH and ASF/AMC files scanned into a
// self-contained SQLite catalog (schema in catalog.cpp), re-indexed incrementally, listed and
// exported as a static HTML catalog.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "segue/base/error.h"

namespace segue {

struct CatalogEntry {
  std::string path;      // relative to the indexed root, '/' separated
  std::string category;  // the folder part of `path` ("" at the top)
  long long size = 0;
  std::string hash;    // FNV-1a 64 of the bytes, 16 hex digits
  std::string format;  // bvh, asf, asf+amc
  std::string family;  // skeleton family label ("<root> <joints>j <signature prefix>")
  std::string signature;
  int joints = 0, frames = 0;
  double fps = 0, duration = 0;
  std::string root;
  std::string mapping;  // "22/22" joints mapped onto the canonical humanoid, or "no"
  std::string mapping_note;
  std::string error;  // why the file could not be read; empty when it was
};

struct IndexStats {
  int scanned = 0;    // motion files found
  int read = 0;       // files read and parsed this pass (new or changed)
  int unchanged = 0;  // skipped: same size and modification time as recorded
  int removed = 0;    // rows dropped for files that are gone
  int failed = 0;     // files recorded with an error (this pass or before)
  double seconds = 0;
};

struct IndexOptions {
  std::string definition = "humanoid";  // mapping status against this definition
  // Called after each file with (done, total); may be empty.
  std::function<void(int, int)> progress;
};

// Scans `root` recursively for .bvh, .amc and .asf files and brings the catalog at
// `catalog_path` up to date in one transaction (an interrupted run leaves the previous
// catalog). Files whose size and modification time match their row are not read again.
Result<IndexStats> index_archive(const std::string& root, const std::string& catalog_path, const IndexOptions& options = {});

struct ListFilter {
  std::optional<std::string> family, category;
};
Result<std::vector<CatalogEntry>> list_archive(const std::string& catalog_path, const ListFilter& filter = {});

// Writes OUT_DIR/index.html: categories, a table per category, and the skeleton families by
// joint count and source as an SVG bar chart. A thumbnail column shows OUT_DIR/thumbs/<path>.png
// where such a file exists.
Status write_archive_html(const std::string& catalog_path, const std::string& out_dir);

}  // namespace segue
