#pragma once
// Asserts for programmer mistakes only (violated preconditions, broken invariants). Enabled when
// SEGUE_ENABLE_ASSERTS is defined (the dev preset); never used for anything a file can contain.
namespace segue::detail {
[[noreturn]] void assert_fail(const char* expr, const char* msg, const char* file, int line);
}

#if defined(SEGUE_ENABLE_ASSERTS)
#define SEGUE_ASSERT(expr, msg) ((expr) ? static_cast<void>(0) : ::segue::detail::assert_fail(#expr, msg, __FILE__, __LINE__))
#else
#define SEGUE_ASSERT(expr, msg) static_cast<void>(0)
#endif
