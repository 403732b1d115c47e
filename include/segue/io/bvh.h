#pragma once
// Reading and writing BVH (Biovision hierarchy) files. See docs/formats/bvh.md for what is
// accepted and docs/conventions.md for how channels become rotations.
//
// The reader takes what the wild writes: CR, LF, CRLF (mixed too), tabs, any indentation, blank
// lines, no final newline, names with spaces/colons/dots, 0-9 channels per joint in any order,
// several ROOTs, End Sites, exponents, very long lines, zero frames. Every refusal is an Error with
// file, line, column, what was expected and in which joint. The motion section is parsed in place
// from a memory-mapped file, without per-token allocation, split over threads for large files.
#include <string>
#include <string_view>
#include <vector>

#include "segue/base/error.h"
#include "segue/io/bvh_document.h"

namespace segue {

struct BvhReadOptions {
  // A "Frames:" count that differs from the data lines is an error naming both counts; with this
  // set it is a warning and the data lines decide.
  bool accept_frame_count_mismatch = false;
  // Threads for the motion section; 0 = hardware concurrency. Results do not depend on it.
  int threads = 0;
};

// `file_name` is used in messages only. `warnings`, when given, receives non-fatal findings.
Result<BvhDocument> parse_bvh(std::string_view text, std::string_view file_name, const BvhReadOptions& options = {},
                              std::vector<std::string>* warnings = nullptr);
Result<BvhDocument> read_bvh(const std::string& path, const BvhReadOptions& options = {}, std::vector<std::string>* warnings = nullptr);

// LF line endings, tab indentation, numbers in shortest round-trip form, so that
// parse_bvh(write_bvh(d)) == d bit for bit.
std::string write_bvh(const BvhDocument& doc);
// Atomic: writes a temporary file beside `path` and renames it over `path`.
Status save_bvh(const BvhDocument& doc, const std::string& path);

}  // namespace segue
