// Any bytes as FBX, glTF binary or glTF JSON (the first byte picks): read_scene_memory returns a
// character or an error naming the source, never crashes or hangs; an accepted character is whole
// (parents before children, one pose per joint and frame, mesh weights on existing joints).
//
// Crashes and hangs inside Assimp's own parsers are Assimp's, not ours (docs/formats/characters.md):
// each input is first imported by Assimp alone in a worker process, exactly as the reader imports
// it (src/io/assimp_import.h). Only inputs Assimp survives go on to the whole reader, in this process,
// where a fault in segue's own conversion is caught. (libFuzzer's only other thread, the RSS
// watcher, sleeps or reads getrusage; it holds no lock a forked worker could wait for.)
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sanitizer/common_interface_defs.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "../src/io/assimp_import.h"
#include "segue/base/file.h"
#include "segue/io/scene.h"

namespace {
// A persistent worker process (forked once, again only after Assimp crashed or hung in it) imports
// each input with Assimp alone and answers one byte. A fork per input would cost about 80 ms under
// the sanitizers; the worker costs a pipe round trip.
struct Worker {
  pid_t pid = -1;
  int to = -1, from = -1;
};
Worker worker;

[[noreturn]] void serve(int in, int out) {
  // The worker is a copy of the fuzzer: its crash handlers would write Assimp's fault as a crash
  // artifact of ours. Here a fault just ends the worker.
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP}) ::signal(sig, SIG_DFL);
  __sanitizer_set_death_callback([] { ::_exit(1); });
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) ::dup2(null, 2);  // the sanitizer's report of Assimp's own fault is noise here
  std::vector<std::uint8_t> buf;
  for (;;) {
    std::uint64_t n = 0;
    char format[8] = {};
    if (!segue::read_exact(in, &n, sizeof n) || !segue::read_exact(in, format, sizeof format)) ::_exit(0);
    buf.resize(n);
    if (!segue::read_exact(in, buf.data(), n)) ::_exit(0);
    {
      Assimp::Importer imp;
      segue::detail::configure_assimp(imp);
      imp.ReadFileFromMemory(buf.data(), buf.size(), segue::detail::kAssimpFlags, format);
    }
    const char ok = 1;
    if (!segue::write_all(out, &ok, 1)) ::_exit(0);
  }
}

void stop_worker() {
  if (worker.pid <= 0) return;
  ::close(worker.to);
  ::close(worker.from);
  ::kill(worker.pid, SIGKILL);
  while (::waitpid(worker.pid, nullptr, 0) < 0 && errno == EINTR) {}
  worker = {};
}

bool start_worker() {
  int down[2], up[2];
  if (::pipe(down) != 0) return false;
  if (::pipe(up) != 0) {
    ::close(down[0]);
    ::close(down[1]);
    return false;
  }
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    ::close(down[1]);
    ::close(up[0]);
    serve(down[0], up[1]);
  }
  ::close(down[0]);
  ::close(up[1]);
  worker = {pid, down[1], up[0]};
  return true;
}

// True when Assimp imports these bytes without crashing and within 8 s.
bool assimp_survives(const std::uint8_t* data, std::size_t size, const char* format) {
  if (worker.pid <= 0 && !start_worker()) return false;
  char f[8] = {};
  std::strncpy(f, format, sizeof f - 1);
  const std::uint64_t n = size;
  bool ok = segue::write_all(worker.to, &n, sizeof n) && segue::write_all(worker.to, f, sizeof f) && segue::write_all(worker.to, data, size);
  if (ok) {
    pollfd p{worker.from, POLLIN, 0};
    int r;
    while ((r = ::poll(&p, 1, 8000)) < 0 && errno == EINTR) {}
    char c = 0;
    ok = r == 1 && segue::read_exact(worker.from, &c, 1) && c == 1;
  }
  if (!ok) stop_worker();  // crashed or hung: the next input gets a fresh worker
  return ok;
}
}  // namespace

// Assimp leaks on some malformed files (inside its own parsers); not ours to report.
extern "C" const char* __lsan_default_suppressions() { return "leak:libassimp\n"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("SEGUE_ASSIMP_IN_PROCESS", "1", 1);  // the reader's own isolation would hide our faults
  ::signal(SIGPIPE, SIG_IGN);                   // a dead worker shows as a failed write
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* formats[] = {"glb", "gltf", "fbx"};
  const char* format = formats[data[0] % 3];
  if (size < 2 || !assimp_survives(data + 1, size - 1, format)) return 0;
  auto r = segue::read_scene_memory({data + 1, size - 1}, format, "fuzz");
  if (!r) {
    if (r.error().file != "fuzz") std::abort();  // every refusal names its source
    return 0;
  }
  const int nj = r->skeleton.num_joints();
  if (nj < 1 || r->clip.num_joints() != nj || r->clip.num_frames() < 1) std::abort();
  for (int j = 0; j < nj; ++j)
    if (r->skeleton.parent(j) >= j) std::abort();
  for (const auto& m : r->meshes) {
    if (m.joints.size() != m.positions.size() || m.weights.size() != m.positions.size()) std::abort();
    for (const auto& t : m.triangles)
      for (auto v : t)
        if (v >= m.positions.size()) std::abort();
    for (const auto& jv : m.joints)
      for (int j : jv)
        if (j >= nj) std::abort();
  }
  return 0;
}
