#pragma once
// Whole-file access: read-only memory maps for parsing, atomic replacement for writing.
#include <string>
#include <string_view>

#include "segue/base/error.h"

namespace segue {

// A read-only view of a whole file, memory-mapped (empty files give an empty view). Move-only.
// Only regular files open: a folder, FIFO, socket or device is refused at once (never blocks).
class MappedFile {
 public:
  static Result<MappedFile> open(const std::string& path);
  MappedFile() = default;
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  std::string_view text() const { return {data_, size_}; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

// A whole regular file as text, refused above `max_bytes` (for small inputs: plans, paths,
// scripts, configurations); the same refusals as MappedFile.
Result<std::string> read_text_file(const std::string& path, std::size_t max_bytes = 64u << 20);

// FNV-1a 64 of `bytes` as 16 lowercase hex digits: a content fingerprint for catalogs and
// databases (not cryptographic).
std::string fnv1a64_hex(std::string_view bytes);

// A whole file's content fingerprint (fnv1a64_hex of its bytes) and its size in bytes.
struct FileFingerprint {
  std::string hash;
  long long size = 0;
};
Result<FileFingerprint> fingerprint_file(const std::string& path);

// The file an output to `path` really replaces: `path` itself, or the file a symlink (or a
// chain of them) points to, so the link stays and its target is replaced atomically. An existing
// path that is not a regular file (a device such as /dev/full, a FIFO, a socket, a folder) is
// refused: writing it by temporary file and rename would replace the device with a file. A link
// in a sticky, world-writable folder (/tmp) that belongs to neither this user nor the folder's
// owner is refused, not followed (the kernel's fs.protected_symlinks rule, which renames escape).
Result<std::string> resolve_output(const std::string& path);

// Renames the finished temporary `tmp` over `path` (a resolve_output result) keeping an existing
// file's owner and mode: a 0600 file stays 0600, and a file of another user keeps its owner
// (root writing it: chown) or is refused (anyone else: it would change hands). `given` names the
// output in errors. Every output of segue ends here.
Status replace_file(const std::string& tmp, const std::string& path, const std::string& given);

// Whether `path` can be written as an output before any work starts: its folder exists, is a
// folder and is writable, and `path` is not a folder. The error names `path` as the user gave it.
Status check_output_path(const std::string& path);

// Writes `contents` to a temporary file in the same folder, flushes it, then renames it over
// `path` (resolve_output's: through symlinks): readers see the old file or the new one, never a part.
Status write_file_atomic(const std::string& path, std::string_view contents);

// Descriptors (pipes, files), retrying interrupted calls. write_all: all `n` bytes, false on an
// error (errno says which). read_exact: exactly `n` bytes, false on an error or an early end.
// read_to_end: everything until the end (an error ends it too).
bool write_all(int fd, const void* data, std::size_t n);
bool read_exact(int fd, void* data, std::size_t n);
std::string read_to_end(int fd);

}  // namespace segue
