#include "segue/base/file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

namespace segue {

Result<MappedFile> MappedFile::open(const std::string& path) {
  // O_NONBLOCK: a FIFO with no writer would block open() for ever; it is refused below instead.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return Error{std::string("cannot open: ") + std::strerror(errno), path};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return Error{std::string("cannot stat: ") + std::strerror(e), path};
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{S_ISDIR(st.st_mode)                              ? "is a folder, not a file"
                     : S_ISFIFO(st.st_mode)                       ? "is a pipe (FIFO), not a file; segue reads regular files"
                     : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "is a device, not a file; segue reads regular files"
                                                                  : "not a regular file",
                 path};
  }
  MappedFile m;
  m.size_ = static_cast<std::size_t>(st.st_size);
  if (m.size_ > 0) {
    void* p = ::mmap(nullptr, m.size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p == MAP_FAILED) {
      const int e = errno;
      ::close(fd);
      return Error{std::string("cannot map: ") + std::strerror(e), path};
    }
    ::madvise(p, m.size_, MADV_SEQUENTIAL);
    m.data_ = static_cast<const char*>(p);
  }
  ::close(fd);
  return m;
}

Result<std::string> read_text_file(const std::string& path, std::size_t max_bytes) {
  auto m = MappedFile::open(path);
  if (!m) return m.error();
  if (m->text().size() > max_bytes) return Error("larger than " + std::to_string(max_bytes >> 20) + " MB; not a file of this kind", path);
  return std::string(m->text());
}

MappedFile::MappedFile(MappedFile&& o) noexcept : data_(o.data_), size_(o.size_) {
  o.data_ = nullptr;
  o.size_ = 0;
}
MappedFile& MappedFile::operator=(MappedFile&& o) noexcept {
  if (this != &o) {
    this->~MappedFile();
    data_ = o.data_;
    size_ = o.size_;
    o.data_ = nullptr;
    o.size_ = 0;
  }
  return *this;
}
MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
}

std::string fnv1a64_hex(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

Result<FileFingerprint> fingerprint_file(const std::string& path) {
  auto f = MappedFile::open(path);
  if (!f) return f.error();
  return FileFingerprint{fnv1a64_hex(f->text()), static_cast<long long>(f->text().size())};
}

namespace {
// Whether following the symbolic link `link` is safe, by the rule the kernel applies to opens
// (fs.protected_symlinks): a link in a sticky, world-writable folder (/tmp) is followed only when
// it belongs to this user or to the folder's owner. segue reads the link and renames over its
// target, which the kernel's own check never sees, so it checks here. "" when safe, else why not.
std::string unsafe_link(const std::filesystem::path& link) {
  struct stat ls {
  }, ds{};
  if (::lstat(link.c_str(), &ls) != 0) return {};
  const std::filesystem::path dir = link.parent_path().empty() ? std::filesystem::path(".") : link.parent_path();
  if (::stat(dir.c_str(), &ds) != 0) return {};
  const bool shared = (ds.st_mode & S_ISVTX) && (ds.st_mode & S_IWOTH);
  if (!shared || ls.st_uid == ::geteuid() || ls.st_uid == ds.st_uid) return {};
  return "cannot write through the symbolic link: it belongs to another user (uid " + std::to_string(ls.st_uid) + ") in the shared folder " + dir.string() +
      ", so it may point anywhere; remove it or write elsewhere";
}
}  // namespace

Result<std::string> resolve_output(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = path;
  for (int hops = 0; hops < 40; ++hops) {
    const fs::file_status st = fs::symlink_status(p, ec);
    if (ec || st.type() == fs::file_type::not_found) return p.string();  // a new file
    if (st.type() == fs::file_type::symlink) {
      if (const std::string why = unsafe_link(p); !why.empty()) return Error(why, path);
      const fs::path target = fs::read_symlink(p, ec);
      if (ec) return Error("cannot read the symbolic link: " + ec.message(), path);
      p = target.is_absolute() ? target : p.parent_path() / target;
      continue;
    }
    if (st.type() == fs::file_type::regular) return p.string();
    const char* what = st.type() == fs::file_type::directory ? "a folder; give a file name"
        : st.type() == fs::file_type::fifo                   ? "a pipe (FIFO); segue writes regular files"
        : st.type() == fs::file_type::socket                 ? "a socket; segue writes regular files"
                                                             : "a device; segue writes regular files (it would replace the device)";
    return Error(std::string("cannot write: it is ") + what, path);
  }
  return Error("cannot write: too many levels of symbolic links", path);
}

Status replace_file(const std::string& tmp, const std::string& path, const std::string& given) {
  struct stat old {};
  if (::lstat(path.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
    struct stat now {};
    if (::stat(tmp.c_str(), &now) != 0) return Error{std::string("cannot replace: ") + std::strerror(errno), given};
    // The owner first (chown may clear set-id bits), then the mode.
    if ((now.st_uid != old.st_uid || now.st_gid != old.st_gid) && ::chown(tmp.c_str(), old.st_uid, old.st_gid) != 0 && now.st_uid != old.st_uid)
      return Error{"cannot replace: the file belongs to uid " + std::to_string(old.st_uid) +
                       ", and a new file in its place would belong to this user; remove it first or write elsewhere",
                   given};
    if (::chmod(tmp.c_str(), old.st_mode & 07777) != 0) return Error{std::string("cannot keep the file's mode: ") + std::strerror(errno), given};
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) return Error{std::string("cannot replace: ") + std::strerror(errno), given};
  return Ok{};
}

Status check_output_path(const std::string& given) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (given.empty()) return Error("no output file given");
  auto resolved = resolve_output(given);
  if (!resolved) return resolved.error();
  const std::string& path = *resolved;
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::exists(folder, ec)) return Error("cannot write: the folder " + folder.string() + " does not exist", given);
  if (!fs::is_directory(folder, ec)) return Error("cannot write: " + folder.string() + " is not a folder", given);
  if (::access(folder.c_str(), W_OK) != 0)
    return Error("cannot write: the folder " + folder.string() + " is not writable (" + std::strerror(errno) + ")", given);
  return Ok{};
}

Status write_file_atomic(const std::string& given, std::string_view contents) {
  if (auto s = check_output_path(given); !s) return s;
  auto resolved = resolve_output(given);
  if (!resolved) return resolved.error();
  const std::string& path = *resolved;  // a symlink's target: the link stays
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(rd() % 1000000) + "~";
  // O_EXCL | O_NOFOLLOW: never through a file or link someone placed under that name.
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return Error{std::string("cannot write: ") + std::strerror(errno), given};
  if (!write_all(fd, contents.data(), contents.size())) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    return Error{std::string("cannot write: ") + std::strerror(e), given};
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    return Error{"cannot flush", given};
  }
  if (auto s = replace_file(tmp, path, given); !s) {
    ::unlink(tmp.c_str());
    return s;
  }
  return Ok{};
}

bool write_all(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool read_exact(int fd, void* data, std::size_t n) {
  auto* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

std::string read_to_end(int fd) {
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const ssize_t r = ::read(fd, buf, sizeof buf);
    if (r > 0)
      out.append(buf, static_cast<std::size_t>(r));
    else if (r == 0 || errno != EINTR)
      break;
  }
  return out;
}

}  // namespace segue
