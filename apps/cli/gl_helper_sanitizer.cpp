// Sanitizer settings shared by the helpers that load an OpenGL driver (segue-render, segue-view).
//
// LeakSanitizer's exit-time scan stops every thread of the process before it reads their stacks.
// Mesa's llvmpipe keeps its rasterizer threads alive until exit, and stopping them now and then
// crashes the scan itself ("Tracer caught signal 11", seen in CI after a passing `segue render`,
// and before that after Render.MatchesTheGoldenImage). Suppressions cannot help: the crash is in
// the scan, not a report. So these two processes run with leak detection off by default (an
// explicit ASAN_OPTIONS still wins); AddressSanitizer's other checks stay on. The code they share
// with the CLI and the library is leak-checked by every other test, which never loads GL.
#if defined(__SANITIZE_ADDRESS__)
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif
