// One writer per database at a time, and what dead writers left behind (detail/format.h).
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include "detail/format.h"
#include "segue/base/file.h"

namespace segue::detail {
namespace fs = std::filesystem;

namespace {
std::string lock_path(const std::string& db_path) {
  auto r = resolve_output(db_path);
  return (r ? *r : db_path) + ".lock";
}
}  // namespace

Result<WriterLock> WriterLock::acquire(const std::string& db_path, const std::function<void(const std::string&)>& notice, double wait_seconds) {
  const std::string path = lock_path(db_path);
  // O_NOFOLLOW: a lock file name someone made a link cannot send the open anywhere.
  const auto open_lock = [&path]() { return ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644); };
  // The lock file is removed by its writer when done (no file stays beside the database). A
  // writer that opened it before that removal locks a file no longer there: after locking, the
  // name must still be this file, else it starts over on the new one.
  const auto stale = [&path](int locked) {
    struct stat a {
    }, b{};
    return ::fstat(locked, &a) != 0 || ::lstat(path.c_str(), &b) != 0 || a.st_ino != b.st_ino || a.st_dev != b.st_dev;
  };
  int fd = open_lock();
  if (fd < 0) return Error(std::string("motion database: cannot create its lock file ") + path + ": " + std::strerror(errno), db_path);
  const auto start = std::chrono::steady_clock::now();
  bool told = false;
  for (;;) {
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      if (!stale(fd)) break;
      ::close(fd);
      fd = open_lock();
      if (fd < 0) return Error(std::string("motion database: cannot create its lock file ") + path + ": " + std::strerror(errno), db_path);
      continue;
    }
    if (errno != EWOULDBLOCK && errno != EINTR) {
      const int e = errno;
      ::close(fd);
      return Error(std::string("motion database: cannot lock: ") + std::strerror(e), db_path);
    }
    char pid[32] = {};
    (void)::pread(fd, pid, sizeof pid - 1, 0);
    const std::string who = pid[0] ? "process " + std::string(pid) : "another process";
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > wait_seconds) {
      ::close(fd);
      return Error("motion database: " + who + " is still writing it after " + std::to_string(static_cast<int>(wait_seconds)) + " s; try again when it is done",
                   db_path);
    }
    if (!told && notice) notice("waiting for " + who + ", which is writing " + db_path);
    told = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(fd, 0) == 0) (void)::pwrite(fd, me.data(), me.size(), 0);
  WriterLock l;
  l.fd_ = fd;
  l.path_ = path;
  return l;
}

WriterLock& WriterLock::operator=(WriterLock&& o) noexcept {
  std::swap(fd_, o.fd_);
  std::swap(path_, o.path_);
  return *this;
}

WriterLock::~WriterLock() {
  if (fd_ >= 0) {
    if (::ftruncate(fd_, 0) != 0) {}
    ::unlink(path_.c_str());  // while still locked: a writer waiting on it sees the name gone and opens anew
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
}

void remove_stale_temporaries(const std::string& db_path) {
  auto r = resolve_output(db_path);
  const fs::path target = r ? fs::path(*r) : fs::path(db_path);
  const std::string prefix = target.filename().string() + ".tmp-";
  std::error_code ec;
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::size_t used = 0;
    long pid = 0;
    try {
      pid = std::stol(name.substr(prefix.size()), &used);
    } catch (...) {
      continue;
    }
    const std::string rest = name.substr(prefix.size() + used);
    if (rest != "" && rest != "-journal" && rest != "-wal" && rest != "-shm") continue;
    if (pid <= 0 || pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    fs::remove(e.path(), ec);
  }
}

}  // namespace segue::detail
